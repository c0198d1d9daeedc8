#include "occamview/episode/replay.h"

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/scene/scene_io.h"

namespace occamview {

ReplayResult replayRecording(const ReplayOptions& o, const std::atomic<bool>* stop,
                             const std::function<void(const EpisodeProgress&)>& progress) {
  if (o.out_dir.empty()) throw ConfigError("replay: -o/--output is required");
  if (o.dir.empty() && (o.color_file.empty() || o.depth_file.empty())) {
    throw ConfigError("replay: give a recording directory, or --color and --depth (with --camera)");
  }
  if (!o.dir.empty() && (!o.color_file.empty() || !o.depth_file.empty())) {
    throw ConfigError("replay: a recording directory and --color/--depth are two sources; give one");
  }
  auto rec = o.dir.empty() ? std::make_unique<Recording>(o.color_file, o.depth_file, o.recording)
                           : std::make_unique<Recording>(o.dir, o.recording);
  Recording* recording = rec.get();
  Scene scene;
  if (!o.scene_dir.empty()) {
    scene = readSceneDir(o.scene_dir);
  } else {
    const std::string src = o.dir.empty() ? o.color_file : o.dir;
    scene.name = std::filesystem::path(src).filename().string();
    if (scene.name.empty()) scene.name = std::filesystem::path(src).parent_path().filename().string();
    scene.source = "replay of " + src;
    Aabb b = recording->pointBounds();
    if (b.empty()) throw FormatError("replay: " + src + ": no frame has a valid depth pixel");
    b.min -= Vec3f::Constant(o.bounds_margin_m);
    b.max += Vec3f::Constant(o.bounds_margin_m);
    scene.bounds_W = b;
    scene.start_T_W_C = recording->pose(0);
  }
  Episode episode(scene, o.config, o.out_dir, o.scene_dir, std::move(rec));  // validates before a file is written
  episode.setCache(o.cache);
  if (o.on_detections) episode.setDetectionObserver(o.on_detections);
  prepareRunDirectory(o.out_dir, o.overwrite);
  ReplayResult r;
  r.episode = episode.run(stop, progress);
  r.notes = recording->notes();
  r.frames = r.episode.frames;
  if (const ObjectMemory* m = episode.objectMemory()) r.objects = m->objects();
  std::vector<int> planning;
  for (int t = 0; t < recording->size(); ++t)
    if (recording->planningFrame(t)) planning.push_back(t);
  const nlohmann::json j = {{"source", o.dir.empty() ? o.color_file + " + " + o.depth_file : o.dir},
                            {"frames", r.frames},
                            {"recorded_frames", recording->size()},
                            {"depth_scale", recording->depthScale()},
                            {"planning_frames", planning},
                            {"evaluated", !scene.mesh.triangles.empty()},
                            {"notes", r.notes}};
  writeFileAtomically((std::filesystem::path(o.out_dir) / "replay.json").string(), j.dump(2) + "\n");
  return r;
}

}  // namespace occamview
