// occamview sweep … (a protocol's grid, resumable, sharded).

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <thread>
#include <vector>

#ifdef OCCAMVIEW_HAVE_MPI
#include <mpi.h>
#endif

#include "commands.h"
#include "occamview/core/error.h"
#include "occamview/experiment/report.h"
#include "occamview/experiment/sweep.h"
#include "occamview/experiment/viewer_export.h"

namespace occamview::cli {

namespace {

std::atomic<bool> g_sweep_stop{false};
extern "C" void onSweepSigint(int) {
  g_sweep_stop = true;
  std::signal(SIGINT, SIG_DFL);
}

struct SweepOptionsCli {
  std::string protocol, out_dir, shard = "0/1";
  std::vector<std::string> reuse;
  int threads = 0, jobs = 1;
  bool dry_run = false, quiet = false;
  bool no_bar = false;  // a job of --jobs: progress as lines, never a bar
  CacheOptions cache;
};

int sweep(const SweepOptionsCli& o);

// --jobs N: N processes, each a shard of this shard (job j of shard i/n takes shard i + n·j of
// n·N), each with threads/N OpenMP threads unless --threads says otherwise. Forked before any
// OpenMP thread or MPI exists. Ctrl-C reaches every job (one process group), each stops after its
// running episode; the exit status is the first non-zero one of the jobs.
int sweepJobs(const SweepOptionsCli& o, int shard_index, int shard_count) {
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE")) {
    throw ConfigError("--jobs cannot be combined with mpirun (the ranks are the jobs)");
  }
  if (o.out_dir.empty()) throw ConfigError("-o/--output is required");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = o.threads > 0 ? o.threads : std::max(1, cores / o.jobs);
  std::cout.flush();
  std::cerr.flush();
  std::vector<pid_t> jobs;
  for (int j = 0; j < o.jobs; ++j) {
    const pid_t pid = fork();
    if (pid < 0) {
      for (pid_t k : jobs) kill(k, SIGINT);
      throw IoError(std::string("--jobs: cannot start a job: ") + std::strerror(errno));
    }
    if (pid == 0) {
      SweepOptionsCli c = o;
      c.jobs = 1;
      c.threads = threads;
      c.no_bar = true;
      c.shard = std::to_string(shard_index + shard_count * j) + "/" + std::to_string(shard_count * o.jobs);
      int rc = 1;
      try {
        rc = sweep(c);
      } catch (const std::exception& e) {
        std::cerr << "occamview: error: " << shownValue(e.what(), 4000) << "\n";
      }
      std::cout.flush();
      std::cerr.flush();
      _exit(rc);
    }
    jobs.push_back(pid);
  }
  // The jobs take Ctrl-C themselves; this process only waits for them.
  const auto old = std::signal(SIGINT, SIG_IGN);
  int rc = 0;
  for (pid_t pid : jobs) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    const int job_rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (rc == 0) rc = job_rc;
  }
  std::signal(SIGINT, old);
  return rc;
}

// ", evaluation cache 11 hits / 1 miss" for the summary line.
std::string cacheLine(const SweepSummary& s) {
  if (s.cache_hits + s.cache_misses == 0) return ", evaluation cache off";
  return ", evaluation cache " + std::to_string(s.cache_hits) + " hit" + (s.cache_hits == 1 ? "" : "s") + " / " +
         std::to_string(s.cache_misses) + " miss" + (s.cache_misses == 1 ? "" : "es");
}

int sweep(const SweepOptionsCli& o) {
  SweepOptions so;
  parseShard(o.shard, so.shard_index, so.shard_count);
  const Protocol p = loadProtocol(o.protocol);
  if (o.jobs > 1 && !o.dry_run) return sweepJobs(o, so.shard_index, so.shard_count);
  so.threads = o.threads;
  so.reuse = o.reuse;
  so.cache = o.cache;
#ifdef OCCAMVIEW_HAVE_MPI
  // Under mpirun every rank takes the episodes with index % size == rank (the static shard of
  // --shard rank/size): episodes are deterministic, so the merged results equal one process.
  bool mpi = std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr;
  int rank = 0, size = 1;
  if (mpi) {
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1) {
      if (o.shard != "0/1") throw ConfigError("--shard cannot be combined with mpirun (the ranks are the shards)");
      so.shard_index = rank;
      so.shard_count = size;
    }
  }
  struct Finalize {
    bool on;
    ~Finalize() {
      if (on) {
        MPI_Barrier(MPI_COMM_WORLD);
        MPI_Finalize();
      }
    }
  } finalize{mpi};
#endif
  const auto grid = expandGrid(p);
  if (o.dry_run) {
    checkProtocolScenes(p);
    std::size_t mine = 0;
    for (const auto& e : grid) {
      if (static_cast<int>(e.index % static_cast<std::size_t>(so.shard_count)) != so.shard_index) continue;
      ++mine;
      const EpisodeConfig c = episodeConfig(p, e);
      std::cout << e.relativeDir(p) << "  method=" << c.method << " detector=" << c.detector_type << "/" << c.detector_noise
                << " shell=" << (c.grid.shell == ShellRule::kResolve ? "resolve" : "activegamer")
                << " surface_dist=" << c.grid.surface_dist_m << " camera=" << c.width << "x" << c.height << "\n";
    }
    std::cout << p.name << ": " << grid.size() << " episodes (" << p.scenes.size() << " scenes × " << p.methods.size()
              << " methods × " << p.seeds.size() << " seeds), " << mine << " in shard " << o.shard
              << "; every config validated, every scene found\n";
    return 0;
  }
  if (o.out_dir.empty()) throw ConfigError("-o/--output is required");
  const bool tty = isatty(STDERR_FILENO) != 0 && !o.quiet && !o.no_bar;
  so.progress = [&](const SweepProgress& pr) {
    if (o.quiet) return;
    const std::size_t finished = pr.done + pr.skipped;
    if (tty) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "sweep: %s\n", pr.last.c_str());
    if (tty) {
      const int width = 30, filled = pr.shard_total ? static_cast<int>(width * finished / pr.shard_total) : 0;
      std::fprintf(
          stderr, "[%s%s] %zu/%zu episodes | %.0f s, ETA %.0f s", std::string(static_cast<std::size_t>(filled), '#').c_str(),
          std::string(static_cast<std::size_t>(width - filled), '.').c_str(), finished, pr.shard_total, pr.elapsed_s, pr.eta_s);
      std::fflush(stderr);
    }
  };
  g_sweep_stop = false;
  std::signal(SIGINT, onSweepSigint);
  so.stop = &g_sweep_stop;
  const SweepSummary s = runSweep(p, o.out_dir, so);
  std::signal(SIGINT, SIG_DFL);
  if (tty) std::fprintf(stderr, "\n");
  std::cout << p.name << " shard " << so.shard_index << "/" << so.shard_count << ": " << s.shard << " of " << s.grid
            << " episodes; " << s.skipped << " already finished, " << s.reused << " reused, " << s.ran << " run in "
            << static_cast<long>(s.wall_s) << " s" << (s.ran ? cacheLine(s) : std::string())
            << (s.interrupted ? " (interrupted: rerun the same command to resume)" : "") << "; results in " << o.out_dir << "\n";
  if (!s.held.empty()) {
    std::cerr << "sweep: " << s.held.size() << " episodes were left to another sweep running them in " << o.out_dir
              << " (rerun this command when it has finished to check):\n";
    for (const auto& h : s.held) std::cerr << "  " << h << "\n";
  }
  return s.interrupted ? 130 : 0;
}

struct ReportOptionsCli {
  std::vector<std::string> dirs;
  std::string out_dir = "report";
  bool allow_incomplete = false;
  bool viewers = false;
  bool overwrite = false;
};

int report(const ReportOptionsCli& o) {
  const ReportSummary s = writeReport(o.dirs, o.out_dir, o.allow_incomplete, o.viewers, o.overwrite);
  for (const auto& k : s.skipped) std::cerr << "report: left out " << k << "\n";
  std::cout << "report of " << s.episodes << " episodes: " << s.tables.size() << " tables, " << s.figures.size() << " figures"
            << (o.viewers ? ", " + std::to_string(s.viewers.size()) + " episode viewers" : std::string()) << "; " << o.out_dir
            << "/index.html\n";
  return 0;
}

struct ViewOptionsCli {
  std::vector<std::string> runs;
  std::string out_dir = "viewer";
  std::string scene_dir;
  std::size_t max_triangles = ViewerOptions{}.max_mesh_triangles;
  bool quiet = false;
};

int view(const ViewOptionsCli& o) {
  ViewerOptions vo;
  vo.scene_dir = o.scene_dir;
  vo.max_mesh_triangles = o.max_triangles;
  const ViewerSummary s = writeViewer(o.runs, o.out_dir, vo);
  for (const auto& w : s.warnings) std::cerr << "view: " << w << "\n";
  if (!o.quiet) {
    std::cout << "viewer of " << o.runs.size() << " run" << (o.runs.size() == 1 ? "" : "s") << ": " << s.files.size()
              << " files, " << std::fixed << std::setprecision(1) << static_cast<double>(s.bytes) / 1e6 << " MB; open "
              << s.index_html << "\n";
  }
  return 0;
}

}  // namespace

void registerExperimentCommands(CLI::App& app, Action& action) {
  auto o = std::make_shared<SweepOptionsCli>();
  CLI::App* s = app.add_subcommand("sweep", "Run every episode of a protocol (resumable; --shard i/n splits the grid)");
  s->add_option("protocol", o->protocol, "protocols/<name>.yaml")->required();
  s->add_option("-o,--output", o->out_dir, "Results directory");
  s->add_option("--shard", o->shard, "Run the episodes with index % n == i")->capture_default_str();
  s->add_option("--threads", o->threads, "OpenMP threads per episode (0 = default; with --jobs N: cores / N)")
      ->check(nonNegativeInteger());
  s->add_option("--jobs", o->jobs,
                "Episodes run at once, each in its own process (a shard of the shard); --jobs 2 on 2 cores is the fastest "
                "way through a protocol (docs/experiments.md)")
      ->check(CLI::Range(1, 256));
  s->add_option("--reuse", o->reuse,
                "A finished sweep whose identical episodes (same config but budgets/threads/prune, same scene, every "
                "budget reached) are hard-linked instead of run; repeatable")
      ->check(CLI::ExistingDirectory);
  s->add_flag("--dry-run", o->dry_run, "List the episodes and validate every config, run nothing");
  s->add_flag("-q,--quiet", o->quiet, "No progress output");
  addCacheFlags(s, &o->cache);
  s->callback([&action, o] { action = [o] { return sweep(*o); }; });

  auto r = std::make_shared<ReportOptionsCli>();
  CLI::App* rc = app.add_subcommand("report", "Tables (md, csv, tex), statistics, figures and index.html from sweep results");
  rc->add_option("results", r->dirs, "Results directories written by occamview sweep")->required();
  rc->add_option("-o,--output", r->out_dir, "Report directory (missing, empty, or a report with --overwrite)")
      ->capture_default_str();
  rc->add_flag("--overwrite", r->overwrite, "Replace the report at -o (never a directory of other files)");
  rc->add_flag("--allow-incomplete", r->allow_incomplete,
               "Report only the (scene, seed) pairs every method finished; list what is left out (default: fail)");
  rc->add_flag("--viewer", r->viewers, "Also write the episode viewer of every scene and seed (viewer/) and link it");
  rc->callback([&action, r] { action = [r] { return report(*r); }; });

  auto v = std::make_shared<ViewOptionsCli>();
  CLI::App* vc = app.add_subcommand("view",
                                    "A web page (file://, no server) that replays episodes side by side: map, path, "
                                    "candidates, floor, choices, boxes, proxies, coverage");
  vc->add_option("runs", v->runs, "Episode run directories (two runs of one scene and seed: geometric and OccamView)")
      ->required()
      ->check(CLI::ExistingDirectory);
  vc->add_option("-o,--output", v->out_dir, "Viewer directory (a viewer written earlier is replaced)")->capture_default_str();
  vc->add_option("--scene", v->scene_dir, "GT scene directory (default: the one each run's config.json names)")
      ->check(CLI::ExistingDirectory);
  vc->add_option("--max-triangles", v->max_triangles, "Simplify larger GT meshes by vertex clustering")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  vc->add_flag("-q,--quiet", v->quiet, "Print nothing but warnings");
  vc->callback([&action, v] { action = [v] { return view(*v); }; });
}

}  // namespace occamview::cli
