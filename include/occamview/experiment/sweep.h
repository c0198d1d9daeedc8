#pragma once
// Runs a protocol's grid into a results directory. Each episode runs in <dir>.partial and is
// renamed to <dir> once complete, so a finished episode is never half-written: rerunning skips
// finished episodes and redoes interrupted ones (kill -9 loses at most the episodes running).
// Shards (--shard i/n, or MPI ranks) take the episodes with index % n == i; every episode is
// deterministic, so merged shards equal one process.
//
// Reuse (--reuse DIR): a finished episode of another sweep stands in for an episode of this grid
// when everything that decides its result is the same: the whole episode config except the three
// keys that provably do not change any metric at a budget both runs reach (`budgets`: the planner
// never sees the budget and a budget's snapshot only reads the map — a run with budgets {12} equals
// the f12 snapshot of {12, 30} byte for byte, tests/episode; `num_threads`: results are identical at
// any thread count; `occamview.prune`: the pruned selection equals the exhaustive one, tests/selection),
// the same scene (name, source, and every file of its scene directory byte for byte), and a source
// that reached every budget this grid asks for. Files are hard-linked (copied across file systems)
// into <dir>.partial, a reused_from.json names the source, then the rename publishes it as usual.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "occamview/eval/eval_cache.h"
#include "occamview/experiment/protocol.h"

namespace occamview {

struct SweepProgress {
  std::size_t shard_total = 0, done = 0, skipped = 0;  ///< episodes of this shard: finished, found finished
  std::size_t reused = 0;                              ///< of `done`: taken from a --reuse sweep
  double elapsed_s = 0, eta_s = 0;
  std::string last;  ///< summary line of the episode just finished
};

struct SweepOptions {
  int shard_index = 0, shard_count = 1;  ///< parseShard

  int threads = 0;                 ///< per episode; 0 = default
  std::vector<std::string> reuse;  ///< finished sweeps whose identical episodes stand in (see above)
  CacheOptions cache;              ///< the evaluator's per-scene preparation (eval_cache.h)
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const SweepProgress&)> progress;
};

struct SweepSummary {
  std::size_t grid = 0, shard = 0, skipped = 0, ran = 0, reused = 0;
  /// Episodes another sweep into the same directory was running (their lock was held): left to
  /// it, each with who holds it ("episodes/…/s0: pid 123 on host since …").
  std::vector<std::string> held;
  bool interrupted = false;
  double wall_s = 0;
  /// Episodes run whose evaluator preparation came from the cache / was computed (a miss or a
  /// rejected entry); both 0 with the cache off.
  std::size_t cache_hits = 0, cache_misses = 0;
};

/// "i/n" (--shard): two decimal integers with 0 <= i < n, nothing else; ConfigError naming the text.
void parseShard(const std::string& text, int& index, int& count);

/// The scene directory of a protocol scene: imported on first use into <out>/scenes/<name>.
std::string ensureScene(const ProtocolScene& s, const std::string& out_dir);
/// Checks that every scene of the protocol exists without importing it: a `dir` is a scene
/// directory, a `home` is in the Sweet Home 3D jar and its `room` in that home. NotFoundError
/// naming the protocol scene otherwise (what `sweep --dry-run` runs).
void checkProtocolScenes(const Protocol& p);
bool episodeComplete(const std::string& dir);
SweepSummary runSweep(const Protocol& p, const std::string& out_dir, const SweepOptions& options);

}  // namespace occamview
