// occamview.Config, occamview.run_episode, occamview.Env and Python view selectors inside the C++
// episode loop.
//
// Threads and the GIL: C++ work runs with the GIL released. A Python selector takes the GIL for
// its select() call only. run_episode and Env check for Ctrl-C (PyErr_CheckSignals) once per
// frame. Env drives the C++ episode's caller-driven loop (Episode::start / step) on the caller's
// thread: between two calls the episode stands still, so Python may look at all of it.

#include <pybind11/stl.h>

#include <filesystem>
#include <optional>

#include "bindings.h"
#include "convert.h"
#include "occamview/core/error.h"
#include "occamview/episode/episode.h"
#include "occamview/selection/selector_registry.h"

namespace occamview::python {

namespace {

namespace fs = std::filesystem;

/// select() of a Python selector raised: the message carries the Python traceback; the exception
/// itself is kept by the PythonSelector so the binding can chain it.
class SelectorRaised : public Error {
 public:
  using Error::Error;
};

std::string formatPythonError(const py::error_already_set& e) {
  try {
    const py::list lines = py::module_::import("traceback").attr("format_exception")(e.type(), e.value(), e.trace());
    std::string out;
    for (py::handle l : lines) out += l.cast<std::string>();
    return out;
  } catch (const py::error_already_set&) {
    return e.what();
  }
}

SelectionReason reasonFromString(const std::string& s) {
  for (auto r : {SelectionReason::kGeometric, SelectionReason::kObjectCoverage, SelectionReason::kFallback,
                 SelectionReason::kRandom, SelectionReason::kNearest, SelectionReason::kExternal}) {
    if (s == toString(r)) return r;
  }
  throw ConfigError("selector: reason '" + s + "' is not one of geometric, object_coverage, fallback, random, nearest, external");
}

/// Where a PythonSelector leaves the exception its select() raised; shared with the caller, which
/// outlives the episode (and the selector) to chain it.
struct RaisedSlot {
  std::shared_ptr<py::error_already_set> error;
};

/// A Python object with select(context, candidates) as a ViewSelector. Its class attributes `name`
/// (default: the class name) and `needs_object_memory` (default False) answer name() and
/// needsObjectMemory().
class PythonSelector : public ViewSelector {
 public:
  PythonSelector(py::object obj, std::shared_ptr<RaisedSlot> slot) : obj_(std::move(obj)), slot_(std::move(slot)) {
    if (!py::hasattr(obj_, "select")) throw ConfigError("selector: the object has no select(context, candidates) method");
    name_ = py::hasattr(obj_, "name") && !obj_.attr("name").is_none()
                ? py::str(obj_.attr("name")).cast<std::string>()
                : py::str(py::type::of(obj_).attr("__name__")).cast<std::string>();
    needs_memory_ = py::hasattr(obj_, "needs_object_memory") && obj_.attr("needs_object_memory").cast<bool>();
  }
  ~PythonSelector() override {
    py::gil_scoped_acquire gil;
    obj_ = py::object();
  }

  Selection select(const SelectionContext& ctx, std::span<const Candidate> candidates) override {
    py::gil_scoped_acquire gil;
    try {
      py::dict context;
      context["grid"] = gridToDict(ctx.grid, true);
      context["camera"] = py::cast(ctx.camera);
      context["objects"] = ctx.objects ? py::object(objectsToList(*ctx.objects)) : py::object(py::none());
      context["T_W_C"] = poseToArray(ctx.current_T_W_C);
      context["frame"] = ctx.frame_index;
      const py::object r = obj_.attr("select")(context, candidatesToDict(candidates));
      return parse(r, candidates.size(), ctx.frame_index);
    } catch (py::error_already_set& e) {
      const std::string text = formatPythonError(e);
      slot_->error = std::make_shared<py::error_already_set>(std::move(e));
      throw SelectorRaised("selector '" + name_ + "' raised at frame " + std::to_string(ctx.frame_index) + ":\n" + text);
    }
  }
  std::string name() const override { return name_; }
  bool needsObjectMemory() const override { return needs_memory_; }

 private:
  Selection parse(const py::object& r, std::size_t n, int frame) const {
    Selection s;
    s.reason = SelectionReason::kExternal;
    py::object index;
    py::object scores = py::none();
    if (py::isinstance<py::dict>(r)) {
      if (!r.contains("index")) throw ConfigError("selector '" + name_ + "': the dict select() returned has no 'index'");
      index = r["index"];
      if (r.contains("scores")) scores = r["scores"];
      if (r.contains("note")) s.note = py::str(r["note"]).cast<std::string>();
      if (r.contains("reason")) s.reason = reasonFromString(py::str(r["reason"]).cast<std::string>());
    } else if (py::isinstance<py::tuple>(r) && py::len(r) == 2) {
      index = r[py::int_(0)];
      scores = r[py::int_(1)];
    } else {
      index = r;
    }
    std::int64_t i = -1;
    try {
      i = py::module_::import("operator").attr("index")(index).cast<std::int64_t>();
    } catch (const py::error_already_set&) {
      throw ConfigError("selector '" + name_ + "': select() returned " + py::repr(r).cast<std::string>() + " at frame " +
                        std::to_string(frame) + "; expected an index, (index, scores) or a dict with 'index'");
    }
    if (i < 0 || static_cast<std::size_t>(i) >= n) {
      throw ConfigError("selector '" + name_ + "': select() returned index " + std::to_string(i) + " for " + std::to_string(n) +
                        " candidates at frame " + std::to_string(frame));
    }
    s.index = static_cast<std::size_t>(i);
    if (!scores.is_none()) {
      for (auto kv : py::reinterpret_borrow<py::dict>(scores))
        s.scores.emplace_back(py::str(kv.first).cast<std::string>(), kv.second.cast<double>());
    }
    return s;
  }

  py::object obj_;
  std::string name_;
  bool needs_memory_ = false;
  std::shared_ptr<RaisedSlot> slot_;
};

/// The selector an episode gets from a Python argument: None (config.method), a registry name, or
/// an object with select(), which leaves what it raises in `slot`.
std::unique_ptr<ViewSelector> selectorFrom(py::handle selector, EpisodeConfig& cfg, const std::shared_ptr<RaisedSlot>& slot) {
  if (selector.is_none()) return nullptr;
  if (py::isinstance<py::str>(selector)) {
    cfg.method = selector.cast<std::string>();
    return nullptr;
  }
  return std::make_unique<PythonSelector>(py::reinterpret_borrow<py::object>(selector), slot);
}

/// Removes what an episode that failed wrote: the directory if it was created here, else its content.
void discardRun(const std::string& dir, bool created) {
  if (dir.empty()) return;
  std::error_code ec;
  if (created) {
    fs::remove_all(dir, ec);
  } else {
    for (const auto& e : fs::directory_iterator(dir, ec)) fs::remove_all(e.path(), ec);
  }
}

/// Rethrows a failed episode's exception for Python: a Python selector's own exception becomes the
/// cause of a RuntimeError whose message holds the traceback.
[[noreturn]] void rethrowForPython(std::exception_ptr e, const RaisedSlot& slot) {
  try {
    std::rethrow_exception(e);
  } catch (const SelectorRaised& err) {
    if (slot.error) {
      py::raise_from(*slot.error, PyExc_RuntimeError, err.what());
      throw py::error_already_set();
    }
    throw;
  }
}

EpisodeConfig withOverrides(py::handle config, std::optional<std::uint64_t> seed, std::optional<int> threads,
                            const std::string& what) {
  EpisodeConfig cfg = configFrom(config, what);
  if (seed) cfg.seed = *seed;
  if (threads) {
    if (*threads < 0) throw ConfigError(what + ": threads must be >= 0, got " + std::to_string(*threads));
    cfg.num_threads = *threads;
  }
  return cfg;
}

/// run_episode's, Env's and evaluate's cache_dir= / cache= (eval_cache.h).
CacheOptions cacheOptions(const std::optional<std::string>& dir, bool cache) {
  CacheOptions o;
  o.enabled = cache;
  o.dir = dir.value_or("");
  return o;
}

py::object runEpisode(std::shared_ptr<Scene> scene, py::object config, std::optional<std::uint64_t> seed,
                      std::optional<std::string> out_dir, py::object selector, std::optional<int> threads, bool overwrite,
                      std::optional<std::string> cache_dir, bool cache) {
  if (!scene) throw ConfigError("run_episode: scene is None");
  EpisodeConfig cfg = withOverrides(config, seed, threads, "run_episode: config");
  const auto raised = std::make_shared<RaisedSlot>();
  std::unique_ptr<ViewSelector> own = selectorFrom(selector, cfg, raised);
  cfg.validate();
  const std::string dir = out_dir.value_or("");
  const bool created = !dir.empty() && prepareRunDirectory(dir, overwrite);
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> interrupt;
  EpisodeResult result;
  std::string method;
  std::exception_ptr failure;
  {
    py::gil_scoped_release nogil;
    try {
      std::unique_ptr<Episode> ep = own ? std::make_unique<Episode>(*scene, cfg, dir, std::string{}, std::move(own))
                                        : std::make_unique<Episode>(*scene, cfg, dir);
      method = ep->method();
      ep->setCache(cacheOptions(cache_dir, cache));
      result = ep->run(&stop, [&](const EpisodeProgress&) {
        // Ctrl-C reaches Python's handler only when Python code runs: look once per frame.
        py::gil_scoped_acquire gil;
        if (!interrupt && PyErr_CheckSignals() != 0) {
          interrupt.emplace();
          stop = true;
        }
      });
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (failure) {
    discardRun(dir, created);
    rethrowForPython(failure, *raised);
  }
  if (interrupt) throw std::move(*interrupt);  // KeyboardInterrupt; the completed budgets' files are intact
  return fromJson(metricsJson(scene->name, method, cfg.seed, result.budgets, !result.interrupted));
}

// --- Env ---------------------------------------------------------------------------------------

/// Step-wise control of one episode through the C++ episode's caller-driven loop
/// (Episode::start / step / decision): the episode stands still between Python's calls.
class Env {
 public:
  Env(std::shared_ptr<Scene> scene, py::object config, std::optional<std::uint64_t> seed, std::optional<std::string> out_dir,
      py::object selector, std::optional<int> threads, bool overwrite, std::optional<std::string> cache_dir, bool cache)
      : scene_(std::move(scene)),
        out_dir_(out_dir.value_or("")),
        overwrite_(overwrite),
        selector_arg_(std::move(selector)),
        cache_(cacheOptions(cache_dir, cache)) {
    if (!scene_) throw ConfigError("Env: scene is None");
    cfg_ = withOverrides(config, seed, threads, "Env: config");
    if (!selector_arg_.is_none() && py::isinstance<py::str>(selector_arg_)) cfg_.method = selector_arg_.cast<std::string>();
    cfg_.validate();
  }
  ~Env() {
    try {
      close();
    } catch (...) {  // an episode abandoned at garbage collection: nothing to report to
    }
  }

  py::dict reset() {
    close();
    const bool created = !out_dir_.empty() && prepareRunDirectory(out_dir_, overwrite_ || created_dir_);
    created_dir_ = created_dir_ || created;
    EpisodeConfig cfg = cfg_;
    raised_ = std::make_shared<RaisedSlot>();
    std::unique_ptr<ViewSelector> own = selectorFrom(selector_arg_, cfg, raised_);
    {
      py::gil_scoped_release nogil;
      episode_ = own ? std::make_unique<Episode>(*scene_, cfg, out_dir_, std::string{}, std::move(own))
                     : std::make_unique<Episode>(*scene_, cfg, out_dir_);
    }
    episode_->setCache(cache_);
    episode_->setFrameObserver([this](const Frame& f) { latest_ = f; });
    stop_ = false;
    reported_budgets_ = 0;
    drive([this] { episode_->start(&stop_, [this](const EpisodeProgress&) { watchForCtrlC(); }); });
    return observation();
  }

  py::tuple step(py::object choice, py::object key) {
    requireStarted("step");
    if (done()) throw ConfigError("Env.step: the episode is done (call reset() to start another)");
    const Decision& d = episode_->decision();
    const std::size_t n = d.candidates.size();
    std::size_t i = d.suggestion.index;
    if (!key.is_none()) {
      const auto k = key.cast<std::uint64_t>();
      const auto it = std::find_if(d.candidates.begin(), d.candidates.end(), [&](const Candidate& c) { return c.key == k; });
      if (it == d.candidates.end()) throw ConfigError("Env.step: key " + std::to_string(k) + " is not a candidate of this step");
      i = static_cast<std::size_t>(it - d.candidates.begin());
    } else if (!choice.is_none()) {
      const auto c = py::module_::import("operator").attr("index")(choice).cast<std::int64_t>();
      if (c < 0 || static_cast<std::size_t>(c) >= n) {
        throw ConfigError("Env.step: choice " + std::to_string(c) + " is not an index into the " + std::to_string(n) +
                          " candidates");
      }
      i = static_cast<std::size_t>(c);
    }
    const int frame_before = d.frame;
    drive([this, i] { episode_->step(i); });
    py::dict info;
    info["frames"] = framesUsed();
    info["budget_left"] = cfg_.maxBudget() - framesUsed();
    info["same_step"] = !done() && episode_->decision().frame == frame_before;  // unreachable: choose again
    py::list crossed;
    const auto& budgets = episode_->budgets();
    const py::object all = fromJson(metricsJson(scene_->name, episode_->method(), cfg_.seed, budgets, done()))["budgets"];
    for (std::size_t b = reported_budgets_; b < budgets.size(); ++b) crossed.append(all[py::int_(b)]);
    reported_budgets_ = budgets.size();
    info["metrics"] = crossed;
    info["done"] = done();
    return py::make_tuple(observation(), info);
  }

  py::dict candidates() const {
    requireStarted("candidates");
    if (done()) throw ConfigError("Env.candidates: no decision is pending (the episode is done)");
    const Decision& d = episode_->decision();
    py::dict out = candidatesToDict(d.candidates);
    out["suggested"] = d.suggestion.index;
    out["suggested_reason"] = toString(d.suggestion.reason);
    return out;
  }

  bool done() const { return episode_ && episode_->done(); }
  int framesUsed() const { return episode_ ? static_cast<int>(episode_->trajectory().size()) : 0; }
  py::dict grid() const {
    requireStarted("grid");
    return gridToDict(episode_->grid(), false);
  }
  py::list objects() const {
    requireStarted("objects");
    const ObjectMemory* m = episode_->objectMemory();
    return m ? objectsToList(*m) : py::list();
  }
  py::dict map() const {
    requireStarted("map");
    return gaussiansToDict(episode_->map());
  }
  py::array_t<double> trajectory() const {
    requireStarted("trajectory");
    const auto& t = episode_->trajectory();
    py::array_t<double> a({static_cast<py::ssize_t>(t.size()), py::ssize_t{4}, py::ssize_t{4}});
    for (std::size_t i = 0; i < t.size(); ++i) {
      const auto p = poseToArray(t[i]);
      std::copy_n(p.data(), 16, a.mutable_data() + 16 * i);
    }
    return a;
  }
  py::object metrics() const {
    requireStarted("metrics");
    return fromJson(
        metricsJson(scene_->name, episode_->method(), cfg_.seed, episode_->budgets(), done() && !episode_->result().interrupted));
  }
  const EpisodeConfig& config() const { return cfg_; }

  /// Ends a running episode: its files are those of an interrupted run (stop_ ends it at the next
  /// frame; the pending decision takes the suggestion).
  void close() {
    if (!episode_ || !episode_->started() || episode_->done()) return;
    stop_ = true;
    py::gil_scoped_release nogil;
    while (!episode_->done()) episode_->step(episode_->decision().suggestion.index);
  }

 private:
  void requireStarted(const char* what) const {
    if (!episode_ || !episode_->started()) throw ConfigError(std::string("Env.") + what + ": call reset() first");
  }

  /// Once per frame, from inside the episode (without the GIL): Ctrl-C reaches Python's handler
  /// only when Python code runs, so look; a pending one stops the episode after this frame.
  void watchForCtrlC() {
    py::gil_scoped_acquire gil;
    if (!interrupt_ && PyErr_CheckSignals() != 0) {
      interrupt_.emplace();
      stop_ = true;
    }
  }

  /// Runs one call into the episode without the GIL. A failure (a Python selector that raised)
  /// discards the run and is raised; Ctrl-C raises KeyboardInterrupt with the episode ended as an
  /// interrupted run.
  template <typename F>
  void drive(F&& f) {
    std::exception_ptr failure;
    {
      py::gil_scoped_release nogil;
      try {
        f();
      } catch (...) {
        failure = std::current_exception();
      }
    }
    if (failure) {
      episode_.reset();
      discardRun(out_dir_, created_dir_);
      interrupt_.reset();
      rethrowForPython(failure, *raised_);
    }
    if (interrupt_) {
      close();
      std::optional<py::error_already_set> e = std::move(interrupt_);
      interrupt_.reset();
      throw std::move(*e);
    }
  }

  py::dict observation() const {
    py::dict obs = frameToDict(latest_);
    obs["frame"] = framesUsed() - 1;
    return obs;
  }

  std::shared_ptr<Scene> scene_;
  EpisodeConfig cfg_;
  std::string out_dir_;
  bool overwrite_ = false, created_dir_ = false;
  py::object selector_arg_;
  CacheOptions cache_;
  std::shared_ptr<RaisedSlot> raised_;
  std::unique_ptr<Episode> episode_;
  Frame latest_;
  std::atomic<bool> stop_{false};
  std::optional<py::error_already_set> interrupt_;
  std::size_t reported_budgets_ = 0;
};

}  // namespace

// Longer than 80 lines: one statement per Python name, each with its docstring; nothing to share.
void bindEpisode(py::module_& m) {
  py::class_<EpisodeConfig>(m, "Config",
                            "Every setting of an episode, as `occamview run --config/--set` reads them. Unknown keys and "
                            "values of the wrong type raise ValueError with the CLI's message.")
      .def(py::init([](py::object settings, std::optional<std::string> file, std::optional<std::string> yaml,
                       std::vector<std::string> sets) {
             EpisodeConfig c;
             if (file) c = loadEpisodeConfig(*file, c);
             if (yaml) c = parseEpisodeConfig(*yaml, "Config(yaml=...)", c);
             if (!settings.is_none()) {
               if (!py::isinstance<py::dict>(settings)) throw ConfigError("Config: settings must be a dict");
               c = parseEpisodeConfig(toJson(settings), "Config(dict)", c);
             }
             for (const auto& s : sets) c = applySetting(s, c);
             return c;
           }),
           py::arg("settings") = py::none(), py::kw_only(), py::arg("file") = py::none(), py::arg("yaml") = py::none(),
           py::arg("set") = std::vector<std::string>{},
           "Defaults, then a YAML file, YAML text, a dict of settings (nested as in the YAML) and 'key=value' settings.")
      .def_static(
          "load", [](const std::string& path) { return loadEpisodeConfig(path); }, py::arg("path"), "Reads a YAML config file.")
      .def(
          "set", [](EpisodeConfig& c, const std::string& kv) -> EpisodeConfig& { return c = applySetting(kv, c); },
          py::arg("key_value"), "Applies one 'a.b=value' setting like the CLI's --set; returns self.",
          py::return_value_policy::reference_internal)
      .def(
          "update",
          [](EpisodeConfig& c, py::dict d) -> EpisodeConfig& {
            return c = parseEpisodeConfig(toJson(d), "Config.update(dict)", c);
          },
          py::arg("settings"), "Applies a dict of settings; returns self.", py::return_value_policy::reference_internal)
      .def(
          "to_dict", [](const EpisodeConfig& c) { return fromJson(episodeConfigJson(c)); },
          "Every setting as a nested dict (what config.json records; Config(d) reads it back).")
      .def("to_yaml", &episodeConfigYaml, "Every setting as commented YAML (what `occamview run --print-config` prints).")
      .def("validate", &EpisodeConfig::validate, "Raises ValueError naming the field and value.")
      .def("copy", [](const EpisodeConfig& c) { return c; })
      .def_property_readonly("camera", &EpisodeConfig::camera, "The sensor camera (width, height, hfov_deg).")
      .def_readwrite("method", &EpisodeConfig::method)
      .def_readwrite("seed", &EpisodeConfig::seed)
      .def_readwrite("budgets", &EpisodeConfig::budgets)
      .def_readwrite("threads", &EpisodeConfig::num_threads)
      .def("__eq__", [](const EpisodeConfig& a, const EpisodeConfig& b) { return episodeConfigJson(a) == episodeConfigJson(b); })
      .def("__repr__", [](const EpisodeConfig& c) {
        return "Config(method='" + c.method + "', seed=" + std::to_string(c.seed) +
               ", budgets=" + std::to_string(c.budgets.size()) + " budgets up to " + std::to_string(c.maxBudget()) + ")";
      });

  m.def(
      "selectors", [] { return selectorRegistry().names(); }, "The names `method` (and run_episode's selector) accepts.");

  m.def("run_episode", &runEpisode, py::arg("scene"), py::arg("config") = py::none(), py::arg("seed") = py::none(),
        py::arg("out_dir") = py::none(), py::arg("selector") = py::none(), py::arg("threads") = py::none(),
        py::arg("overwrite") = false, py::kw_only(), py::arg("cache_dir") = py::none(), py::arg("cache") = true,
        "Runs one episode to the largest budget and returns the metrics.json content as a dict.\n"
        "config: a Config or a dict of settings; seed/threads override it. selector: None (config.method), a "
        "registered name, or an object with select(context, candidates) (see occamview.ViewSelector).\n"
        "out_dir: write the run files there like `occamview run -o` (refused when it holds anything but a run "
        "directory, which overwrite=True replaces). The GIL is released; Ctrl-C stops after the current frame "
        "and raises KeyboardInterrupt with the completed budgets' files intact. If the selector raises, the run "
        "directory is removed and RuntimeError (caused by the selector's exception) carries its traceback.\n"
        "cache_dir / cache: where the evaluator's per-scene preparation is cached (default "
        "$XDG_CACHE_HOME/occamview or ~/.cache/occamview), or cache=False for none; results never depend on it.");

  py::class_<Env>(m, "Env",
                  "Step-wise control of one episode: the agent stops at every planning step and step(choice) picks the "
                  "candidate to go to. Poses are 4x4 float64 T_W_C (camera-to-world, OpenCV axes, world z up).")
      .def(py::init<std::shared_ptr<Scene>, py::object, std::optional<std::uint64_t>, std::optional<std::string>, py::object,
                    std::optional<int>, bool, std::optional<std::string>, bool>(),
           py::arg("scene"), py::arg("config") = py::none(), py::arg("seed") = py::none(), py::arg("out_dir") = py::none(),
           py::arg("selector") = py::none(), py::arg("threads") = py::none(), py::arg("overwrite") = false, py::kw_only(),
           py::arg("cache_dir") = py::none(), py::arg("cache") = true,
           "selector: what suggests a choice at each step (None: config.method; a name; a Python selector). "
           "cache_dir / cache: as run_episode's.")
      .def("reset", &Env::reset,
           "Starts the episode (again) and runs it to its first planning step. Returns the latest frame "
           "{rgb, depth, instance, T_W_C, frame}.")
      .def("step", &Env::step, py::arg("choice") = py::none(), py::kw_only(), py::arg("key") = py::none(),
           "Goes to candidate `choice` (an index into candidates(); None: the suggestion; or key=pool key): the path "
           "is planned and flown, one frame per pose, until the next planning step or the end. Returns (obs, info): "
           "info has frames, budget_left, metrics (the budgets crossed, as in metrics.json), same_step (the target "
           "was unreachable and the same step asks again) and done.")
      .def("candidates", &Env::candidates,
           "The pending step's candidates {key (N,) uint64, T_W_C (N,4,4) float64, ig_geo (N,) float64, suggested, "
           "suggested_reason} (copies).")
      .def_property_readonly("done", &Env::done)
      .def_property_readonly("frames", &Env::framesUsed, "Frames taken so far (each one costs one unit of budget).")
      .def_property_readonly("budget_left", [](const Env& e) { return e.config().maxBudget() - e.framesUsed(); })
      .def_property_readonly("config", [](const Env& e) { return e.config(); })
      .def("grid", &Env::grid, "The occupancy grid now (a copy; see occamview.grid docs for the layout).")
      .def("objects", &Env::objects, "The object memory now (a list of dicts; empty when the selector keeps none).")
      .def("map", &Env::map, "The Gaussian map now as numpy arrays (copies).")
      .def("trajectory", &Env::trajectory, "(N,4,4) float64: the pose of every frame so far.")
      .def("metrics", &Env::metrics, "The metrics.json content so far.")
      .def("close", &Env::close, "Ends the episode (its files are an interrupted run's). Also on garbage collection.")
      .def(
          "__enter__", [](Env& e) -> Env& { return e; }, py::return_value_policy::reference)
      .def("__exit__", [](Env& e, py::args) { e.close(); });
}

}  // namespace occamview::python
