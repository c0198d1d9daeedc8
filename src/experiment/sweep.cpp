#include "occamview/experiment/sweep.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/scope_timer.h"
#include "occamview/episode/episode.h"
#include "occamview/episode/episode_config.h"
#include "occamview/eval/metrics_json.h"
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

void checkProtocolScenes(const Protocol& p) {
  std::unique_ptr<Sh3dLibrary> lib;
  std::vector<std::string> homes;
  for (const auto& s : p.scenes) {
    if (!s.dir.empty()) {
      if (!isSceneDir(s.dir))
        throw NotFoundError(p.path + ": scenes: " + s.name + ": dir '" + s.dir + "' is not a scene directory");
      continue;
    }
    if (!lib) {
      lib = std::make_unique<Sh3dLibrary>(Sh3dLibrary::defaultJarPath());
      homes = lib->homeNames();
    }
    if (std::find(homes.begin(), homes.end(), s.home) == homes.end()) {
      throw NotFoundError(p.path + ": scenes: " + s.name + ": no Sweet Home 3D home '" + s.home +
                          "' (occamview scene list-sh3d)");
    }
    if (!s.room.empty()) {
      try {
        findSh3dRoom(lib->loadHome(s.home), s.room);
      } catch (const NotFoundError& e) {
        throw NotFoundError(p.path + ": scenes: " + s.name + ": " + e.what());
      }
    }
  }
}

namespace {

// What decides an episode's result, for --reuse (see sweep.h): the config without the three keys
// that change no metric at a budget both runs reach, and the scene's name and source.
std::string reuseKey(nlohmann::json config, const nlohmann::json& scene) {
  config.erase("budgets");
  config.erase("num_threads");
  if (config.contains("occamview") && config["occamview"].is_object()) config["occamview"].erase("prune");
  return config.dump() + "\n" + scene.value("name", "") + "\n" + scene.value("source", "");
}

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every regular file under a and b, by relative path, byte for byte.
bool sameTree(const fs::path& a, const fs::path& b) {
  std::map<std::string, fs::path> fa, fb;
  for (const auto& e : fs::recursive_directory_iterator(a))
    if (e.is_regular_file()) fa[fs::relative(e.path(), a).string()] = e.path();
  for (const auto& e : fs::recursive_directory_iterator(b))
    if (e.is_regular_file()) fb[fs::relative(e.path(), b).string()] = e.path();
  if (fa.size() != fb.size()) return false;
  for (const auto& [rel, pa] : fa) {
    const auto it = fb.find(rel);
    if (it == fb.end() || fs::file_size(pa) != fs::file_size(it->second) || fileBytes(pa) != fileBytes(it->second)) return false;
  }
  return true;
}

// Hard links where the file system allows, copies where it does not (another device).
void linkTree(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const auto& e : fs::recursive_directory_iterator(from)) {
    const fs::path dst = to / fs::relative(e.path(), from);
    if (e.is_directory()) {
      fs::create_directories(dst);
    } else if (e.is_regular_file()) {
      std::error_code ec;
      fs::create_hard_link(e.path(), dst, ec);
      if (ec) fs::copy_file(e.path(), dst);
    }
  }
}

struct ReuseSource {
  fs::path dir, scene_dir;
  std::optional<RunMetrics> metrics;  // read when first needed; empty: not a readable metrics.json
  bool metrics_read = false;
  std::string revision;
};

// The finished episodes of the --reuse sweeps, by reuseKey; built once per sweep.
class ReuseIndex {
 public:
  explicit ReuseIndex(const std::vector<std::string>& roots) {
    for (const auto& root : roots) {
      const fs::path eps = fs::path(root) / "episodes";
      if (!fs::is_directory(eps))
        throw NotFoundError("--reuse: " + root + " has no episodes/ (is it a sweep's results directory?)");
      for (const auto& e : fs::recursive_directory_iterator(eps)) {
        if (!e.is_directory() || e.path().extension() == ".partial" || !fs::exists(e.path() / "config.json")) continue;
        if (!episodeComplete(e.path().string())) continue;
        const auto c = nlohmann::json::parse(fileBytes(e.path() / "config.json"), nullptr, false);
        if (c.is_discarded() || !c.contains("config") || !c.contains("scene")) continue;
        ReuseSource src;
        src.dir = e.path();
        src.revision = c.value("git_revision", "");
        // The scene directory as recorded (relative to where that sweep ran), else the sweep's own
        // scenes/<name> (the importer's cache, where imported scenes live).
        const fs::path recorded = c["scene"].value("dir", "");
        src.scene_dir = fs::exists(recorded / "scene.json") ? recorded : fs::path(root) / "scenes" / recorded.filename();
        by_key_[reuseKey(c["config"], c["scene"])].push_back(std::move(src));
      }
    }
  }

  /// A source for an episode of this grid, or nullptr.
  const ReuseSource* find(const EpisodeConfig& cfg, const Scene& scene, const fs::path& scene_dir) {
    const nlohmann::json sc = {{"name", scene.name}, {"source", scene.source}};
    // The config as the episode would record it (floor levels from the scene, seeds pushed down).
    const auto it = by_key_.find(reuseKey(nlohmann::json::parse(episodeConfigJson(resolvedEpisodeConfig(scene, cfg))), sc));
    if (it == by_key_.end()) return nullptr;
    for (auto& src : it->second) {
      if (!fs::exists(src.scene_dir / "scene.json")) continue;
      const std::string pair = fs::absolute(src.scene_dir).string() + "\n" + fs::absolute(scene_dir).string();
      auto same = same_scene_.find(pair);
      if (same == same_scene_.end()) same = same_scene_.emplace(pair, sameTree(src.scene_dir, scene_dir)).first;
      if (!same->second) continue;
      if (!src.metrics_read) {
        src.metrics_read = true;
        try {
          src.metrics = readRunMetrics(src.dir.string());
        } catch (const Error&) {  // unreadable: not a source
        }
      }
      bool all = src.metrics.has_value();
      for (int b : cfg.budgets) all = all && src.metrics->at(b) != nullptr;
      if (all) return &src;
    }
    return nullptr;
  }

 private:
  std::map<std::string, std::vector<ReuseSource>> by_key_;
  std::map<std::string, bool> same_scene_;
};

}  // namespace

void parseShard(const std::string& text, int& index, int& count) {
  const auto bad = [&] { return ConfigError("--shard: '" + text + "' is not i/n with integers 0 <= i < n (e.g. 0/4)"); };
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) throw bad();
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  if (a.size() > 9 || b.size() > 9 || a.find_first_not_of("0123456789") != std::string::npos ||
      b.find_first_not_of("0123456789") != std::string::npos) {
    throw bad();
  }
  index = std::stoi(a);
  count = std::stoi(b);
  if (count < 1 || index >= count) throw bad();
}

bool episodeComplete(const std::string& dir) {
  if (!fs::exists(fs::path(dir) / "metrics.json")) return false;
  try {
    return readRunMetrics(dir).complete;
  } catch (const Error&) {  // unreadable or not metrics.json: not finished
    return false;
  }
}

namespace {

// The protocol the results came from, next to them, for the report.
void copyProtocol(const Protocol& p, const std::string& out_dir) {
  std::ifstream in(p.path);
  std::stringstream ss;
  ss << in.rdbuf();
  writeFileAtomically((fs::path(out_dir) / ("protocol_" + p.name + ".yaml")).string(), ss.str());
}

// Links a finished episode of another sweep into `dir` (through `partial`), with a note of where
// it came from.
void reuseEpisode(const ReuseSource& src, const fs::path& partial, const fs::path& dir) {
  linkTree(src.dir, partial);
  const nlohmann::json note = {{"source", fs::absolute(src.dir).lexically_normal().string()},
                               {"source_git_revision", src.revision},
                               {"ignored_keys", {"budgets", "num_threads", "occamview.prune"}}};
  writeFileAtomically((partial / "reused_from.json").string(), note.dump(2) + "\n");
  fs::create_directories(dir.parent_path());
  fs::rename(partial, dir);
}

// An episode's lock (`<dir>.lock`, flock): two sweeps into one results directory never run the
// same episode. The kernel releases it when its holder exits, even by kill -9, so a lock file
// left behind never blocks a resume; the file only says who held it last.
class EpisodeLock {
 public:
  explicit EpisodeLock(const fs::path& dir) : path_(dir.string() + ".lock") {
    std::error_code ec;
    fs::create_directories(dir.parent_path(), ec);
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError("cannot open the episode lock " + path_ + ": " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char buf[512] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      holder_ = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("another process");
      while (!holder_.empty() && (holder_.back() == '\n' || holder_.back() == ' ')) holder_.pop_back();
      ::close(fd_);
      fd_ = -1;
      return;
    }
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    const std::string who =
        "pid " + std::to_string(getpid()) + " on " + host + " since " + std::to_string(std::time(nullptr)) + " (Unix time)\n";
    if (::ftruncate(fd_, 0) == 0) {
      [[maybe_unused]] const ssize_t w = ::pwrite(fd_, who.data(), who.size(), 0);
    }
  }
  ~EpisodeLock() {
    if (fd_ < 0) return;
    ::unlink(path_.c_str());  // while still held: a waiting sweep opens a new file and re-checks
    ::close(fd_);
  }
  EpisodeLock(const EpisodeLock&) = delete;
  EpisodeLock& operator=(const EpisodeLock&) = delete;
  bool held() const { return fd_ >= 0; }
  const std::string& holder() const { return holder_; }

 private:
  std::string path_, holder_;
  int fd_ = -1;
};

// The progress line of a finished episode.
std::string episodeLine(const Protocol& p, const EpisodeSpec& e, const EpisodeResult& r, double seconds) {
  const auto& last = r.budgets.back().metrics.observable;
  char line[512];
  std::snprintf(line, sizeof line, "%s / %s / seed %llu: f%d C.R. obs %.2f %%, Comp. obs %.2f cm, %.0f s",
                p.scenes[e.scene].name.c_str(), p.methods[e.method].name.c_str(), static_cast<unsigned long long>(e.seed),
                r.budgets.back().budget, last.completion_ratio_pct, last.completion_cm, seconds);
  return line;
}

}  // namespace

SweepSummary runSweep(const Protocol& p, const std::string& out_dir, const SweepOptions& o) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw ConfigError("--shard: " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) +
                      " is not i/n with 0 <= i < n");
  }
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  copyProtocol(p, out_dir);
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
  std::unique_ptr<ReuseIndex> reuse;
  if (!o.reuse.empty()) reuse = std::make_unique<ReuseIndex>(o.reuse);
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
    const EpisodeLock lock(dir);
    if (!lock.held()) {
      sum.held.push_back(e.relativeDir(p) + ": " + lock.holder());
      continue;
    }
    if (episodeComplete(dir.string())) {  // finished by the sweep that held it a moment ago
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
    if (const ReuseSource* src = reuse ? reuse->find(cfg, scene, scene_dir) : nullptr) {
      reuseEpisode(*src, partial, dir);
      ++sum.reused;
      ++prog.done;
      ++prog.reused;
      prog.last = p.scenes[e.scene].name + " / " + p.methods[e.method].name + " / seed " + std::to_string(e.seed) + ": reused " +
                  src->dir.string();
      prog.elapsed_s = secondsSince(t0);
      if (o.progress) o.progress(prog);
      continue;
    }
    const auto te = std::chrono::steady_clock::now();
    Episode ep(scene, cfg, partial.string(), scene_dir);
    ep.setCache(o.cache);
    const EpisodeResult r = ep.run(o.stop);
    if (r.interrupted) {
      sum.interrupted = true;
      break;
    }
    fs::create_directories(dir.parent_path());
    fs::rename(partial, dir);
    if (r.eval_cache == CacheOutcome::kHit) ++sum.cache_hits;
    if (r.eval_cache == CacheOutcome::kMiss || r.eval_cache == CacheOutcome::kRejected) ++sum.cache_misses;
    const double s = secondsSince(te);
    run_s += s;
    ++sum.ran;
    ++prog.done;
    prog.last = episodeLine(p, e, r, s);
    prog.elapsed_s = secondsSince(t0);
    const std::size_t left = prog.shard_total - prog.done - prog.skipped;
    prog.eta_s = sum.ran ? run_s / static_cast<double>(sum.ran) * static_cast<double>(left) : 0;
    if (o.progress) o.progress(prog);
  }
  sum.wall_s = secondsSince(t0);
  return sum;
}

}  // namespace occamview
