#include "convert.h"

#include <pybind11/stl.h>

#include <cmath>
#include <sstream>

#include "occamview/core/error.h"

namespace occamview::python {

namespace {

py::module_ numpy() { return py::module_::import("numpy"); }

std::string shapeText(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? "," : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

template <typename T>
py::array_t<T> newArray(const std::vector<py::ssize_t>& shape) {
  return py::array_t<T>(shape);
}

double number(py::handle d, const char* key, const std::string& what) {
  if (!d.contains(key)) throw ConfigError(what + ": '" + key + "' is missing");
  try {
    return d[key].cast<double>();
  } catch (const py::cast_error&) {
    throw ConfigError(what + ": '" + key + "' is not a number");
  }
}

Vec3d vec3(py::handle obj, const std::string& what) {
  const auto a = checkedArray(obj, what, "float64", {3}, "(3,) float64").cast<py::array_t<double>>();
  const auto r = a.unchecked<1>();
  return {r(0), r(1), r(2)};
}

py::array_t<double> vec3Array(const Vec3d& v) {
  auto a = newArray<double>({3});
  auto w = a.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) w(i) = v[i];
  return a;
}

}  // namespace

std::string describeArray(py::handle obj) {
  try {
    const py::array a = numpy().attr("asarray")(obj);
    return shapeText(a) + " " + py::str(a.dtype()).cast<std::string>();
  } catch (const py::error_already_set&) {
    return std::string("a ") + py::str(py::type::of(obj).attr("__name__")).cast<std::string>();
  }
}

py::array checkedArray(py::handle obj, const std::string& what, const std::string& dtype, const std::vector<py::ssize_t>& shape,
                       const std::string& expected) {
  py::array a;
  try {
    a = numpy().attr("asarray")(obj);
  } catch (const py::error_already_set&) {
    throw ConfigError(what + ": expected " + expected + ", got " + describeArray(obj));
  }
  bool ok = py::str(a.dtype()).cast<std::string>() == dtype && a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(static_cast<py::ssize_t>(i)) == shape[i];
  if (!ok)
    throw ConfigError(what + ": expected " + expected + ", got " + shapeText(a) + " " + py::str(a.dtype()).cast<std::string>());
  return numpy().attr("ascontiguousarray")(a);
}

py::array_t<double> poseToArray(const Pose& T) {
  auto a = newArray<double>({4, 4});
  auto w = a.mutable_unchecked<2>();
  const Eigen::Matrix4f m = T.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) w(r, c) = m(r, c);
  return a;
}

namespace {

Pose poseFromValues(const double* v, const std::string& what) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
  if (!m.allFinite()) throw ConfigError(what + ": not finite");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1 ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 || R.determinant() < 0) {
    throw ConfigError(what + ": not a rigid transform (rotation not orthonormal to 1e-4, or last row not 0 0 0 1)");
  }
  Pose T = Pose::Identity();
  T.matrix() = m.cast<float>();
  return T;
}

}  // namespace

Pose poseFromArray(py::handle obj, const std::string& what) {
  const auto a = checkedArray(obj, what, "float64", {4, 4}, "(4,4) float64").cast<py::array_t<double>>();
  return poseFromValues(a.data(), what);
}

std::vector<Pose> posesFromArray(py::handle obj, const std::string& what) {
  const auto a = checkedArray(obj, what, "float64", {-1, 4, 4}, "(N,4,4) float64").cast<py::array_t<double>>();
  std::vector<Pose> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    out.push_back(poseFromValues(a.data() + 16 * i, what + "[" + std::to_string(i) + "]"));
  return out;
}

py::dict frameToDict(const Frame& f) {
  const py::ssize_t h = f.rgb.height(), w = f.rgb.width();
  auto rgb = newArray<std::uint8_t>({h, w, 3});
  std::copy(f.rgb.values().begin(), f.rgb.values().end(), rgb.mutable_data());
  auto depth = newArray<float>({h, w});
  std::copy(f.depth.values().begin(), f.depth.values().end(), depth.mutable_data());
  auto inst = newArray<std::int32_t>({h, w});
  std::copy(f.instance.values().begin(), f.instance.values().end(), inst.mutable_data());
  py::dict d;
  d["rgb"] = rgb;
  d["depth"] = depth;
  d["instance"] = inst;
  d["T_W_C"] = poseToArray(f.T_W_C);
  return d;
}

py::object fromJson(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

std::string toJson(py::handle obj) { return py::module_::import("json").attr("dumps")(obj).cast<std::string>(); }

py::dict gridToDict(const OccupancyGrid& grid, bool view, py::handle base) {
  const Vec3i n = grid.dims();
  const std::vector<py::ssize_t> shape{n.x(), n.y(), n.z()};
  // The grid's linear order is x fastest, then y, then z: states[x, y, z] with Fortran strides.
  const std::vector<py::ssize_t> strides{1, n.x(), static_cast<py::ssize_t>(n.x()) * n.y()};
  py::array states;
  if (view) {
    // A base object makes numpy keep the pointer instead of copying; the caller's, or a no-op capsule.
    const py::object owner = base ? py::reinterpret_borrow<py::object>(base) : py::capsule(grid.raw().data(), [](void*) {});
    states = py::array_t<std::uint8_t>(shape, strides, grid.raw().data(), owner);
    py::detail::array_proxy(states.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  } else {
    py::array_t<std::uint8_t> copy(shape, strides);
    std::copy(grid.raw().begin(), grid.raw().end(), copy.mutable_data());
    states = copy;
  }
  py::dict d;
  d["states"] = states;
  d["origin"] = vec3Array(grid.origin_W());
  d["voxel_size"] = grid.voxelSize();
  d["dims"] = py::make_tuple(n.x(), n.y(), n.z());
  return d;
}

OccupancyGrid gridFromDict(py::handle obj, const std::string& what) {
  if (!py::isinstance<py::dict>(obj)) throw ConfigError(what + ": expected a dict with states, origin, voxel_size");
  const py::dict d = py::reinterpret_borrow<py::dict>(obj);
  if (!d.contains("states")) throw ConfigError(what + ": 'states' is missing");
  const py::array s0 = numpy().attr("asarray")(d["states"]);
  const py::array s = checkedArray(s0, what + ".states", "uint8", {-1, -1, -1}, "(nx,ny,nz) uint8");
  OccupancyGridConfig cfg;
  cfg.voxel_size_m = number(d, "voxel_size", what);
  if (!(cfg.voxel_size_m > 0)) throw ConfigError(what + ".voxel_size: must be > 0");
  const Vec3i dims(static_cast<int>(s.shape(0)), static_cast<int>(s.shape(1)), static_cast<int>(s.shape(2)));
  if (!d.contains("origin")) throw ConfigError(what + ": 'origin' is missing");
  OccupancyGrid grid(vec3(d["origin"], what + ".origin"), dims, cfg);
  // Read in the grid's linear order (x fastest) whatever the array's memory order.
  const py::array fortran = numpy().attr("asfortranarray")(s0);
  const auto* v = static_cast<const std::uint8_t*>(fortran.data());
  for (std::size_t i = 0; i < grid.numVoxels(); ++i) {
    if (v[i] > 3) throw ConfigError(what + ".states: value " + std::to_string(v[i]) + " is not 0..3");
    grid.set(grid.fromLinear(i), static_cast<VoxelState>(v[i]));
  }
  return grid;
}

py::list objectsToList(const ObjectMemory& memory) {
  py::list out;
  for (const auto& o : memory.objects()) {
    py::dict d;
    d["label"] = o.label;
    d["weight"] = o.weight;
    d["centroid"] = vec3Array(o.centroid_W);
    d["extent_min"] = vec3Array(o.extent_min_W);
    d["extent_max"] = vec3Array(o.extent_max_W);
    d["points"] = o.points;
    d["observations"] = o.observations;
    d["instances"] = py::cast(o.instances);
    out.append(d);
  }
  return out;
}

ObjectMemory objectsFromList(py::handle obj, const std::string& what) {
  if (obj.is_none()) return ObjectMemory{};
  if (!py::isinstance<py::sequence>(obj)) throw ConfigError(what + ": expected a list of object dicts");
  std::vector<ObjectEntry> entries;
  std::size_t i = 0;
  for (py::handle item : obj) {
    const std::string w = what + "[" + std::to_string(i++) + "]";
    if (!py::isinstance<py::dict>(item)) throw ConfigError(w + ": expected a dict");
    ObjectEntry e;
    e.label = item.contains("label") ? item["label"].cast<std::string>() : std::string{};
    e.weight = number(item, "weight", w);
    if (!item.contains("centroid")) throw ConfigError(w + ": 'centroid' is missing");
    e.centroid_W = vec3(item["centroid"], w + ".centroid");
    e.extent_min_W = item.contains("extent_min") ? vec3(item["extent_min"], w + ".extent_min") : e.centroid_W;
    e.extent_max_W = item.contains("extent_max") ? vec3(item["extent_max"], w + ".extent_max") : e.centroid_W;
    if (item.contains("points")) e.points = item["points"].cast<std::size_t>();
    if (item.contains("observations")) e.observations = item["observations"].cast<int>();
    if (item.contains("instances")) e.instances = item["instances"].cast<std::vector<std::int32_t>>();
    entries.push_back(std::move(e));
  }
  ObjectMemory m;
  m.setObjects(std::move(entries));
  return m;
}

py::dict candidatesToDict(std::span<const Candidate> candidates) {
  const auto n = static_cast<py::ssize_t>(candidates.size());
  auto keys = newArray<std::uint64_t>({n});
  auto poses = newArray<double>({n, 4, 4});
  auto geo = newArray<double>({n});
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& c = candidates[static_cast<std::size_t>(i)];
    keys.mutable_data()[i] = c.key;
    geo.mutable_data()[i] = c.geo_gain;
    const Eigen::Matrix4f m = c.T_W_C.matrix();
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) poses.mutable_data()[16 * i + 4 * r + k] = m(r, k);
  }
  py::dict d;
  d["key"] = keys;
  d["T_W_C"] = poses;
  d["ig_geo"] = geo;
  return d;
}

std::vector<Candidate> candidatesFromDict(py::handle obj, const std::string& what) {
  if (!py::isinstance<py::dict>(obj) || !obj.contains("T_W_C") || !obj.contains("ig_geo")) {
    throw ConfigError(what + ": expected a dict with T_W_C (N,4,4) and ig_geo (N,) [and key (N,)]");
  }
  const std::vector<Pose> poses = posesFromArray(obj["T_W_C"], what + ".T_W_C");
  const auto n = static_cast<py::ssize_t>(poses.size());
  const auto geo = checkedArray(obj["ig_geo"], what + ".ig_geo", "float64", {n}, "(" + std::to_string(n) + ",) float64");
  py::array keys;
  if (obj.contains("key")) keys = checkedArray(obj["key"], what + ".key", "uint64", {n}, "(" + std::to_string(n) + ",) uint64");
  std::vector<Candidate> out(poses.size());
  for (py::ssize_t i = 0; i < n; ++i) {
    out[static_cast<std::size_t>(i)].T_W_C = poses[static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(i)].geo_gain = static_cast<const double*>(geo.data())[i];
    out[static_cast<std::size_t>(i)].key =
        keys ? static_cast<const std::uint64_t*>(keys.data())[i] : static_cast<std::uint64_t>(i);
  }
  return out;
}

py::dict gaussiansToDict(const GaussianMap& map) {
  const auto n = static_cast<py::ssize_t>(map.size());
  auto means = newArray<float>({n, 3});
  auto log_scales = newArray<float>({n, 3});
  auto scales = newArray<float>({n, 3});
  auto rot = newArray<float>({n, 4});
  auto logits = newArray<float>({n});
  auto opac = newArray<float>({n});
  auto rgb = newArray<float>({n, 3});
  const int sd = map.scaleDims();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    for (int a = 0; a < 3; ++a) {
      means.mutable_data()[3 * i + a] = map.means[3 * u + a];
      rgb.mutable_data()[3 * i + a] = map.rgb[3 * u + a];
      const float ls = map.log_scales[static_cast<std::size_t>(sd) * u + (sd == 3 ? a : 0)];
      log_scales.mutable_data()[3 * i + a] = ls;
      scales.mutable_data()[3 * i + a] = std::exp(ls);
    }
    for (int a = 0; a < 4; ++a)
      rot.mutable_data()[4 * i + a] = map.anisotropic() ? map.rotations[4 * u + a] : (a == 0 ? 1.f : 0.f);
    logits.mutable_data()[i] = map.opacity_logits[u];
    opac.mutable_data()[i] = 1.f / (1.f + std::exp(-map.opacity_logits[u]));
  }
  py::dict d;
  d["means"] = means;
  d["log_scales"] = log_scales;
  d["rotations"] = rot;
  d["opacity_logits"] = logits;
  d["rgb"] = rgb;
  d["scales"] = scales;
  d["opacities"] = opac;
  return d;
}

GaussianMap gaussiansFromDict(py::handle obj, const std::string& what) {
  for (const char* k : {"means", "log_scales", "opacity_logits", "rgb"}) {
    if (!py::isinstance<py::dict>(obj) || !obj.contains(k)) throw ConfigError(what + ": '" + k + "' is missing");
  }
  const auto means = checkedArray(obj["means"], what + ".means", "float32", {-1, 3}, "(N,3) float32");
  const py::ssize_t n = means.shape(0);
  const std::string nt = std::to_string(n);
  const auto ls = checkedArray(obj["log_scales"], what + ".log_scales", "float32", {n, 3}, "(" + nt + ",3) float32");
  const auto lo = checkedArray(obj["opacity_logits"], what + ".opacity_logits", "float32", {n}, "(" + nt + ",) float32");
  const auto rgb = checkedArray(obj["rgb"], what + ".rgb", "float32", {n, 3}, "(" + nt + ",3) float32");
  py::array rot;
  if (obj.contains("rotations"))
    rot = checkedArray(obj["rotations"], what + ".rotations", "float32", {n, 4}, "(" + nt + ",4) float32");
  const auto* m = static_cast<const float*>(means.data());
  const auto* s = static_cast<const float*>(ls.data());
  const auto* q = rot ? static_cast<const float*>(rot.data()) : nullptr;
  // Isotropic when every Gaussian has equal scales and the identity rotation (as loadGaussianPly).
  bool iso = true;
  for (py::ssize_t i = 0; i < n && iso; ++i) {
    iso = s[3 * i] == s[3 * i + 1] && s[3 * i] == s[3 * i + 2] &&
          (!q || (q[4 * i] == 1.f && q[4 * i + 1] == 0.f && q[4 * i + 2] == 0.f && q[4 * i + 3] == 0.f));
  }
  GaussianMap map(!iso);
  const auto* o = static_cast<const float*>(lo.data());
  const auto* c = static_cast<const float*>(rgb.data());
  for (py::ssize_t i = 0; i < n; ++i) {
    map.add(Vec3f(m[3 * i], m[3 * i + 1], m[3 * i + 2]), s[3 * i], o[i], Vec3f(c[3 * i], c[3 * i + 1], c[3 * i + 2]));
    if (!iso) {
      for (int a = 0; a < 3; ++a) map.log_scales[static_cast<std::size_t>(3 * i + a)] = s[3 * i + a];
      for (int a = 0; a < 4; ++a) map.rotations[static_cast<std::size_t>(4 * i + a)] = q ? q[4 * i + a] : (a == 0 ? 1.f : 0.f);
    }
  }
  map.validate(what);
  return map;
}

EpisodeConfig configFrom(py::handle obj, const std::string& what) {
  if (obj.is_none()) return EpisodeConfig{};
  if (py::isinstance<EpisodeConfig>(obj)) return obj.cast<EpisodeConfig>();
  if (py::isinstance<py::dict>(obj)) return parseEpisodeConfig(toJson(obj), what);
  throw ConfigError(what + ": expected an occamview.Config or a dict of settings, got " +
                    py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
}

PinholeCamera cameraFrom(py::handle obj) {
  if (obj.is_none()) return EpisodeConfig{}.camera();
  return obj.cast<PinholeCamera>();
}

}  // namespace occamview::python
