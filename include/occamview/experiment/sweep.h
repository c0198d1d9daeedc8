#pragma once
// Runs a protocol's grid into a results directory. Each episode runs in <dir>.partial and is
// renamed to <dir> once complete, so a finished episode is never half-written: rerunning skips
// finished episodes and redoes interrupted ones (kill -9 loses at most the episodes running).
// Shards (--shard i/n, or MPI ranks) take the episodes with index % n == i; every episode is
// deterministic, so merged shards equal one process.

#include <atomic>
#include <functional>
#include <string>

#include "occamview/experiment/protocol.h"

namespace occamview {

struct SweepProgress {
  std::size_t shard_total = 0, done = 0, skipped = 0;  ///< episodes of this shard: finished, found finished
  double elapsed_s = 0, eta_s = 0;
  std::string last;  ///< summary line of the episode just finished
};

struct SweepOptions {
  int shard_index = 0, shard_count = 1;
  int threads = 0;                       ///< per episode; 0 = default
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const SweepProgress&)> progress;
};

struct SweepSummary {
  std::size_t grid = 0, shard = 0, skipped = 0, ran = 0;
  bool interrupted = false;
  double wall_s = 0;
};

/// The scene directory of a protocol scene: imported on first use into <out>/scenes/<name>.
std::string ensureScene(const ProtocolScene& s, const std::string& out_dir);
bool episodeComplete(const std::string& dir);
SweepSummary runSweep(const Protocol& p, const std::string& out_dir, const SweepOptions& options);

}  // namespace occamview
