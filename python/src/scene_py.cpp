// occamview.Camera, occamview.Scene, occamview.Simulator, PNG and pose helpers.

#include <pybind11/stl.h>

#include <filesystem>
#include <numbers>

#include "bindings.h"
#include "convert.h"
#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/scene/dataset_loaders.h"
#include "occamview/scene/scene_io.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/simulator.h"

namespace occamview::python {

namespace {

namespace fs = std::filesystem;

py::array_t<double> boxArray(const Aabb& b) {
  py::array_t<double> a({2, 3});
  for (int i = 0; i < 3; ++i) {
    a.mutable_at(0, i) = b.min[i];
    a.mutable_at(1, i) = b.max[i];
  }
  return a;
}

/// A simulator that keeps its scene alive.
struct PySimulator {
  std::shared_ptr<const Scene> scene;
  std::unique_ptr<Simulator> sim;
};

void saveScene(const Scene& s, const std::string& dir, bool overwrite) {
  py::gil_scoped_release nogil;
  writeSceneDir(s, dir, overwrite);
}

template <typename Img, typename T>
py::array imageArray(const Img& img) {
  std::vector<py::ssize_t> shape{img.height(), img.width()};
  if (img.channels() > 1) shape.push_back(img.channels());
  py::array_t<T> a(shape);
  std::copy(img.values().begin(), img.values().end(), a.mutable_data());
  return a;
}

}  // namespace

// Longer than 80 lines: one statement per Python name, each with its docstring; nothing to share.
void bindScene(py::module_& m) {
  py::class_<PinholeCamera>(m, "Camera", "A pinhole camera (no distortion); pixel centres at integer coordinates.")
      .def(py::init([](int width, int height, float fx, float fy, float cx, float cy) {
             PinholeCamera c{width, height, fx, fy, cx, cy};
             c.validate("Camera");
             return c;
           }),
           py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"))
      .def_static(
          "from_hfov",
          [](int width, int height, double hfov_deg) {
            const auto c = PinholeCamera::fromHfov(width, height, degToRad(hfov_deg));
            c.validate("Camera.from_hfov");
            return c;
          },
          py::arg("width"), py::arg("height"), py::arg("hfov_deg"),
          "Square pixels, principal point at the image centre (what `occamview render --width --height --hfov-deg` uses).")
      .def_readwrite("width", &PinholeCamera::width)
      .def_readwrite("height", &PinholeCamera::height)
      .def_readwrite("fx", &PinholeCamera::fx)
      .def_readwrite("fy", &PinholeCamera::fy)
      .def_readwrite("cx", &PinholeCamera::cx)
      .def_readwrite("cy", &PinholeCamera::cy)
      .def_property_readonly("hfov_deg", [](const PinholeCamera& c) { return radToDeg(c.hfovRad()); })
      .def("__eq__",
           [](const PinholeCamera& a, const PinholeCamera& b) {
             return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
           })
      .def("__repr__", [](const PinholeCamera& c) {
        return "Camera(width=" + std::to_string(c.width) + ", height=" + std::to_string(c.height) +
               ", fx=" + std::to_string(c.fx) + ", fy=" + std::to_string(c.fy) + ", cx=" + std::to_string(c.cx) +
               ", cy=" + std::to_string(c.cy) + ")";
      });

  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene",
                                            "A scene: one triangle mesh with instance ids, the object table, bounds and a start "
                                            "pose. World z up, metres.")
      .def_static(
          "load", [](const std::string& dir) { return std::make_shared<Scene>(readSceneDir(dir)); }, py::arg("dir"),
          "Reads a native scene directory (mesh.ply, objects.json, scene.json), as `occamview run --scene` does.")
      .def_static(
          "import_sh3d",
          [](const std::string& home, const std::optional<std::string>& room, bool keep_doors,
             const std::optional<std::string>& jar) {
            py::gil_scoped_release nogil;
            const Sh3dLibrary lib(jar ? *jar : Sh3dLibrary::defaultJarPath());
            Sh3dImportOptions opt;
            opt.keep_door_models = keep_doors;
            opt.room = room.value_or("");
            return std::make_shared<Scene>(lib.importHome(home, opt));
          },
          py::arg("home"), py::arg("room") = py::none(), py::arg("keep_doors") = false, py::arg("jar") = py::none(),
          "Imports a Sweet Home 3D example home (or one room of it, 'Name' or 'Name#k'), as `occamview scene import sh3d`.")
      .def_static(
          "import_mesh",
          [](const std::string& path, const std::optional<std::string>& name) {
            py::gil_scoped_release nogil;
            return std::make_shared<Scene>(
                sceneFromMesh(loadMeshFile(path), name ? *name : fs::path(path).stem().string(), path));
          },
          py::arg("path"), py::arg("name") = py::none(),
          "Imports any mesh file (PLY, OBJ, glTF, ...), as `occamview scene import mesh`.")
      .def("save", &saveScene, py::arg("dir"), py::arg("overwrite") = false,
           "Writes a native scene directory. An existing path is refused unless it is an empty directory, or a scene "
           "directory and overwrite=True.")
      .def_readonly("name", &Scene::name)
      .def_readonly("source", &Scene::source)
      .def_readonly("licence", &Scene::licence)
      .def_property_readonly(
          "bounds", [](const Scene& s) { return boxArray(s.bounds_W); },
          "(2,3) float64: the region to explore, [min, max] corners in world metres.")
      .def_property(
          "start_pose", [](const Scene& s) { return poseToArray(s.start_T_W_C); },
          [](Scene& s, py::handle T) { s.start_T_W_C = poseFromArray(T, "Scene.start_pose"); },
          "(4,4) float64 T_W_C: camera-to-world, OpenCV camera axes, world z up.")
      .def_property_readonly(
          "objects",
          [](const Scene& s) {
            py::list out;
            for (const auto& o : s.objects) {
              py::dict d;
              d["id"] = o.id;
              d["class"] = o.class_name;
              d["structural"] = o.structural;
              d["aabb"] = boxArray(o.aabb_W);
              d["source_name"] = o.source_name;
              out.append(d);
            }
            return out;
          },
          "One dict per instance: id, class, structural, aabb ((2,3) float64 [min, max]), source_name.")
      .def_property_readonly(
          "rooms",
          [](const Scene& s) {
            py::list out;
            for (const auto& r : s.rooms) {
              py::array_t<double> poly({static_cast<py::ssize_t>(r.polygon_W.size()), py::ssize_t{2}});
              for (std::size_t i = 0; i < r.polygon_W.size(); ++i)
                for (int a = 0; a < 2; ++a) poly.mutable_at(static_cast<py::ssize_t>(i), a) = r.polygon_W[i][a];
              py::dict d;
              d["name"] = r.name;
              d["polygon"] = poly;
              d["floor_z"] = r.floor_z_m;
              d["ceiling_z"] = r.ceiling_z_m;
              d["area_m2"] = r.area_m2();
              out.append(d);
            }
            return out;
          },
          "One dict per room: name, polygon ((K,2) float64 xy), floor_z, ceiling_z, area_m2.")
      .def_property_readonly(
          "cameras",
          [](const Scene& s) {
            py::list out;
            for (const auto& c : s.cameras) {
              py::dict d;
              d["name"] = c.name;
              d["T_W_C"] = poseToArray(c.T_W_C);
              d["hfov_deg"] = radToDeg(c.hfov_rad);
              out.append(d);
            }
            return out;
          },
          "The scene's stored viewpoints: name, T_W_C (4,4) float64, hfov_deg (0: none given).")
      .def_property_readonly("num_triangles", [](const Scene& s) { return s.mesh.numTriangles(); })
      .def_property_readonly("num_vertices", [](const Scene& s) { return s.mesh.numVertices(); })
      .def("__repr__", [](const Scene& s) {
        return "Scene('" + s.name + "', " + std::to_string(s.mesh.numTriangles()) + " triangles, " +
               std::to_string(s.objects.size()) + " instances)";
      });

  py::class_<PySimulator>(m, "Simulator", "The RGB-D simulator of the episodes (ray cast, headlight + key light shading).")
      .def(py::init([](std::shared_ptr<Scene> scene, py::object camera, int threads, int supersample) {
             if (!scene) throw ConfigError("Simulator: scene is None");
             SimulatorConfig cfg;
             cfg.camera = cameraFrom(camera);
             cfg.camera.validate("Simulator camera");
             cfg.num_threads = threads;
             cfg.supersample = supersample;
             PySimulator s{scene, nullptr};
             s.sim = std::make_unique<Simulator>(*scene, cfg);
             return s;
           }),
           py::arg("scene"), py::arg("camera") = py::none(), py::arg("threads") = 0,
           py::arg("supersample") = SimulatorConfig{}.supersample,
           "camera: an occamview.Camera, or None for the episode's default (300x170, 90 degrees horizontal). "
           "supersample: colour rays per pixel per axis (sim.supersample; depth and instance at the pixel centre).")
      .def_property_readonly("camera", [](const PySimulator& s) { return s.sim->config().camera; })
      .def(
          "render",
          [](const PySimulator& s, py::handle T) {
            const py::array a = py::module_::import("numpy").attr("asarray")(T);
            if (a.ndim() == 3) {
              const std::vector<Pose> poses = posesFromArray(a, "render: T_W_C");
              std::vector<Frame> frames(poses.size());
              {
                py::gil_scoped_release nogil;
                for (std::size_t i = 0; i < poses.size(); ++i) frames[i] = s.sim->render(poses[i]);
              }
              const auto& c = s.sim->config().camera;
              const auto n = static_cast<py::ssize_t>(frames.size());
              py::array_t<std::uint8_t> rgb({n, py::ssize_t{c.height}, py::ssize_t{c.width}, py::ssize_t{3}});
              py::array_t<float> depth({n, py::ssize_t{c.height}, py::ssize_t{c.width}});
              py::array_t<std::int32_t> inst({n, py::ssize_t{c.height}, py::ssize_t{c.width}});
              const std::size_t px = static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height);
              for (std::size_t i = 0; i < frames.size(); ++i) {
                std::copy(frames[i].rgb.values().begin(), frames[i].rgb.values().end(), rgb.mutable_data() + 3 * px * i);
                std::copy(frames[i].depth.values().begin(), frames[i].depth.values().end(), depth.mutable_data() + px * i);
                std::copy(frames[i].instance.values().begin(), frames[i].instance.values().end(), inst.mutable_data() + px * i);
              }
              py::dict d;
              d["rgb"] = rgb;
              d["depth"] = depth;
              d["instance"] = inst;
              d["T_W_C"] = a;
              return d;
            }
            const Pose pose = poseFromArray(a, "render: T_W_C");
            Frame f;
            {
              py::gil_scoped_release nogil;
              f = s.sim->render(pose);
            }
            return frameToDict(f);
          },
          py::arg("T_W_C"),
          "Renders at a (4,4) float64 camera-to-world pose (OpenCV camera axes, world z up), or at each of an (N,4,4) batch.\n"
          "Returns {'rgb': (H,W,3) uint8, 'depth': (H,W) float32 z-depth in metres (0 = no hit), 'instance': (H,W) int32 "
          "(-1 = none), 'T_W_C'}; a batch stacks them along a first axis N. Arrays are copies.");

  m.def(
      "pose_from_tum", [](const std::string& text) { return poseToArray(parsePoseTum(text, "pose_from_tum")); }, py::arg("text"),
      "'x y z qx qy qz qw' (TUM order) -> (4,4) float64 T_W_C, exactly as the CLI's --pose parses it.");
  m.def(
      "pose_to_tum", [](py::handle T) { return formatPoseTum(poseFromArray(T, "pose_to_tum")); }, py::arg("T_W_C"),
      "(4,4) float64 T_W_C -> 'x y z qx qy qz qw' (9 significant digits).");
  m.def(
      "look_at",
      [](py::handle eye, py::handle forward) {
        const auto e = checkedArray(eye, "look_at: eye", "float64", {3}, "(3,) float64").cast<py::array_t<double>>();
        const auto f = checkedArray(forward, "look_at: forward", "float64", {3}, "(3,) float64").cast<py::array_t<double>>();
        const Vec3f ev(static_cast<float>(e.at(0)), static_cast<float>(e.at(1)), static_cast<float>(e.at(2)));
        const Vec3f fv(static_cast<float>(f.at(0)), static_cast<float>(f.at(1)), static_cast<float>(f.at(2)));
        if (fv.norm() == 0 || fv.normalized().cross(Vec3f::UnitZ()).norm() < 1e-6f) {
          throw ConfigError("look_at: forward must be non-zero and not parallel to world z");
        }
        return poseToArray(lookAt(ev, fv));
      },
      py::arg("eye"), py::arg("forward"), "(4,4) float64 T_W_C at eye looking along forward, image up towards world +z.");
  m.def(
      "read_png",
      [](const std::string& path, int bits) -> py::array {
        if (bits == 8) return imageArray<Image<std::uint8_t>, std::uint8_t>(readPng8(path));
        if (bits == 16) return imageArray<Image<std::uint16_t>, std::uint16_t>(readPng16(path));
        throw ConfigError("read_png: bits must be 8 or 16, got " + std::to_string(bits));
      },
      py::arg("path"), py::arg("bits") = 8, "An 8-bit grey/RGB PNG as (H,W[,3]) uint8, or a 16-bit grey one as (H,W) uint16.");
  m.def(
      "depth_to_millimetres",
      [](py::handle depth) {
        const auto a = checkedArray(depth, "depth_to_millimetres: depth", "float32", {-1, -1}, "(H,W) float32");
        DepthImage d(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
        std::copy_n(static_cast<const float*>(a.data()), d.size(), d.data());
        return imageArray<Image<std::uint16_t>, std::uint16_t>(depthToMillimetres(d));
      },
      py::arg("depth"), "Depth in metres -> uint16 millimetres, as the CLI's depth.png stores it.");
}

}  // namespace occamview::python
