#pragma once
// occamview replay (docs/replay.md): a recorded RGB-D sequence through the backbone's passive half,
// written as a run directory.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "occamview/episode/episode.h"
#include "occamview/episode/recording.h"

namespace occamview {

struct ReplayOptions {
  std::string dir;                     ///< a TUM-layout directory; empty: color_file + depth_file
  std::string color_file, depth_file;  ///< one frame (with recording.camera_file)
  std::string scene_dir;               ///< optional: the grid's bounds and the evaluation from this scene
  std::string out_dir;                 ///< the run directory (prepareRunDirectory's rules)
  bool overwrite = false;
  RecordingOptions recording;
  EpisodeConfig config;
  CacheOptions cache;
  /// Without a scene the grid covers the frames' points and camera positions grown by this much.
  float bounds_margin_m = 0.5f;
  /// Called after every detection update (Episode::setDetectionObserver); may be empty.
  std::function<void(const Frame&, int, const std::vector<Detection>&)> on_detections;
};

struct ReplayResult {
  EpisodeResult episode;
  std::vector<std::string> notes;  ///< what the reader left out, resampled or assumed
  int frames = 0;
  std::vector<ObjectEntry> objects;  ///< the object memory at the end (objects.json's "objects")
};

/// Reads the recording, checks everything before a file is written, runs the replay episode and
/// writes replay.json (source, frames, notes) beside the run files.
ReplayResult replayRecording(const ReplayOptions& options, const std::atomic<bool>* stop = nullptr,
                             const std::function<void(const EpisodeProgress&)>& progress = {});

}  // namespace occamview
