// occamview.Replay: a recorded RGB-D sequence (TUM layout) read as the C++ replay reads it, its
// frames handed out, and the replay run into a run directory (docs/replay.md).

#include <pybind11/stl.h>

#include <atomic>
#include <optional>

#include "bindings.h"
#include "convert.h"
#include "occamview/core/error.h"
#include "occamview/episode/replay.h"

namespace occamview::python {

namespace {

struct PyReplay {
  ReplayOptions options;
  std::shared_ptr<Recording> recording;  // what the reader kept, for frame() and notes
};

RecordingOptions recordingOptions(std::optional<std::string> camera, std::optional<std::string> trajectory,
                                  std::optional<int> every, std::optional<int> max_frames, double max_difference,
                                  std::optional<double> depth_scale) {
  RecordingOptions o;
  o.camera_file = camera.value_or("");
  o.trajectory_file = trajectory.value_or("");
  if (every && *every <= 0) throw ConfigError("Replay: every must be > 0, got " + std::to_string(*every));
  if (max_frames && *max_frames <= 0) throw ConfigError("Replay: max_frames must be > 0, got " + std::to_string(*max_frames));
  o.every = every.value_or(0);
  o.max_frames = max_frames.value_or(0);
  if (!(max_difference > 0)) throw ConfigError("Replay: max_difference must be > 0");
  o.max_difference = max_difference;
  o.depth_scale = depth_scale.value_or(0);
  return o;
}

}  // namespace

void bindReplay(py::module_& m) {
  py::class_<PyReplay>(m, "Replay",
                       "A recorded RGB-D sequence in the TUM layout (rgb.txt, depth.txt, groundtruth.txt, camera.json), or one "
                       "colour + depth pair (color=, depth=, camera=), read as `occamview replay` reads it.")
      .def(py::init([](std::optional<std::string> dir, std::optional<std::string> color, std::optional<std::string> depth,
                       std::optional<std::string> camera, std::optional<std::string> trajectory, std::optional<int> every,
                       std::optional<int> max_frames, double max_difference, std::optional<double> depth_scale) {
             PyReplay r;
             r.options.dir = dir.value_or("");
             r.options.color_file = color.value_or("");
             r.options.depth_file = depth.value_or("");
             r.options.recording = recordingOptions(camera, trajectory, every, max_frames, max_difference, depth_scale);
             if (r.options.dir.empty() == (r.options.color_file.empty() || r.options.depth_file.empty())) {
               throw ConfigError("Replay: give a directory, or color= and depth= (with camera=), not both");
             }
             r.recording = r.options.dir.empty()
                               ? std::make_shared<Recording>(r.options.color_file, r.options.depth_file, r.options.recording)
                               : std::make_shared<Recording>(r.options.dir, r.options.recording);
             return r;
           }),
           py::arg("dir") = py::none(), py::kw_only(), py::arg("color") = py::none(), py::arg("depth") = py::none(),
           py::arg("camera") = py::none(), py::arg("trajectory") = py::none(), py::arg("every") = py::none(),
           py::arg("max_frames") = py::none(), py::arg("max_difference") = 0.02, py::arg("depth_scale") = py::none(),
           "every: a planning step every N frames (default: an export's own, else 10); max_difference: the association's "
           "largest stamp difference in s; depth_scale: depth PNG units per metre (the camera file's, else 5000).")
      .def("__len__", [](const PyReplay& r) { return r.recording->size(); })
      .def_property_readonly("camera", [](const PyReplay& r) { return r.recording->camera(); })
      .def_property_readonly(
          "notes", [](const PyReplay& r) { return r.recording->notes(); }, "What the reader left out, resampled or assumed.")
      .def(
          "frame",
          [](PyReplay& r, int t) {
            if (t < 0 || t >= r.recording->size()) {
              throw py::index_error("Replay.frame: " + std::to_string(t) + " is not in 0.." +
                                    std::to_string(r.recording->size() - 1));
            }
            return frameToDict(r.recording->frame(t));
          },
          py::arg("t"), "Frame t as {'rgb', 'depth' (metres, 0 = none), 'instance' (all -1), 'T_W_C'}, like Simulator.render.")
      .def(
          "run",
          [](PyReplay& r, const std::string& out_dir, py::object config, std::optional<std::string> scene, bool overwrite,
             std::optional<std::string> cache_dir, bool cache) {
            ReplayOptions o = r.options;
            o.out_dir = out_dir;
            o.overwrite = overwrite;
            o.scene_dir = scene.value_or("");
            o.cache.enabled = cache;
            o.cache.dir = cache_dir.value_or("");
            // A replay records OccamView's choices and has no instance image: occamview with the
            // model-free detector unless the config says otherwise (a dict applies on top of that).
            EpisodeConfig base;
            base.method = "occamview";
            base.detector_type = "segments";
            if (py::isinstance<py::dict>(config)) {
              o.config = parseEpisodeConfig(toJson(config), "Replay.run: config", base);
            } else {
              o.config = config.is_none() ? base : configFrom(config, "Replay.run: config");
            }
            std::atomic<bool> stop{false};
            std::optional<py::error_already_set> interrupt;
            ReplayResult res;
            {
              py::gil_scoped_release nogil;
              res = replayRecording(o, &stop, [&](const EpisodeProgress&) {
                py::gil_scoped_acquire gil;
                if (!interrupt && PyErr_CheckSignals() != 0) {
                  interrupt.emplace();
                  stop = true;
                }
              });
            }
            if (interrupt) throw std::move(*interrupt);
            py::dict d;
            d["frames"] = res.frames;
            d["notes"] = res.notes;
            d["out_dir"] = out_dir;
            d["interrupted"] = res.episode.interrupted;
            return d;
          },
          py::arg("out_dir"), py::kw_only(), py::arg("config") = py::none(), py::arg("scene") = py::none(),
          py::arg("overwrite") = false, py::arg("cache_dir") = py::none(), py::arg("cache") = true,
          "Runs the replay into the run directory out_dir (read it with the run readers, summary and view). config: a "
          "Config or a dict of settings on the replay defaults (method occamview, detector.type segments). scene: the "
          "scene directory the recording was made in (the grid's bounds and the evaluation). Returns {'frames', "
          "'notes', 'out_dir', 'interrupted'}.");
}

}  // namespace occamview::python
