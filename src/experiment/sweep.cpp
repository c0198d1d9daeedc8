#include "occamview/experiment/sweep.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/episode/episode.h"
#include "occamview/scene/scene_io.h"
#include "occamview/scene/sh3d_importer.h"

namespace occamview {

namespace fs = std::filesystem;

std::string ensureScene(const ProtocolScene& s, const std::string& out_dir) {
  if (!s.dir.empty()) return s.dir;
  const fs::path dir = fs::path(out_dir) / "scenes" / s.name;
  if (fs::exists(dir / "scene.json")) return dir.string();
  Sh3dImportOptions opt;
  opt.room = s.room;
  const Scene scene = Sh3dLibrary(Sh3dLibrary::defaultJarPath()).importHome(s.home, opt);
  // Shards may import the same scene at once: each writes its own copy and the first rename wins
  // (renaming onto an existing directory fails); the others drop theirs.
  const fs::path mine = uniqueTempPath(dir.string());
  writeSceneDir(scene, mine.string());
  std::error_code ec;
  fs::rename(mine, dir, ec);
  if (ec) {
    fs::remove_all(mine, ec);
    if (!fs::exists(dir / "scene.json")) throw IoError("cannot create the scene directory " + dir.string());
  }
  return dir.string();
}

bool episodeComplete(const std::string& dir) {
  std::ifstream in((fs::path(dir) / "metrics.json").string());
  if (!in) return false;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return !j.is_discarded() && j.value("complete", false);
}

SweepSummary runSweep(const Protocol& p, const std::string& out_dir, const SweepOptions& o) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw ConfigError("--shard: " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) + " is not i/n with 0 <= i < n");
  }
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  {  // the protocol the results came from, for the report
    std::ifstream in(p.path);
    std::stringstream ss;
    ss << in.rdbuf();
    writeFileAtomically((fs::path(out_dir) / ("protocol_" + p.name + ".yaml")).string(), ss.str());
  }
  const auto grid = expandGrid(p);
  SweepSummary sum;
  sum.grid = grid.size();
  std::vector<EpisodeSpec> mine;
  for (const auto& e : grid)
    if (static_cast<int>(e.index % static_cast<std::size_t>(o.shard_count)) == o.shard_index) mine.push_back(e);
  sum.shard = mine.size();
  SweepProgress prog;
  prog.shard_total = mine.size();
  double run_s = 0;
  for (const auto& e : mine) {
    if (o.stop && o.stop->load()) {
      sum.interrupted = true;
      break;
    }
    const fs::path dir = fs::path(out_dir) / e.relativeDir(p);
    if (episodeComplete(dir.string())) {
      ++sum.skipped;
      ++prog.skipped;
      continue;
    }
    const fs::path partial = dir.string() + ".partial";
    fs::remove_all(partial);  // an interrupted attempt
    fs::remove_all(dir);      // an incomplete one from an older layout
    EpisodeConfig cfg = episodeConfig(p, e);
    if (o.threads > 0) cfg.num_threads = o.threads;
    const std::string scene_dir = ensureScene(p.scenes[e.scene], out_dir);
    const Scene scene = readSceneDir(scene_dir);
    const auto te = std::chrono::steady_clock::now();
    Episode ep(scene, cfg, partial.string(), scene_dir);
    const EpisodeResult r = ep.run(o.stop);
    if (r.interrupted) {
      sum.interrupted = true;
      break;
    }
    fs::create_directories(dir.parent_path());
    fs::rename(partial, dir);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - te).count();
    run_s += s;
    ++sum.ran;
    ++prog.done;
    const auto& last = r.budgets.back().metrics.observable;
    char line[512];
    std::snprintf(line, sizeof line, "%s / %s / seed %llu: f%d C.R. obs %.2f %%, Comp. obs %.2f cm, %.0f s",
                  p.scenes[e.scene].name.c_str(), p.methods[e.method].name.c_str(), static_cast<unsigned long long>(e.seed),
                  r.budgets.back().budget, last.completion_ratio_pct, last.completion_cm, s);
    prog.last = line;
    prog.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t left = prog.shard_total - prog.done - prog.skipped;
    prog.eta_s = prog.done ? run_s / static_cast<double>(prog.done) * static_cast<double>(left) : 0;
    if (o.progress) o.progress(prog);
  }
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace occamview
