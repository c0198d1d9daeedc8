// occamview run … (one episode) and occamview eval … (score any 3DGS map against a scene).

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/json_io.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/episode.h"
#include "occamview/episode/output_dir.h"
#include "occamview/episode/planning_dump.h"
#include "occamview/episode/planning_log.h"
#include "occamview/episode/replay.h"
#include "occamview/eval/metrics_json.h"
#include "occamview/experiment/step_figure.h"
#include "occamview/nbv/info_gain.h"
#include "occamview/scene/scene_io.h"
#include "occamview/selection/occamview_selector.h"
#include "occamview/sim/simulator.h"

namespace occamview::cli {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onSigint(int) {
  g_stop = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

struct RunOptions {
  std::string scene_dir, out_dir, config_file, method, budgets_text, dump_dir, export_dir;
  std::vector<std::string> sets;
  std::int64_t seed = -1;
  int threads = -1;
  bool print_config = false, quiet = false, overwrite = false;
  CacheOptions cache;
};

EpisodeConfig buildConfig(const RunOptions& o, EpisodeConfig c = {}) {
  if (!o.config_file.empty()) c = loadEpisodeConfig(o.config_file, c);
  if (!o.method.empty()) c.method = o.method;
  if (!o.budgets_text.empty()) {
    c.budgets.clear();
    std::stringstream ss(o.budgets_text);
    for (std::string item; std::getline(ss, item, ',');) {
      try {
        std::size_t used = 0;
        c.budgets.push_back(std::stoi(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw ConfigError("--budgets: '" + item + "' is not an integer");
      }
    }
  }
  if (o.seed >= 0) c.seed = static_cast<std::uint64_t>(o.seed);
  if (o.threads >= 0) c.num_threads = o.threads;
  if (!o.dump_dir.empty()) c.dump_planning_dir = o.dump_dir;
  // A setting given both by its own flag and by --set has two sources: which one wins would be a
  // guess, so it is an error.
  const std::pair<const char*, bool> flagged[] = {{"method", !o.method.empty()},
                                                  {"budgets", !o.budgets_text.empty()},
                                                  {"seed", o.seed >= 0},
                                                  {"num_threads", o.threads >= 0},
                                                  {"dump_planning_dir", !o.dump_dir.empty()}};
  for (const auto& s : o.sets) {
    const std::string key = s.substr(0, s.find('='));
    for (const auto& [name, given] : flagged) {
      if (given && key == name) {
        const std::string flag = key == "num_threads" ? "--threads" : key == "dump_planning_dir" ? "--dump-planning" : "--" + key;
        throw ConfigError(flag + " and --set " + key + "=... both set " + key + "; give one of them");
      }
    }
  }
  for (const auto& s : o.sets) c = applySetting(s, c);
  c.validate();
  return c;
}

// The metrics table of a run directory's metrics.json (what `run` prints and `summary` shows).
void printTable(const RunMetrics& m) {
  std::cout << "\n"
            << (m.scene.empty() ? "?" : m.scene) << ", " << (m.method.empty() ? "?" : m.method) << ", seed " << m.seed
            << (m.complete ? "" : " (incomplete run)") << "\n"
            << "| budget | Comp. obs (cm) | C.R. obs (%) | Acc. obs (cm) | Comp. all (cm) | C.R. all (%) | "
               "Obj. Comp. obs (cm) | PSNR (dB) | depth L1 (cm) | path (m) | Gaussians |\n"
            << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& b : m.budgets) {
    const PointMetrics &o = b.metrics.observable, &a = b.metrics.all;
    std::cout << "| f" << b.budget << " | " << fmt(o.completion_cm) << " | " << fmt(o.completion_ratio_pct) << " | "
              << fmt(o.accuracy_cm) << " | " << fmt(a.completion_cm) << " | " << fmt(a.completion_ratio_pct) << " | "
              << fmt(b.metrics.objects_observable.completion_cm) << " | " << fmt(b.metrics.psnr_db) << " | "
              << fmt(b.metrics.depth_l1_cm) << " | " << fmt(b.travelled_m) << " | " << b.metrics.gaussians << " |\n";
  }
}

int summary(const std::string& run_dir, bool csv) {
  const RunMetrics m = readRunMetrics(run_dir);
  if (csv) {
    // One line per budget, for scripts: run,budget,cr_obs,comp_obs,acc_obs,objcomp_obs,cr_all,comp_all,travelled_m
    for (const auto& b : m.budgets) {
      const PointMetrics &o = b.metrics.observable, &a = b.metrics.all;
      std::cout << run_dir << "," << b.budget << "," << o.completion_ratio_pct << "," << o.completion_cm << "," << o.accuracy_cm
                << "," << b.metrics.objects_observable.completion_cm << "," << a.completion_ratio_pct << "," << a.completion_cm
                << "," << b.travelled_m << "\n";
    }
    return 0;
  }
  printTable(m);
  std::cout << "results in " << run_dir << "\n";
  return 0;
}

int runEpisode(const RunOptions& o) {
  EpisodeConfig cfg = buildConfig(o);
  if (o.print_config) {
    std::cout << episodeConfigYaml(cfg);
    return 0;
  }
  if (o.scene_dir.empty()) throw ConfigError("--scene is required");
  if (o.out_dir.empty()) throw ConfigError("-o/--output is required");
  const Scene scene = readSceneDir(o.scene_dir);
  Episode episode(scene, cfg, o.out_dir, o.scene_dir);  // validates everything before a file is written
  episode.setCache(o.cache);
  prepareRunDirectory(o.out_dir, o.overwrite);
  if (!o.export_dir.empty()) episode.setFrameExport(o.export_dir);
  const bool tty = isatty(STDERR_FILENO) != 0 && !o.quiet;
  int last_logged_budget = 0;
  auto progress = [&](const EpisodeProgress& p) {
    const double eta = p.frame > 0 ? p.elapsed_s / p.frame * (p.max_frames - p.frame) : 0;
    if (tty) {
      const int width = 30, filled = p.max_frames ? width * p.frame / p.max_frames : 0;
      std::fprintf(stderr, "\r[%s%s] %d/%d frames | f%d done | stage %d, pool %zu | %zu Gaussians | %.0f s, ETA %.0f s ",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), p.frame, p.max_frames, p.last_budget,
                   p.stage, p.pool, p.gaussians, p.elapsed_s, eta);
      std::fflush(stderr);
    } else if (!o.quiet && p.last_budget != last_logged_budget) {
      last_logged_budget = p.last_budget;
      std::fprintf(stderr, "run: f%d evaluated (%d/%d frames, %zu Gaussians, %.1f s, ETA %.0f s)\n", p.last_budget, p.frame,
                   p.max_frames, p.gaussians, p.elapsed_s, eta);
    }
  };
  g_stop = false;
  std::signal(SIGINT, onSigint);
  const EpisodeResult r = episode.run(&g_stop, progress);
  std::signal(SIGINT, SIG_DFL);
  if (tty) std::fprintf(stderr, "\n");
  printTable(readRunMetrics(o.out_dir));
  const auto& t = r.times;
  std::cout << "\ntime " << fmt(t.total(), 1) << " s: render " << fmt(t.render, 1) << ", occupancy " << fmt(t.occupancy, 1)
            << ", mapping " << fmt(t.mapping, 1) << ", candidates " << fmt(t.candidates, 1) << ", IG " << fmt(t.info_gain, 1)
            << ", planning " << fmt(t.planning, 1) << ", evaluation " << fmt(t.evaluation, 1) << ", setup " << fmt(t.setup, 1)
            << ", output " << fmt(t.output, 1) << "\nresults in " << o.out_dir
            << " (metrics.json, trajectory.txt, planning.jsonl, map_fB.ply, ...)\n";
  if (r.interrupted) {
    std::cerr << "run: interrupted after " << r.frames << " frames; the files of completed budgets are intact\n";
    return 130;
  }
  return 0;
}

struct ReplayCliOptions {
  RunOptions run;
  ReplayOptions replay;
  bool boxes = false;
};

int replayCommand(ReplayCliOptions& o) {
  // A replay records what OccamView would choose, and a recording has no instance image for the
  // oracle: occamview with the model-free detector unless the config says otherwise.
  EpisodeConfig base;
  base.method = "occamview";
  base.detector_type = "segments";
  o.replay.config = buildConfig(o.run, base);
  o.replay.scene_dir = o.run.scene_dir;
  o.replay.out_dir = o.run.out_dir;
  o.replay.overwrite = o.run.overwrite;
  o.replay.cache = o.run.cache;
  std::string detections;  // detections.jsonl of --boxes
  if (o.boxes) {
    o.replay.on_detections = [&](const Frame& f, int t, const std::vector<Detection>& dets) {
      char name[40];
      std::snprintf(name, sizeof name, "boxes_%06d.png", t);
      writePng8((std::filesystem::path(o.run.out_dir) / name).string(), drawBoxes(f.rgb, dets));
      nlohmann::json j = {{"frame", t}, {"detections", nlohmann::json::array()}};
      for (const auto& d : dets)
        j["detections"].push_back({{"box", {d.x0, d.y0, d.x1, d.y1}}, {"label", d.label}, {"score", d.score}});
      detections += j.dump() + "\n";
    };
  }
  g_stop = false;
  std::signal(SIGINT, onSigint);
  const auto t0 = std::chrono::steady_clock::now();
  const ReplayResult r = replayRecording(o.replay, &g_stop, [&](const EpisodeProgress& p) {
    if (!o.run.quiet && p.frame % 50 == 0) std::fprintf(stderr, "replay: %d/%d frames\n", p.frame, p.max_frames);
  });
  std::signal(SIGINT, SIG_DFL);
  if (o.boxes) writeFileAtomically(o.run.out_dir + "/detections.jsonl", detections);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& n : r.notes) std::cerr << "replay: " << n << "\n";
  int steps = 0, changed = 0;
  std::size_t objects = 0;
  for (const auto& j : readPlanningLog(o.run.out_dir + "/planning.jsonl")) {
    ++steps;
    if (j.contains("objects")) objects = j["objects"].get<std::size_t>();
    if (j.value("changed_choice", false)) ++changed;
  }
  std::cout << "replayed " << r.frames << " frames in " << fmt(s, 1) << " s (" << fmt(1000.0 * s / std::max(1, r.frames), 0)
            << " ms a frame): " << steps << " planning steps, " << changed << " where OccamView changed the geometric choice, "
            << objects << " objects in memory\n";
  for (const ObjectEntry& ob : r.objects) {
    const Vec3d& c = ob.centroid_W;
    std::cout << "  " << ob.label << " at (" << fmt(c.x()) << ", " << fmt(c.y()) << ", " << fmt(c.z()) << ") m, weight "
              << fmt(ob.weight) << "\n";
  }
  std::cout << "results in " << o.run.out_dir << " (planning.jsonl, objects.json, map_fB.ply, replay.json)\n";
  if (r.episode.interrupted) return 130;
  return 0;
}

struct EvalOptions {
  std::string scene_dir, map_file, config_file, out_file, labels_file, render_dir;
  int threads = 0;
  bool overwrite = false;
  CacheOptions cache;
};

int evalMap(const EvalOptions& o) {
  EpisodeConfig cfg;
  if (!o.config_file.empty()) cfg = loadEpisodeConfig(o.config_file, cfg);
  cfg.eval.num_threads = o.threads;
  // Every output checked before the (long) evaluation and before anything is written.
  if (!o.out_file.empty()) prepareOutputFile(o.out_file, o.overwrite);
  if (!o.labels_file.empty()) prepareOutputFile(o.labels_file, o.overwrite);
  if (!o.render_dir.empty()) prepareOutputDir(o.render_dir, evalRenderOutputKind(), o.overwrite);
  const Scene scene = readSceneDir(o.scene_dir);
  const GaussianMap map = loadGaussianPly(o.map_file);
  const Simulator sim(scene, cfg.simulatorConfig());
  const std::optional<EvalCache> cache = EvalCache::open(o.cache);
  const Evaluator ev(scene, sim, cfg.eval, cache ? &*cache : nullptr);
  if (!ev.cacheError().empty()) std::cerr << "eval: warning: the evaluation cache is not written (" << ev.cacheError() << ")\n";
  CoverageLabels labels;
  const EvalMetrics m = ev.evaluate(map, o.labels_file.empty() ? nullptr : &labels);
  const std::string text = evaluationJson(scene.name, o.map_file, m);
  if (!o.out_file.empty()) writeFileAtomically(o.out_file, text);
  if (!o.labels_file.empty()) writeCoverageLabels(o.labels_file, ev, labels);
  if (!o.render_dir.empty()) {
    // Each held-out view as one PNG: simulator | map colour | map depth (both depths 0..5 m grey).
    writeOutputMarker(o.render_dir, evalRenderOutputKind());
    RasterConfig rc;
    rc.num_threads = o.threads;
    const Rasterizer<float> raster(rc);
    const auto& views = ev.heldOutViews();
    for (std::size_t v = 0; v < views.size(); ++v) {
      const Frame& f = views[v];
      const auto r = raster.forward(gaussianParams(map), f.camera, f.T_W_C);
      const int w = f.camera.width, h = f.camera.height;
      ImageRgb8 img(3 * w, 2 * h, 3);
      auto grey = [](float d) { return static_cast<std::uint8_t>(std::clamp(d / 5.f, 0.f, 1.f) * 255.f); };
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          for (int c = 0; c < 3; ++c) {
            img.at(x, y, c) = f.rgb.at(x, y, c);
            img.at(x + w, y, c) = static_cast<std::uint8_t>(std::clamp(r.color[3 * i + c], 0.f, 1.f) * 255.f + 0.5f);
            img.at(x, y + h, c) = grey(f.depth.at(x, y));
            img.at(x + w, y + h, c) = grey(r.depth[i]);
            img.at(x + 2 * w, y, c) = static_cast<std::uint8_t>(std::clamp(r.silhouette[i], 0.f, 1.f) * 255.f);
            img.at(x + 2 * w, y + h, c) = grey(std::abs(f.depth.at(x, y) - r.depth[i]) * 10.f);
          }
        }
      }
      writePng8((std::filesystem::path(o.render_dir) / ("view_" + std::to_string(v) + ".png")).string(), img);
    }
    std::cerr << "eval: wrote " << views.size() << " held-out views to " << o.render_dir
              << " (top: simulator, map colour, silhouette; bottom: depths, |error|·10)\n";
  }
  std::cout << text;
  return 0;
}

// Two runs side by side per budget (the demo's geometric vs occamview), and how often the second
// changed the geometric choice.
// The changed planning steps of run B from its planning_scene.jsonl: frame, the geometric choice
// and B's choice with IG_geo and AC; with `figures_dir`, a top-down figure of each.
void listChangedSteps(const std::string& b_dir, const std::string& method, const std::string& figures_dir) {
  namespace fs = std::filesystem;
  const fs::path scene_log = fs::path(b_dir) / "planning_scene.jsonl";
  if (!fs::exists(scene_log)) return;
  const auto cfg = readJsonFile((fs::path(b_dir) / "config.json").string());
  const double hfov = cfg.contains("config") ? cfg["config"].value("hfov_deg", 90.0) : 90.0;
  auto acText = [](const nlohmann::json& c) { return c["ac"].is_number() ? fmt(c["ac"].get<double>(), 1) : std::string("-"); };
  int n = 0;
  for (const auto& st : readPlanningLog(scene_log.string())) {
    if (!st.contains("chosen")) continue;
    const std::size_t ci = st["chosen"].get<std::size_t>(), gi = st["geometric_choice"].get<std::size_t>();
    if (ci == gi) continue;
    const auto& c = st["candidates"][ci];
    const auto& g = st["candidates"][gi];
    const int frame = st["frame"].get<int>();
    std::cout << "  frame " << frame << ": geometric " << g["key"] << " (IG_geo " << fmt(g["ig_geo"].get<double>(), 4) << ", AC "
              << acText(g) << ") -> " << method << " " << c["key"] << " (IG_geo " << fmt(c["ig_geo"].get<double>(), 4) << ", AC "
              << acText(c) << "), |C_floor| " << st["floor"].size() << ", " << st["objects"].size() << " objects";
    if (!figures_dir.empty()) {
      fs::create_directories(figures_dir);
      char name[32];
      std::snprintf(name, sizeof name, "step_f%04d", frame);
      stepFigure(st, hfov, "frame " + std::to_string(frame) + ": geometric (blue) vs " + method + " (orange)",
                 fs::path(figures_dir) / name, scene_log.string());
      std::cout << " -> " << (fs::path(figures_dir) / name).string() << ".png";
    }
    std::cout << "\n";
    ++n;
  }
  if (n == 0) std::cout << "  (no changed step)\n";
}

int compareRuns(const std::string& a_dir, const std::string& b_dir, const std::string& figures_dir) {
  const RunMetrics a = readRunMetrics(a_dir), b = readRunMetrics(b_dir);
  const bool common = std::any_of(a.budgets.begin(), a.budgets.end(), [&](const BudgetRecord& x) { return b.at(x.budget); });
  if (!common) {
    auto list = [](const RunMetrics& m) {
      std::string s;
      for (const auto& x : m.budgets) s += (s.empty() ? "f" : ", f") + std::to_string(x.budget);
      return s.empty() ? std::string("none") : s;
    };
    throw ConfigError("compare: " + a_dir + " (budgets " + list(a) + ") and " + b_dir + " (budgets " + list(b) +
                      ") have no budget in common; nothing to compare");
  }
  const std::string an = a.method.empty() ? "A" : a.method, bn = b.method.empty() ? "B" : b.method;
  std::cout << "\n"
            << (a.scene.empty() ? "?" : a.scene) << ", seed " << a.seed << ": " << an << " vs " << bn << "\n"
            << "| budget | C.R. obs " << an << " | C.R. obs " << bn << " | Δ | Comp. obs " << an << " | Comp. obs " << bn
            << " | Δ | Obj. Comp. " << an << " | Obj. Comp. " << bn << " |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& ba : a.budgets) {
    const BudgetRecord* bb = b.at(ba.budget);
    if (!bb) continue;
    const PointMetrics &oa = ba.metrics.observable, &ob = bb->metrics.observable;
    const double ca = oa.completion_ratio_pct, cb = ob.completion_ratio_pct;
    const double pa = oa.completion_cm, pb = ob.completion_cm;
    std::cout << "| f" << ba.budget << " | " << fmt(ca) << " | " << fmt(cb) << " | " << fmt(cb - ca) << " | " << fmt(pa) << " | "
              << fmt(pb) << " | " << fmt(pb - pa) << " | " << fmt(ba.metrics.objects_observable.completion_cm) << " | "
              << fmt(bb->metrics.objects_observable.completion_cm) << " |\n";
  }
  const auto log = readPlanningLog((std::filesystem::path(b_dir) / "planning.jsonl").string());
  int steps = 0, changed = 0, fallbacks = 0;
  double floor_sum = 0;
  int floor_n = 0;
  for (const auto& j : log) {
    if (!j.contains("changed_choice")) continue;
    ++steps;
    changed += j["changed_choice"].get<bool>();
    fallbacks += j.contains("fallback");
    if (j.contains("selection") && j["selection"].contains("floor_size")) {
      floor_sum += j["selection"]["floor_size"].get<double>();
      ++floor_n;
    }
  }
  std::cout << bn << " changed the geometric choice at " << changed << " of " << steps << " planning steps (fell back at "
            << fallbacks << "; mean |C_floor| " << (floor_n ? fmt(floor_sum / floor_n, 1) : std::string("-")) << ")\n";
  if (changed > 0) listChangedSteps(b_dir, bn, figures_dir);
  return 0;
}

// Recomputes an OccamView selection from a --dump-planning file alone and compares.
int selectFromDump(const std::string& file) {
  PlanningDump d = loadPlanningDump(file);
  if (d.method != "occamview") {
    throw ConfigError(file + ": a dump of method '" + d.method +
                      "'; select recomputes OccamView's selection (method occamview) from its dump");
  }
  OccamViewSelector sel(d.config);
  const Selection r = sel.select(SelectionContext{d.grid, d.camera, &d.memory, Pose::Identity(), d.frame}, d.candidates);
  // Compared where both computed AC (NaN: pruned, see occamview.prune).
  double max_diff = 0;
  std::size_t both = 0;
  if (d.ac.size() == sel.diagnostics().candidate_ac.size())
    for (std::size_t k = 0; k < d.ac.size(); ++k) {
      if (std::isnan(d.ac[k]) || std::isnan(sel.diagnostics().candidate_ac[k])) continue;
      ++both;
      max_diff = std::max(max_diff, std::abs(d.ac[k] - sel.diagnostics().candidate_ac[k]));
    }
  std::cout << file << ": " << d.candidates.size() << " candidates, " << d.memory.objects().size()
            << " objects; recomputed choice " << r.index << " (" << toString(r.reason) << (r.note.empty() ? "" : ", " + r.note)
            << "), dumped " << d.chosen << "; |C_floor| " << sel.diagnostics().floor_set.size() << "; max |ΔAC| " << max_diff
            << " over the " << both << " candidates scored in both\n";
  return r.index == d.chosen && max_diff == 0 && d.ac.size() == sel.diagnostics().candidate_ac.size() ? 0 : 3;
}

}  // namespace

void registerRunCommands(CLI::App& app, Action& action) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* r = app.add_subcommand("run", "Run one frame-budgeted episode and evaluate it at each budget");
  r->add_option("--scene", o->scene_dir, "Scene directory (occamview scene import …)");
  r->add_option("--method", o->method, "View selector (geometric)");
  r->add_option("--budgets", o->budgets_text, "Comma-separated frame budgets (default 40,80,120,160,200)");
  r->add_option("--seed", o->seed, "Episode seed (default 0)")->check(nonNegativeInteger());
  r->add_option("--threads", o->threads, "OpenMP threads (0 = default)")->check(nonNegativeInteger());
  r->add_option("--config", o->config_file, "YAML config (occamview run --print-config shows every field)");
  r->add_option("--set", o->sets, "Override one setting, e.g. --set mapper.iterations=10 (repeatable)");
  r->add_option("-o,--output", o->out_dir, "Run directory to write (refused if it holds anything but a run)");
  r->add_flag("--overwrite", o->overwrite, "Replace the run directory at -o (never a directory of other files)");
  r->add_option("--dump-planning", o->dump_dir, "Write everything each selection used, one JSON per planning step");
  r->add_option("--export-frames", o->export_dir,
                "Also write every frame in the TUM RGB-D layout to this new directory (occamview replay reads it)");
  r->add_flag("--print-config", o->print_config, "Print the resolved config as commented YAML and exit");
  r->add_flag("-q,--quiet", o->quiet, "No progress output");
  addCacheFlags(r, &o->cache);
  r->callback([&action, o] { action = [o] { return runEpisode(*o); }; });

  auto rp = std::make_shared<ReplayCliOptions>();
  CLI::App* re = app.add_subcommand(
      "replay", "Run the mapper, detection, the object memory and the planning records on a recorded RGB-D sequence");
  re->add_option("dir", rp->replay.dir, "TUM-layout directory (rgb.txt, depth.txt, groundtruth.txt, camera.json)");
  re->add_option("--color", rp->replay.color_file, "One colour image instead of a directory (with --depth and --camera)");
  re->add_option("--depth", rp->replay.depth_file, "Its 16-bit depth image");
  re->add_option("--camera", rp->replay.recording.camera_file, "Camera file (default DIR/camera.json)");
  re->add_option("--trajectory", rp->replay.recording.trajectory_file, "TUM trajectory (default DIR/groundtruth.txt)");
  re->add_option("--max-difference", rp->replay.recording.max_difference,
                 "Largest timestamp difference when associating colour, depth and poses, s (0.02)");
  re->add_option("--depth-scale", rp->replay.recording.depth_scale, "Depth PNG units per metre (camera file's, else 5000)");
  re->add_option("--every", rp->replay.recording.every,
                 "A planning step every N frames (default: an export's own steps, else 10)")
      ->check(CLI::PositiveNumber);
  re->add_option("--max-frames", rp->replay.recording.max_frames, "Replay at most N frames")->check(CLI::PositiveNumber);
  re->add_option("--scene", rp->run.scene_dir, "Scene the recording was made in: the grid's bounds and the evaluation");
  re->add_option("--method", rp->run.method, "View selector whose choices are recorded (occamview)");
  re->add_option("--budgets", rp->run.budgets_text, "Comma-separated frame budgets (cut to the recording's length)");
  re->add_option("--seed", rp->run.seed, "Seed (default 0)")->check(nonNegativeInteger());
  re->add_option("--threads", rp->run.threads, "OpenMP threads (0 = default)")->check(nonNegativeInteger());
  re->add_option("--config", rp->run.config_file, "YAML config");
  re->add_option("--set", rp->run.sets, "Override one setting (repeatable); detector.type defaults to segments");
  re->add_option("-o,--output", rp->run.out_dir, "Run directory to write");
  re->add_flag("--overwrite", rp->run.overwrite, "Replace the run directory at -o");
  re->add_flag("--boxes", rp->boxes, "Write each detection update's boxes (boxes_NNNNNN.png, detections.jsonl)");
  re->add_flag("-q,--quiet", rp->run.quiet, "No progress output");
  addCacheFlags(re, &rp->run.cache);
  re->callback([&action, rp] { action = [rp] { return replayCommand(*rp); }; });

  auto pair = std::make_shared<std::vector<std::string>>();
  auto figs = std::make_shared<std::string>();
  CLI::App* cp = app.add_subcommand(
      "compare", "Two run directories side by side per budget, and the steps where B changed the geometric choice");
  cp->add_option("runs", *pair, "RUN_A RUN_B")->required()->expected(2);
  cp->add_option("--figures", *figs, "Write a top-down figure of each changed step here (step_fNNNN.png/.svg)");
  cp->callback([&action, pair, figs] { action = [pair, figs] { return compareRuns((*pair)[0], (*pair)[1], *figs); }; });

  auto dump_file = std::make_shared<std::string>();
  CLI::App* sd =
      app.add_subcommand("select", "Recompute an OccamView selection from a planning dump alone (exit 3 if it differs)");
  sd->add_option("--dump", *dump_file, "step_*.json written by run --dump-planning")->required();
  sd->callback([&action, dump_file] { action = [dump_file] { return selectFromDump(*dump_file); }; });

  auto run_dir = std::make_shared<std::string>();
  auto csv = std::make_shared<bool>(false);
  CLI::App* su = app.add_subcommand("summary", "Print the metrics table of a run directory");
  su->add_option("run", *run_dir, "Run directory (occamview run -o …)")->required();
  su->add_flag("--csv", *csv,
               "One CSV line per budget: run,budget,cr_obs,comp_obs,acc_obs,objcomp_obs,cr_all,comp_all,travelled_m");
  su->callback([&action, run_dir, csv] { action = [run_dir, csv] { return summary(*run_dir, *csv); }; });

  auto e = std::make_shared<EvalOptions>();
  CLI::App* ev = app.add_subcommand("eval", "Score a 3DGS map (any Inria-layout PLY) against a scene's ground truth");
  ev->add_option("--scene", e->scene_dir, "Scene directory")->required();
  ev->add_option("--map", e->map_file, "3DGS PLY")->required();
  ev->add_option("--config", e->config_file, "YAML config (its eval and camera settings are used)");
  ev->add_option("--threads", e->threads, "OpenMP threads (0 = default)")->check(nonNegativeInteger());
  ev->add_option("-o,--output", e->out_file, "metrics JSON to write");
  ev->add_option("--labels", e->labels_file, "PLY of per-GT-point coverage labels to write");
  ev->add_option("--render-dir", e->render_dir, "Write the held-out views (simulator vs map) as PNGs here");
  ev->add_flag("--overwrite", e->overwrite, "Replace the files at -o and --labels and the views at --render-dir");
  addCacheFlags(ev, &e->cache);
  ev->callback([&action, e] { action = [e] { return evalMap(*e); }; });
}

}  // namespace occamview::cli
