// Scoring outside an episode: the proxy coverage AC (eq. 9), the OccamView choice, planning dumps,
// Gaussian maps (Inria PLY) and the evaluation of any map.

#include <pybind11/stl.h>

#include <cmath>
#include <limits>

#include "bindings.h"
#include "convert.h"
#include "occamview/core/error.h"
#include "occamview/episode/planning_dump.h"
#include "occamview/eval/eval_cache.h"
#include "occamview/eval/evaluator.h"
#include "occamview/selection/occamview_selector.h"
#include "occamview/sim/simulator.h"

namespace occamview::python {

namespace {

/// The inputs every scoring function takes, converted once.
struct ScoringInputs {
  OccupancyGrid grid;
  PinholeCamera camera;
  std::vector<Candidate> candidates;
  ObjectMemory memory;
  EpisodeConfig config;
};

ScoringInputs scoringInputs(py::handle grid, py::handle camera, py::handle candidates, py::handle objects, py::handle config,
                            const std::string& what) {
  ScoringInputs in{gridFromDict(grid, what + ": grid"), cameraFrom(camera), candidatesFromDict(candidates, what + ": candidates"),
                   objectsFromList(objects, what + ": objects"), configFrom(config, what + ": config")};
  in.camera.validate(what + ": camera");
  in.config.occamview.validate();
  if (in.candidates.empty()) throw ConfigError(what + ": candidates: none given");
  return in;
}

py::array_t<double> doubles(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

// Longer than 80 lines: one statement per Python name, each with its docstring; nothing to share.
void bindAnalysis(py::module_& m) {
  m.def(
      "proxy_coverage",
      [](py::handle grid, py::handle camera, py::handle candidates, py::handle objects, py::handle config, int threads) {
        const ScoringInputs in = scoringInputs(grid, camera, candidates, objects, config, "proxy_coverage");
        std::vector<double> ac;
        {
          py::gil_scoped_release nogil;
          const auto proxies = extractProxies(in.memory, in.grid, in.config.occamview.proxy);
          ac = proxyCoverage(proxies, in.grid, in.camera, in.candidates, in.config.occamview, threads);
        }
        return doubles(ac);
      },
      py::arg("grid"), py::arg("camera"), py::arg("candidates"), py::arg("objects"), py::arg("config") = py::none(),
      py::arg("threads") = 0,
      "AC(c) of eq. 9 for every candidate, exactly as the OccamView selector computes it: the proxies (eq. 6-8) of "
      "`objects` (a list of object dicts as Env.objects() gives) in `grid` (a dict as Env.grid() gives), seen "
      "from each candidate pose with `camera`. config: a Config or a settings dict (its occamview section is used). "
      "Returns (N,) float64.");

  m.def(
      "select_occamview",
      [](py::handle grid, py::handle camera, py::handle candidates, py::handle objects, py::handle config, py::handle current,
         int frame, int threads) {
        const ScoringInputs in = scoringInputs(grid, camera, candidates, objects, config, "select_occamview");
        const Pose here = current.is_none() ? in.candidates.front().T_W_C : poseFromArray(current, "select_occamview: T_W_C");
        OccamViewSelector sel(in.config.occamview, threads);
        Selection s;
        {
          py::gil_scoped_release nogil;
          s = sel.select(SelectionContext{in.grid, in.camera, &in.memory, here, frame}, in.candidates);
        }
        py::dict d;
        d["index"] = s.index;
        d["reason"] = toString(s.reason);
        d["fallback"] = s.note;
        d["floor"] = sel.diagnostics().floor_set;
        d["ac"] = doubles(sel.diagnostics().candidate_ac);
        py::dict sc;
        for (const auto& [k, v] : s.scores) sc[py::str(k)] = v;
        d["scores"] = sc;
        return d;
      },
      py::arg("grid"), py::arg("camera"), py::arg("candidates"), py::arg("objects"), py::arg("config") = py::none(),
      py::arg("T_W_C") = py::none(), py::arg("frame") = 0, py::arg("threads") = 0,
      "The OccamView choice (eq. 10-15) among `candidates` (same inputs as proxy_coverage): {index, reason, fallback, "
      "floor (indices of C_floor), ac ((N,) float64; NaN where pruning showed it cannot matter), scores}.");

  m.def(
      "load_planning_dump",
      [](const std::string& path) {
        const PlanningDump d = loadPlanningDump(path);
        py::dict out;
        out["grid"] = gridToDict(d.grid, false);
        out["camera"] = py::cast(d.camera);
        out["objects"] = objectsToList(d.memory);
        out["candidates"] = candidatesToDict(d.candidates);
        EpisodeConfig cfg;
        cfg.occamview = d.config;
        out["config"] = py::cast(cfg);
        out["frame"] = d.frame;
        out["chosen"] = d.chosen;
        out["ac"] = doubles(d.ac);
        return out;
      },
      py::arg("path"),
      "One step_fTTTT_NN.json of `occamview run --dump-planning DIR`: {grid, camera, objects, candidates, config "
      "(a Config with the run's occamview settings), frame, chosen, ac (the run's AC, NaN where not computed)}.");

  m.def(
      "load_gaussians", [](const std::string& path) { return gaussiansToDict(loadGaussianPly(path)); }, py::arg("path"),
      "An Inria 3DGS PLY as {means (N,3), log_scales (N,3), rotations (N,4) w x y z, opacity_logits (N,), rgb (N,3), "
      "scales (N,3) metres, opacities (N,)}, float32.");
  m.def(
      "save_gaussians",
      [](const std::string& path, py::handle gaussians) {
        saveGaussianPly(gaussiansFromDict(gaussians, "save_gaussians"), path);
      },
      py::arg("path"), py::arg("gaussians"),
      "Writes {means, log_scales, opacity_logits, rgb[, rotations]} (float32, as load_gaussians gives) as an Inria "
      "PLY, atomically.");

  m.def(
      "evaluate",
      [](std::shared_ptr<Scene> scene, py::handle map, py::handle config, int threads, std::optional<std::string> cache_dir,
         bool cache) {
        if (!scene) throw ConfigError("evaluate: scene is None");
        EpisodeConfig cfg = configFrom(config, "evaluate: config");
        cfg.eval.num_threads = threads;
        std::string label = "(arrays)";
        GaussianMap gm;
        if (py::isinstance<py::str>(map) || py::hasattr(map, "__fspath__")) {
          label = py::str(py::module_::import("os").attr("fspath")(map)).cast<std::string>();
          gm = loadGaussianPly(label);
        } else {
          gm = gaussiansFromDict(map, "evaluate: map");
        }
        std::string text;
        {
          py::gil_scoped_release nogil;
          const Simulator sim(*scene, cfg.simulatorConfig());
          CacheOptions co;
          co.enabled = cache;
          co.dir = cache_dir.value_or("");
          const std::optional<EvalCache> ec = EvalCache::open(co);
          const Evaluator ev(*scene, sim, cfg.eval, ec ? &*ec : nullptr);
          text = evaluationJson(scene->name, label, ev.evaluate(gm));
        }
        return fromJson(text);
      },
      py::arg("scene"), py::arg("map"), py::arg("config") = py::none(), py::arg("threads") = 0, py::kw_only(),
      py::arg("cache_dir") = py::none(), py::arg("cache") = true,
      "The metrics `occamview eval` prints, as a dict, for a map given as an Inria PLY path or as load_gaussians' dict "
      "(cache_dir / cache: as run_episode's).");
}

}  // namespace occamview::python
