#pragma once
// The CLI's verbs. Each register function adds its subcommands to the app; when one of them is
// parsed, its callback stores the work to do in `action` (run by main, which reports errors).

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>

#include "occamview/core/image.h"
#include "occamview/eval/eval_cache.h"
#include "occamview/objects/detector.h"

namespace occamview::cli {

using Action = std::function<int()>;

/// An integer option that must be >= 0 ("--seed -1" is an error, not seed 0).
inline CLI::Validator nonNegativeInteger() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return "'" + s + "' is not an integer >= 0";
        return {};
      },
      "INTEGER >= 0");
}

/// A number for the terminal with `prec` decimals; "-" for NaN and infinities.
inline std::string fmt(double v, int prec = 2) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

/// --cache-dir DIR and --no-cache (run, sweep, eval): where the evaluator's per-scene preparation
/// is cached (docs/performance.md, The evaluation cache).
inline void addCacheFlags(CLI::App* cmd, CacheOptions* o) {
  cmd->add_option("--cache-dir", o->dir,
                  "Cache of the evaluator's per-scene preparation (default $XDG_CACHE_HOME/occamview or ~/.cache/occamview)");
  cmd->add_flag_function(
      "--no-cache", [o](std::int64_t) { o->enabled = false; }, "Prepare the evaluation from scratch; read and write no cache");
}

/// Box outlines (2 px, one colour per label) on a copy of the RGB image (detect, replay --boxes).
ImageRgb8 drawBoxes(const ImageRgb8& rgb, const std::vector<Detection>& dets);

void registerSceneCommands(CLI::App& app, Action& action);
void registerRenderCommand(CLI::App& app, Action& action);
void registerGridCommands(CLI::App& app, Action& action);
void registerPlanCommand(CLI::App& app, Action& action);
void registerRunCommands(CLI::App& app, Action& action);
void registerDetectCommand(CLI::App& app, Action& action);
void registerExperimentCommands(CLI::App& app, Action& action);

}  // namespace occamview::cli
