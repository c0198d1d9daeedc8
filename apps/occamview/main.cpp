// occamview: the command-line interface. It only turns flags into config structs and calls the
// library; every library error is caught here, printed as one line, and exits non-zero.

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/scene/dataset_loaders.h"
#include "occamview/scene/scene_io.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/preview.h"
#include "occamview/sim/simulator.h"

namespace fs = std::filesystem;
using namespace occamview;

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
  nlohmann::json cam{{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy},
                     {"cx", c.cx}, {"cy", c.cy}, {"depth_scale", 1000.0},
                     {"instance_png", "value = instance id + 1, 0 = no hit"}};
  std::ofstream((dir / "camera.json").string()) << cam.dump(1) << "\n";
}

std::string safeName(std::string s) {
  for (auto& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"OccamView: frame-budgeted active 3D Gaussian reconstruction with object-conditioned "
               "view selection"};
  app.require_subcommand(1);

  // ---- scene ----
  CLI::App* scene = app.add_subcommand("scene", "Scene library: import, inspect, preview");
  scene->require_subcommand(1);
  std::string jar = Sh3dLibrary::defaultJarPath();

  CLI::App* list = scene->add_subcommand("list-sh3d", "List the Sweet Home 3D example homes and their rooms");
  list->add_option("--jar", jar, "sweethome3d.jar")->capture_default_str();

  CLI::App* imp = scene->add_subcommand("import", "Import a scene into a native scene directory");
  imp->require_subcommand(1);
  std::string out_dir, home, room, data_dir, scene_id, mesh_file;
  bool keep_doors = false;
  CLI::App* imp_sh3d = imp->add_subcommand("sh3d", "A Sweet Home 3D example home (or one room of it)");
  imp_sh3d->add_option("--home", home, "Home name (see scene list-sh3d)")->required();
  imp_sh3d->add_option("--room", room, "Cut this room into its own closed scene (Name or Name#k)");
  imp_sh3d->add_flag("--keep-doors", keep_doors, "Keep door models (doors are open by default)");
  imp_sh3d->add_option("--jar", jar, "sweethome3d.jar")->capture_default_str();
  imp_sh3d->add_option("-o,--output", out_dir, "Scene directory to write")->required();
  CLI::App* imp_rep = imp->add_subcommand("replica", "A Replica scene directory (Habitat layout)");
  imp_rep->add_option("--dir", data_dir, "Replica scene directory")->required()->check(CLI::ExistingDirectory);
  imp_rep->add_option("-o,--output", out_dir, "Scene directory to write")->required();
  CLI::App* imp_mp = imp->add_subcommand("mp3d", "An MP3D scene (Habitat layout)");
  imp_mp->add_option("--dir", data_dir, "Directory with {scene}_semantic.ply and {scene}.house")->required()->check(CLI::ExistingDirectory);
  imp_mp->add_option("--scene", scene_id, "Scene id, e.g. 2azQ1b91cZZ")->required();
  imp_mp->add_option("-o,--output", out_dir, "Scene directory to write")->required();
  CLI::App* imp_mesh = imp->add_subcommand("mesh", "An unlabelled mesh file (PLY, OBJ, GLB, OFF, ...)");
  imp_mesh->add_option("--file", mesh_file, "Mesh file")->required()->check(CLI::ExistingFile);
  imp_mesh->add_option("-o,--output", out_dir, "Scene directory to write")->required();

  CLI::App* prop = scene->add_subcommand("add-prop", "Place a scanned prop (CGAL bunny, armadillo, dragon, elephant, or a mesh file) into a scene as a labelled object");
  std::string scene_dir, prop_name, at_text = "0 0 0", prop_class;
  float prop_size = 0.3f, prop_yaw_deg = 0.f;
  prop->add_option("--scene", scene_dir, "Scene directory to read")->required();
  prop->add_option("--prop", prop_name, "bunny | armadillo | dragon | elephant | path to a mesh")->required();
  prop->add_option("--class", prop_class, "Class label (default: the prop name)");
  prop->add_option("--at", at_text, "Bottom centre \"x y z\" in metres")->capture_default_str();
  prop->add_option("--size", prop_size, "Largest side in metres")->capture_default_str();
  prop->add_option("--yaw-deg", prop_yaw_deg, "Rotation about +z in degrees")->capture_default_str();
  prop->add_option("-o,--output", out_dir, "Scene directory to write")->required();

  CLI::App* info = scene->add_subcommand("info", "Summarise a scene directory");
  info->add_option("dir", scene_dir, "Scene directory")->required();

  CLI::App* preview = scene->add_subcommand("preview", "Top-down preview image of a scene");
  std::string out_file;
  double ppm = 50.0;
  preview->add_option("dir", scene_dir, "Scene directory")->required();
  preview->add_option("-o,--output", out_file, "PNG to write")->required();
  preview->add_option("--pixels-per-m", ppm, "Resolution")->capture_default_str();

  // ---- render ----
  CLI::App* render = app.add_subcommand("render", "Render RGB, depth and instance images of a scene");
  std::string pose_text, camera_name;
  bool all_cameras = false;
  int width = 300, height = 170;
  double hfov_deg = 90.0;
  render->add_option("--scene", scene_dir, "Scene directory")->required();
  auto* pose_opt = render->add_option("--pose", pose_text, "Camera-to-world pose \"x y z qx qy qz qw\" (OpenCV camera axes)");
  auto* cam_opt = render->add_option("--camera", camera_name, "A stored camera of the scene, or 'start'");
  auto* all_opt = render->add_flag("--all-cameras", all_cameras, "Every stored camera, one subdirectory each");
  pose_opt->excludes(cam_opt)->excludes(all_opt);
  cam_opt->excludes(all_opt);
  render->add_option("--width", width, "Image width")->capture_default_str();
  render->add_option("--height", height, "Image height")->capture_default_str();
  render->add_option("--hfov-deg", hfov_deg, "Horizontal field of view")->capture_default_str();
  render->add_option("-o,--output", out_dir, "Output directory")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (list->parsed()) {
      Sh3dLibrary lib(jar);
      for (const auto& name : lib.homeNames()) {
        const sh3d::Home h = lib.loadHome(name);
        std::cout << name << "  (" << h.levels.size() << " levels, " << h.walls.size() << " walls, "
                  << Sh3dLibrary::countShownPieces(h) << " pieces)\n    rooms:";
        for (const auto& r : h.rooms) std::cout << " [" << (r.name.empty() ? "(unnamed)" : r.name) << "]";
        std::cout << "\n";
      }
      return 0;
    }
    if (imp->parsed()) {
      const auto t0 = std::chrono::steady_clock::now();
      Scene s;
      if (imp_sh3d->parsed()) {
        Sh3dLibrary lib(jar);
        Sh3dImportOptions opt;
        opt.keep_door_models = keep_doors;
        opt.room = room;
        s = lib.importHome(home, opt);
      } else if (imp_rep->parsed()) {
        s = loadReplica(data_dir);
      } else if (imp_mp->parsed()) {
        s = loadMp3d(data_dir, scene_id);
      } else {
        s = sceneFromMesh(loadMeshFile(mesh_file), fs::path(mesh_file).stem().string(), mesh_file);
      }
      writeSceneDir(s, out_dir);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::cout << "wrote " << out_dir << ": " << s.mesh.numTriangles() << " triangles, "
                << s.objects.size() << " instances (" << ms << " ms)\n";
      return 0;
    }
    if (prop->parsed()) {
      Scene s = readSceneDir(scene_dir);
      const bool known = prop_name == "bunny" || prop_name == "armadillo" || prop_name == "dragon" ||
                         prop_name == "elephant";
      const std::string path = known ? cgalPropPath(prop_name) : prop_name;
      PropPlacement pl;
      pl.class_name = prop_class.empty() ? (known ? prop_name : fs::path(path).stem().string()) : prop_class;
      const Pose at = parsePoseTum(at_text + " 0 0 0 1", "--at");
      pl.base_center_W = at.translation();
      pl.size_m = prop_size;
      pl.yaw_rad = static_cast<float>(prop_yaw_deg * std::numbers::pi / 180.0);
      pl.y_up = known;
      const auto id = placeProp(s, loadMeshFile(path), pl);
      writeSceneDir(s, out_dir);
      std::cout << "wrote " << out_dir << ": prop '" << pl.class_name << "' is instance " << id << "\n";
      return 0;
    }
    if (info->parsed()) {
      const Scene s = readSceneDir(scene_dir);
      int n_obj = 0;
      std::map<std::string, int> classes;
      for (const auto& o : s.objects) {
        n_obj += !o.structural;
        ++classes[o.class_name];
      }
      std::cout << "name: " << s.name << "\nsource: " << s.source << "\nlicence: " << s.licence
                << "\ntriangles: " << s.mesh.numTriangles() << "\nvertices: " << s.mesh.numVertices()
                << "\narea_m2: " << s.mesh.area() << "\ninstances: " << s.objects.size()
                << " (" << n_obj << " objects, " << s.objects.size() - n_obj << " structural)"
                << "\nbounds_min: " << s.bounds_W.min.transpose() << "\nbounds_max: "
                << s.bounds_W.max.transpose() << "\nstart_pose: " << formatPoseTum(s.start_T_W_C)
                << "\nrooms:";
      for (const auto& r : s.rooms) std::cout << " [" << r.name << " " << r.area_m2() << " m2]";
      std::cout << "\ncameras:";
      for (const auto& c : s.cameras) std::cout << " [" << c.name << "]";
      std::cout << "\nclasses:";
      for (const auto& [c, n] : classes) std::cout << " " << c << "=" << n;
      std::cout << "\n";
      return 0;
    }
    if (preview->parsed()) {
      const Scene s = readSceneDir(scene_dir);
      Raycaster rc(s.mesh);
      PreviewConfig pc;
      pc.pixels_per_m = ppm;
      writePng8(out_file, renderTopDownPreview(s, rc, pc));
      std::cout << "wrote " << out_file << "\n";
      return 0;
    }
    if (render->parsed()) {
      const Scene s = readSceneDir(scene_dir);
      SimulatorConfig cfg;
      cfg.camera = PinholeCamera::fromHfov(width, height, hfov_deg * std::numbers::pi / 180.0);
      Simulator sim(s, cfg);
      std::vector<std::pair<std::string, Pose>> poses;
      if (!pose_text.empty()) {
        poses.emplace_back("", parsePoseTum(pose_text, "--pose"));
      } else if (all_cameras) {
        for (const auto& c : s.cameras) poses.emplace_back(safeName(c.name), c.T_W_C);
        poses.emplace_back("start", s.start_T_W_C);
      } else if (camera_name.empty() || camera_name == "start") {
        poses.emplace_back("", s.start_T_W_C);
      } else {
        std::string names;
        for (const auto& c : s.cameras) {
          names += " " + c.name;
          if (c.name == camera_name) poses.emplace_back("", c.T_W_C);
        }
        if (poses.empty()) throw NotFoundError("scene has no camera '" + camera_name + "' (cameras:" + names + ")");
      }
      for (const auto& [sub, T] : poses) {
        const Frame f = sim.render(T);
        const fs::path dir = sub.empty() ? fs::path(out_dir) : fs::path(out_dir) / sub;
        writeFrame(f, dir);
        std::cout << "wrote " << dir.string() << "/{rgb,depth,instance,instance_vis}.png\n";
      }
      return 0;
    }
  } catch (const occamview::Error& e) {
    std::cerr << "occamview: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "occamview: unexpected error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
