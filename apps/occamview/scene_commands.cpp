// occamview scene … and occamview render …

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "commands.h"
#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/output_dir.h"
#include "occamview/scene/dataset_loaders.h"
#include "occamview/scene/scene_io.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/preview.h"
#include "occamview/sim/simulator.h"

namespace fs = std::filesystem;

namespace occamview::cli {

namespace {

void writeFrame(const Frame& f, const fs::path& dir) {
  fs::create_directories(dir);
  writePng8((dir / "rgb.png").string(), f.rgb);
  writePng16((dir / "depth.png").string(), depthToMillimetres(f.depth));
  // instance.png: 16-bit, value = instance id + 1, 0 = no hit.
  Image<std::uint16_t> inst(f.instance.width(), f.instance.height(), 1);
  for (std::size_t i = 0; i < inst.size(); ++i) {
    const auto id = f.instance.data()[i];
    if (id >= 65535) throw Error("instance id " + std::to_string(id) + " does not fit instance.png");
    inst.data()[i] = static_cast<std::uint16_t>(id + 1);
  }
  writePng16((dir / "instance.png").string(), inst);
  writePng8((dir / "instance_vis.png").string(), colorizeInstances(f.instance));
  std::ofstream((dir / "pose.txt").string()) << formatPoseTum(f.T_W_C) << "\n";
  const PinholeCamera& c = f.camera;
  nlohmann::json cam{{"width", c.width},
                     {"height", c.height},
                     {"fx", c.fx},
                     {"fy", c.fy},
                     {"cx", c.cx},
                     {"cy", c.cy},
                     {"depth_scale", 1000.0},
                     {"instance_png", "value = instance id + 1, 0 = no hit"}};
  std::ofstream((dir / "camera.json").string()) << cam.dump(1) << "\n";
}

std::string safeName(std::string s) {
  for (auto& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

struct SceneOptions {
  std::string jar = Sh3dLibrary::defaultJarPath();
  std::string out_dir, home, room, data_dir, scene_id, mesh_file, scene_dir, out_file;
  bool keep_doors = false, overwrite = false;
  std::string up_axis = "auto";
  std::string prop_name, at_text = "0 0 0", prop_class;
  float prop_size = 0.3f, prop_yaw_deg = 0.f;
  double ppm = 50.0;
  double max_height_m = 1e9;
  double memory_share = kDefaultImportMemoryShare;
};

int listSh3d(const SceneOptions& o) {
  Sh3dLibrary lib(o.jar);
  for (const auto& name : lib.homeNames()) {
    const sh3d::Home h = lib.loadHome(name);
    std::cout << name << "  (" << h.levels.size() << " levels, " << h.walls.size() << " walls, "
              << Sh3dLibrary::countShownPieces(h) << " pieces)\n    rooms:";
    for (const auto& r : sh3dRoomSelectors(h)) std::cout << " [" << r << "]";
    std::cout << "\n";
  }
  return 0;
}

int importScene(const SceneOptions& o, const std::string& kind) {
  const auto t0 = std::chrono::steady_clock::now();
  Scene s;
  if (kind == "sh3d") {
    Sh3dLibrary lib(o.jar);
    Sh3dImportOptions opt;
    opt.keep_door_models = o.keep_doors;
    opt.room = o.room;
    s = lib.importHome(o.home, opt);
  } else if (kind == "replica") {
    s = loadReplica(o.data_dir);
  } else if (kind == "mp3d") {
    s = loadMp3d(o.data_dir, o.scene_id);
  } else {
    const UpAxis up = o.up_axis == "y" ? UpAxis::kY : o.up_axis == "z" ? UpAxis::kZ : UpAxis::kAuto;
    s = sceneFromMesh(loadMeshFile(o.mesh_file, 300.0, up, o.memory_share), fs::path(o.mesh_file).stem().string(), o.mesh_file);
    const Vec3f size = s.bounds_W.size();
    if (size.z() > std::max(size.x(), size.y())) {
      std::cerr << "occamview: warning: " << o.mesh_file << " is " << size.z() << " m tall and " << size.x() << " x " << size.y()
                << " m wide: if it lies on its side, import it again with --up-axis "
                << (upAxisOf(o.mesh_file) == UpAxis::kY || o.up_axis == "y" ? "z" : "y") << "\n";
    }
  }
  writeSceneDir(s, o.out_dir, o.overwrite);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "wrote " << o.out_dir << ": " << s.mesh.numTriangles() << " triangles, " << s.objects.size() << " instances ("
            << ms << " ms)\n";
  return 0;
}

int addProp(const SceneOptions& o) {
  Scene s = readSceneDir(o.scene_dir);
  const bool known = o.prop_name == "bunny" || o.prop_name == "armadillo" || o.prop_name == "dragon" || o.prop_name == "elephant";
  const std::string path = known ? cgalPropPath(o.prop_name) : o.prop_name;
  PropPlacement pl;
  pl.class_name = o.prop_class.empty() ? (known ? o.prop_name : fs::path(path).stem().string()) : o.prop_class;
  pl.base_center_W = parsePoseTum(o.at_text + " 0 0 0 1", "--at").translation();
  pl.size_m = o.prop_size;
  pl.yaw_rad = static_cast<float>(degToRad(o.prop_yaw_deg));
  pl.y_up = known;
  const auto id = placeProp(s, loadMeshFile(path), pl);
  const Aabb& box = s.objects[static_cast<std::size_t>(id)].aabb_W;
  const Vec3f slack = Vec3f::Constant(0.01f);
  if (!((box.min.array() >= (s.bounds_W.min - slack).array()).all() &&
        (box.max.array() <= (s.bounds_W.max + slack).array()).all())) {
    std::ostringstream msg;
    msg << "--at " << o.at_text << ": the prop's box (" << box.min.transpose() << ") .. (" << box.max.transpose()
        << ") is not inside the scene bounds (" << s.bounds_W.min.transpose() << ") .. (" << s.bounds_W.max.transpose()
        << "); nothing was written";
    throw ConfigError(msg.str());
  }
  writeSceneDir(s, o.out_dir, o.overwrite);
  std::cout << "wrote " << o.out_dir << ": prop '" << pl.class_name << "' is instance " << id << "\n";
  return 0;
}

int sceneInfo(const SceneOptions& o) {
  const Scene s = readSceneDir(o.scene_dir);
  const auto degenerate_mask = s.mesh.degenerateTriangles();
  const auto degenerate = std::count(degenerate_mask.begin(), degenerate_mask.end(), std::uint8_t{1});
  int n_obj = 0;
  std::map<std::string, int> classes;
  for (const auto& ob : s.objects) {
    n_obj += !ob.structural;
    ++classes[ob.class_name];
  }
  std::cout << "name: " << s.name << "\nsource: " << s.source << "\nlicence: " << s.licence
            << "\ntriangles: " << s.mesh.numTriangles() << "\nvertices: " << s.mesh.numVertices()
            << "\narea_m2: " << s.mesh.area() << "\ndegenerate_triangles: " << degenerate << "\ninstances: " << s.objects.size()
            << " (" << n_obj << " objects, " << s.objects.size() - n_obj << " structural)"
            << "\nbounds_min: " << s.bounds_W.min.transpose() << "\nbounds_max: " << s.bounds_W.max.transpose()
            << "\nstart_pose: " << formatPoseTum(s.start_T_W_C) << "\nrooms:";
  for (const auto& r : s.rooms) std::cout << " [" << r.name << " " << r.area_m2() << " m2]";
  std::cout << "\ncameras:";
  for (const auto& c : s.cameras) std::cout << " [" << c.name << "]";
  std::cout << "\nclasses:";
  for (const auto& [c, n] : classes) std::cout << " " << c << "=" << n;
  std::cout << "\n";
  return 0;
}

int preview(const SceneOptions& o) {
  const Scene s = readSceneDir(o.scene_dir);
  Raycaster rc(s.mesh);
  PreviewConfig pc;
  pc.pixels_per_m = o.ppm;
  pc.max_height_m = o.max_height_m;
  writePng8(o.out_file, renderTopDownPreview(s, rc, pc));
  std::cout << "wrote " << o.out_file << "\n";
  return 0;
}

struct RenderOptions {
  std::string scene_dir, out_dir, pose_text, camera_name, poses_file;
  bool all_cameras = false, overwrite = false;
  int width = 300, height = 170;
  double hfov_deg = 90.0;
  int supersample = SimulatorConfig{}.supersample;
};

int render(const RenderOptions& o) {
  const Scene s = readSceneDir(o.scene_dir);
  SimulatorConfig cfg;
  cfg.camera = PinholeCamera::fromHfov(o.width, o.height, degToRad(o.hfov_deg));
  cfg.supersample = o.supersample;
  Simulator sim(s, cfg);
  std::vector<std::pair<std::string, Pose>> poses;
  if (!o.pose_text.empty()) {
    poses.emplace_back("", parsePoseTum(o.pose_text, "--pose"));
  } else if (!o.poses_file.empty()) {
    int k = 0;
    for (const auto& p : readTumTrajectory(o.poses_file)) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%05d", k++);
      poses.emplace_back(name, p.T_W_C);
    }
    if (poses.empty()) throw ConfigError("--poses " + o.poses_file + ": no poses in the file (TUM lines: t x y z qx qy qz qw)");
  } else if (o.all_cameras) {
    for (const auto& c : s.cameras) poses.emplace_back(safeName(c.name), c.T_W_C);
    poses.emplace_back("start", s.start_T_W_C);
  } else if (o.camera_name.empty() || o.camera_name == "start") {
    poses.emplace_back("", s.start_T_W_C);
  } else {
    std::string names;
    for (const auto& c : s.cameras) {
      names += " " + c.name;
      if (c.name == o.camera_name) poses.emplace_back("", c.T_W_C);
    }
    if (poses.empty()) throw NotFoundError("scene has no camera '" + o.camera_name + "' (cameras:" + names + ")");
  }
  prepareOutputDir(o.out_dir, renderOutputKind(), o.overwrite);
  writeOutputMarker(o.out_dir, renderOutputKind());
  for (const auto& [sub, T] : poses) {
    const fs::path dir = sub.empty() ? fs::path(o.out_dir) : fs::path(o.out_dir) / sub;
    writeFrame(sim.render(T), dir);
    if (poses.size() <= 20) std::cout << "wrote " << dir.string() << "/{rgb,depth,instance,instance_vis}.png\n";
  }
  if (poses.size() > 20) std::cout << "wrote " << poses.size() << " frames under " << o.out_dir << "\n";
  return 0;
}

}  // namespace

void registerSceneCommands(CLI::App& app, Action& action) {
  auto o = std::make_shared<SceneOptions>();
  CLI::App* scene = app.add_subcommand("scene", "Scene library: import, inspect, preview");
  scene->require_subcommand(1);

  CLI::App* list = scene->add_subcommand("list-sh3d", "List the Sweet Home 3D example homes and their rooms");
  list->add_option("--jar", o->jar, "sweethome3d.jar")->capture_default_str();
  list->callback([&action, o] { action = [o] { return listSh3d(*o); }; });

  CLI::App* imp = scene->add_subcommand("import", "Import a scene into a native scene directory");
  imp->require_subcommand(1);
  CLI::App* sh = imp->add_subcommand("sh3d", "A Sweet Home 3D example home (or one room of it)");
  sh->add_option("--home", o->home, "Home name (see scene list-sh3d)")->required();
  sh->add_option("--room", o->room, "Cut this room into its own closed scene (Name or Name#k)");
  sh->add_flag("--keep-doors", o->keep_doors, "Keep door models (doors are open by default)");
  sh->add_option("--jar", o->jar, "sweethome3d.jar")->capture_default_str();
  sh->add_option("-o,--output", o->out_dir, "Scene directory to write")->required();
  sh->add_flag("--overwrite", o->overwrite, "Replace an existing scene directory at -o (never anything else)");
  sh->callback([&action, o] { action = [o] { return importScene(*o, "sh3d"); }; });
  CLI::App* rep = imp->add_subcommand("replica", "A Replica scene directory (Habitat layout)");
  rep->add_option("--dir", o->data_dir, "Replica scene directory")->required()->check(CLI::ExistingDirectory);
  rep->add_option("-o,--output", o->out_dir, "Scene directory to write")->required();
  rep->add_flag("--overwrite", o->overwrite, "Replace an existing scene directory at -o (never anything else)");
  rep->callback([&action, o] { action = [o] { return importScene(*o, "replica"); }; });
  CLI::App* mp = imp->add_subcommand("mp3d", "An MP3D scene (Habitat layout)");
  mp->add_option("--dir", o->data_dir, "Directory with {scene}_semantic.ply and {scene}.house")
      ->required()
      ->check(CLI::ExistingDirectory);
  mp->add_option("--scene", o->scene_id, "Scene id, e.g. 2azQ1b91cZZ")->required();
  mp->add_option("-o,--output", o->out_dir, "Scene directory to write")->required();
  mp->add_flag("--overwrite", o->overwrite, "Replace an existing scene directory at -o (never anything else)");
  mp->callback([&action, o] { action = [o] { return importScene(*o, "mp3d"); }; });
  CLI::App* me = imp->add_subcommand("mesh", "An unlabelled mesh file (PLY, OBJ, GLB, OFF, ...)");
  me->add_option("--file", o->mesh_file, "Mesh file")->required()->check(CLI::ExistingFile);
  me->add_option("-o,--output", o->out_dir, "Scene directory to write")->required();
  me->add_option("--up-axis", o->up_axis, "The file's up axis: auto (glTF/GLB, FBX, COLLADA, IFC: y; others: z), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}))
      ->capture_default_str();
  me->add_flag("--overwrite", o->overwrite, "Replace an existing scene directory at -o (never anything else)");
  me->add_option("--memory-share", o->memory_share,
                 "The importer's memory limit, as a share of the physical memory (it runs in a child process)")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  me->callback([&action, o] { action = [o] { return importScene(*o, "mesh"); }; });

  CLI::App* prop = scene->add_subcommand(
      "add-prop", "Place a scanned prop (CGAL bunny, armadillo, dragon, elephant, or a mesh file) as a labelled object");
  prop->add_option("--scene", o->scene_dir, "Scene directory to read")->required();
  prop->add_option("--prop", o->prop_name, "bunny | armadillo | dragon | elephant | path to a mesh")->required();
  prop->add_option("--class", o->prop_class, "Class label (default: the prop name)");
  prop->add_option("--at", o->at_text, "Bottom centre \"x y z\" in metres")->capture_default_str();
  prop->add_option("--size", o->prop_size, "Largest side in metres")->capture_default_str();
  prop->add_option("--yaw-deg", o->prop_yaw_deg, "Rotation about +z in degrees")->capture_default_str();
  prop->add_option("-o,--output", o->out_dir, "Scene directory to write")->required();
  prop->add_flag("--overwrite", o->overwrite, "Replace an existing scene directory at -o (never anything else)");
  prop->callback([&action, o] { action = [o] { return addProp(*o); }; });

  CLI::App* info = scene->add_subcommand("info", "Summarise a scene directory");
  info->add_option("dir", o->scene_dir, "Scene directory")->required();
  info->callback([&action, o] { action = [o] { return sceneInfo(*o); }; });

  CLI::App* pv = scene->add_subcommand("preview", "Top-down preview image of a scene");
  pv->add_option("dir", o->scene_dir, "Scene directory")->required();
  pv->add_option("-o,--output", o->out_file, "PNG to write")->required();
  pv->add_option("--pixels-per-m", o->ppm, "Resolution")->capture_default_str();
  pv->add_option("--max-height-m", o->max_height_m,
                 "Show only what lies below this height (a lower floor of a multi-level house)");
  pv->callback([&action, o] { action = [o] { return preview(*o); }; });
}

void registerRenderCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* r = app.add_subcommand("render", "Render RGB, depth and instance images of a scene");
  r->add_option("--scene", o->scene_dir, "Scene directory")->required();
  auto* pose = r->add_option("--pose", o->pose_text, "Camera-to-world pose \"x y z qx qy qz qw\" (OpenCV camera axes)");
  auto* poses = r->add_option("--poses", o->poses_file, "A TUM trajectory: one frame directory per pose");
  auto* cam = r->add_option("--camera", o->camera_name, "A stored camera of the scene, or 'start'");
  auto* all = r->add_flag("--all-cameras", o->all_cameras, "Every stored camera, one subdirectory each");
  pose->excludes(cam)->excludes(all)->excludes(poses);
  cam->excludes(all)->excludes(poses);
  all->excludes(poses);
  r->add_option("--width", o->width, "Image width")->capture_default_str();
  r->add_option("--height", o->height, "Image height")->capture_default_str();
  r->add_option("--hfov-deg", o->hfov_deg, "Horizontal field of view")->capture_default_str();
  r->add_option("--supersample", o->supersample, "Colour rays per pixel per axis (sim.supersample; 1 = point-sampled)")
      ->capture_default_str();
  r->add_option("-o,--output", o->out_dir, "Output directory (empty, missing, or a render directory with --overwrite)")
      ->required();
  r->add_flag("--overwrite", o->overwrite, "Replace a render directory at -o (never a directory of other files)");
  r->callback([&action, o] { action = [o] { return render(*o); }; });
}

}  // namespace occamview::cli
