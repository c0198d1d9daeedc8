// occamview grid … and occamview plan …

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "commands.h"
#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/output_dir.h"
#include "occamview/occupancy/integrator.h"
#include "occamview/planning/astar_planner.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/planning/trajectory_smoother.h"
#include "occamview/scene/scene_io.h"
#include "occamview/sim/simulator.h"

namespace occamview::cli {

namespace {

struct GridOptions {
  std::string scene_dir, poses_file, out_file, grid_file, shell = "activegamer", integrator = "projective";
  double voxel = 0.05, margin = 0.0, surface_dist = 0.5, z = 1.2, hfov_deg = 90.0;
  int width = 300, height = 170, ppv = 4;
  bool top_down = false, overwrite = false;
};

OccupancyGridConfig gridConfig(const GridOptions& o) {
  OccupancyGridConfig c;
  c.voxel_size_m = o.voxel;
  c.margin_m = o.margin;
  c.surface_dist_m = o.surface_dist;
  if (o.shell == "activegamer")
    c.shell = ShellRule::kActiveGamer;
  else if (o.shell == "resolve")
    c.shell = ShellRule::kResolve;
  else
    throw ConfigError("--shell: '" + o.shell + "' is not activegamer or resolve");
  if (o.integrator == "projective")
    c.integrator = IntegratorType::kProjective;
  else if (o.integrator == "raycast")
    c.integrator = IntegratorType::kRaycast;
  else
    throw ConfigError("--integrator: '" + o.integrator + "' is not projective or raycast");
  c.validate();
  return c;
}

int gridBuild(const GridOptions& o) {
  prepareOutputFile(o.out_file, o.overwrite);
  const Scene s = readSceneDir(o.scene_dir);
  SimulatorConfig sc;
  sc.camera = PinholeCamera::fromHfov(o.width, o.height, degToRad(o.hfov_deg));
  Simulator sim(s, sc);
  OccupancyGrid grid(s.bounds_W, gridConfig(o));
  std::vector<Pose> poses;
  if (!o.poses_file.empty()) {
    for (const auto& p : readTumTrajectory(o.poses_file)) poses.push_back(p.T_W_C);
  } else {
    poses = roomSweepPoses(s);  // the default observation when no trajectory is given
  }
  double ms = 0;
  for (const Pose& T : poses) {
    const Frame f = sim.render(T);
    const auto t0 = std::chrono::steady_clock::now();
    integrateDepth(grid, f.depth, f.camera, T);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  grid.save(o.out_file);
  const VoxelCounts c = grid.counts();
  std::cout << "wrote " << o.out_file << ": " << grid.dims().transpose() << " voxels, " << poses.size()
            << " frames integrated in " << ms << " ms; occupied " << c.occupied << ", free " << c.free << ", free-near-surface "
            << c.free_near_surface << ", unknown " << c.unknown << "\n";
  return 0;
}

int gridSlice(const GridOptions& o) {
  prepareOutputFile(o.out_file, o.overwrite);
  const OccupancyGrid g = OccupancyGrid::load(o.grid_file);
  writePng8(o.out_file, o.top_down ? g.topDownImage(o.ppv) : g.sliceImage(o.z, o.ppv));
  std::cout << "wrote " << o.out_file << " (unknown grey, free green, free-near-surface blue, occupied red)\n";
  return 0;
}

int gridInfo(const GridOptions& o) {
  const OccupancyGrid g = OccupancyGrid::load(o.grid_file);
  const VoxelCounts c = g.counts();
  std::cout << "dims: " << g.dims().transpose() << "\norigin_m: " << g.origin_W().transpose() << "\nvoxel_m: " << g.voxelSize()
            << "\nsurface_dist_m: " << g.config().surface_dist_m
            << "\nshell: " << (g.config().shell == ShellRule::kResolve ? "resolve" : "activegamer")
            << "\noccupied: " << c.occupied << "\nfree: " << c.free << "\nfree_near_surface: " << c.free_near_surface
            << "\nunknown: " << c.unknown << "\n";
  return 0;
}

struct PlanOptions {
  std::string grid_file, from_text, to_text, planner = "rrt", out_file;
  bool overwrite = false;
  double yaw_from_deg = 0, yaw_to_deg = 0, snap_m = 1.0;
  std::uint64_t seed = 0;
  int max_iterations = 4000;
};

Vec3d parsePoint(const std::string& text, const std::string& what) {
  return parsePoseTum(text + " 0 0 0 1", what).translation().cast<double>();
}

int plan(const PlanOptions& o) {
  prepareOutputFile(o.out_file, o.overwrite);
  const OccupancyGrid g = OccupancyGrid::load(o.grid_file);
  Vec3d a = parsePoint(o.from_text, "--from"), b = parsePoint(o.to_text, "--to");
  if (o.snap_m > 0) {
    const CollisionChecker cc(g, CollisionConfig{}, Vec3d::Constant(1e9));
    if (auto p = cc.nearestFree(a, o.snap_m)) a = *p;
    if (auto p = cc.nearestFree(b, o.snap_m)) b = *p;
  }
  RrtConfig rc;  // the rrt.* settings every planner gets (the collision rule is all of theirs)
  rc.seed = o.seed;
  rc.max_iterations = o.max_iterations;
  const std::unique_ptr<PathPlanner> planner = plannerRegistry().create(o.planner, PlannerSetup{&g, rc});
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = planner->plan(a, b);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "plan " << a.transpose() << " -> " << b.transpose() << ": " << toString(r.status) << " after " << r.iterations
            << " iterations, " << ms << " ms";
  if (!r.ok()) {
    std::cout << "\n";
    return 3;
  }
  auto yawQ = [](double deg) {
    const double a_rad = degToRad(deg);
    return Eigen::Quaterniond(
        lookAt(Vec3f::Zero(), Vec3f(static_cast<float>(std::cos(a_rad)), static_cast<float>(std::sin(a_rad)), 0.f))
            .linear()
            .cast<double>());
  };
  const auto poses = smoothTrajectory(r.path_W, yawQ(o.yaw_from_deg), yawQ(o.yaw_to_deg));
  std::vector<StampedPose> out;
  for (std::size_t i = 0; i < poses.size(); ++i) out.push_back({static_cast<double>(i), poses[i]});
  writeTumTrajectory(o.out_file, out);
  std::cout << ", " << r.length_m() << " m, " << poses.size() << " frames; wrote " << o.out_file << "\n";
  return 0;
}

}  // namespace

void registerGridCommands(CLI::App& app, Action& action) {
  auto o = std::make_shared<GridOptions>();
  CLI::App* grid = app.add_subcommand("grid", "Occupancy grid: build from renders, inspect, slice images");
  grid->require_subcommand(1);
  CLI::App* b = grid->add_subcommand("build", "Integrate frames rendered at poses into an occupancy grid");
  b->add_option("--scene", o->scene_dir, "Scene directory")->required();
  b->add_option("--poses", o->poses_file, "TUM trajectory (default: a view sweep in every room)");
  b->add_option("--voxel-m", o->voxel, "Voxel size")->capture_default_str();
  b->add_option("--margin-m", o->margin, "Grid margin around the scene bounds")->capture_default_str();
  b->add_option("--surface-dist-m", o->surface_dist, "0.5 rooms, 0.3 homes")->capture_default_str();
  b->add_option("--shell", o->shell, "activegamer | resolve")->capture_default_str();
  b->add_option("--integrator", o->integrator, "projective | raycast")->capture_default_str();
  b->add_option("--width", o->width, "Image width")->capture_default_str();
  b->add_option("--height", o->height, "Image height")->capture_default_str();
  b->add_option("--hfov-deg", o->hfov_deg, "Horizontal field of view")->capture_default_str();
  b->add_option("-o,--output", o->out_file, "Grid file to write (its directories are created)")->required();
  b->add_flag("--overwrite", o->overwrite, "Replace the file at -o");
  b->callback([&action, o] { action = [o] { return gridBuild(*o); }; });
  CLI::App* s = grid->add_subcommand("slice", "Write a slice (or top-down) image of a grid");
  s->add_option("--grid", o->grid_file, "Grid file")->required();
  auto* z = s->add_option("--z", o->z, "Height of the slice, metres")->capture_default_str();
  s->add_flag("--top-down", o->top_down, "Column summary instead of a slice")->excludes(z);
  s->add_option("--pixels-per-voxel", o->ppv, "Scale")->capture_default_str();
  s->add_option("-o,--output", o->out_file, "PNG to write (its directories are created)")->required();
  s->add_flag("--overwrite", o->overwrite, "Replace the file at -o");
  s->callback([&action, o] { action = [o] { return gridSlice(*o); }; });
  CLI::App* i = grid->add_subcommand("info", "Summarise a grid file");
  i->add_option("grid", o->grid_file, "Grid file")->required();
  i->callback([&action, o] { action = [o] { return gridInfo(*o); }; });
}

void registerPlanCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* p = app.add_subcommand("plan", "Plan a path in a grid and smooth it into camera poses (TUM)");
  p->add_option("--grid", o->grid_file, "Grid file")->required();
  p->add_option("--from", o->from_text, "Start \"x y z\"")->required();
  p->add_option("--to", o->to_text, "Goal \"x y z\"")->required();
  p->add_option("--yaw-from-deg", o->yaw_from_deg, "Start heading (camera looks horizontally)")->capture_default_str();
  p->add_option("--yaw-to-deg", o->yaw_to_deg, "Goal heading")->capture_default_str();
  p->add_option("--planner", o->planner, "A registered planner: " + plannerRegistry().namesText())->capture_default_str();
  p->add_option("--seed", o->seed, "RRT seed")->capture_default_str();
  p->add_option("--max-iterations", o->max_iterations, "RRT iteration budget")->capture_default_str();
  p->add_option("--snap-m", o->snap_m, "Move start/goal to the nearest collision-free voxel within this (0: off)")
      ->capture_default_str();
  p->add_option("-o,--output", o->out_file, "Trajectory to write (its directories are created)")->required();
  p->add_flag("--overwrite", o->overwrite, "Replace the file at -o");
  p->callback([&action, o] { action = [o] { return plan(*o); }; });
}

}  // namespace occamview::cli
