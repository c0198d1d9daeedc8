#include "occamview/splat/gaussian_map.h"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <unordered_set>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/ply_io.h"

namespace occamview {

void GaussianMap::copyFrom(const GaussianMap& o) {
  anisotropic_ = o.anisotropic_;
  means = o.means;
  log_scales = o.log_scales;
  rotations = o.rotations;
  opacity_logits = o.opacity_logits;
  rgb = o.rgb;
}

void GaussianMap::add(const Vec3f& m, float ls, float ol, const Vec3f& c) {
  means.insert(means.end(), {m.x(), m.y(), m.z()});
  for (int k = 0; k < scaleDims(); ++k) log_scales.push_back(ls);
  if (anisotropic_) rotations.insert(rotations.end(), {1.f, 0.f, 0.f, 0.f});
  opacity_logits.push_back(ol);
  rgb.insert(rgb.end(), {c.x(), c.y(), c.z()});
}

void GaussianMap::compact(const std::vector<std::uint8_t>& keep) {
  if (keep.size() != size()) throw ConfigError("GaussianMap::compact: mask size does not match the map");
  const int sd = scaleDims();
  std::size_t w = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    if (!keep[i]) continue;
    if (w != i) {
      for (int k = 0; k < 3; ++k) means[3 * w + k] = means[3 * i + k];
      for (int k = 0; k < sd; ++k) log_scales[sd * w + k] = log_scales[sd * i + k];
      if (anisotropic_) {
        for (int k = 0; k < 4; ++k) rotations[4 * w + k] = rotations[4 * i + k];
      }
      opacity_logits[w] = opacity_logits[i];
      for (int k = 0; k < 3; ++k) rgb[3 * w + k] = rgb[3 * i + k];
    }
    ++w;
  }
  means.resize(3 * w);
  log_scales.resize(sd * w);
  if (anisotropic_) rotations.resize(4 * w);
  opacity_logits.resize(w);
  rgb.resize(3 * w);
}

void GaussianMap::clear() {
  means.clear();
  log_scales.clear();
  rotations.clear();
  opacity_logits.clear();
  rgb.clear();
}

void GaussianMap::validate(const std::string& what) const {
  const std::size_t n = size();
  if (means.size() != 3 * n || log_scales.size() != static_cast<std::size_t>(scaleDims()) * n || rgb.size() != 3 * n ||
      rotations.size() != (anisotropic_ ? 4 * n : 0)) {
    throw FormatError(what + ": Gaussian parameter arrays disagree in length");
  }
  for (const auto* v : {&means, &log_scales, &rotations, &opacity_logits, &rgb}) {
    for (float x : *v) {
      if (!std::isfinite(x)) throw FormatError(what + ": a Gaussian parameter is not finite");
    }
  }
}

std::vector<std::string> inriaPlyPropertyNames() {
  std::vector<std::string> n{"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
  for (int i = 0; i < 45; ++i) n.push_back("f_rest_" + std::to_string(i));
  n.push_back("opacity");
  for (int i = 0; i < 3; ++i) n.push_back("scale_" + std::to_string(i));
  for (int i = 0; i < 4; ++i) n.push_back("rot_" + std::to_string(i));
  return n;
}

void saveGaussianPly(const GaussianMap& map, const std::string& path) {
  map.validate(path);
  // Each property's source: a parameter array's component, or a constant (the unused normals,
  // the higher SH bands, an isotropic map's identity rotation); float32 throughout.
  const auto sd = static_cast<std::size_t>(map.scaleDims());
  const auto component = [](const std::vector<float>& a, std::size_t stride, std::size_t k) {
    return [&a, stride, k](std::size_t i) { return a[stride * i + k]; };
  };
  const auto constant = [](float c) { return [c](std::size_t) { return c; }; };
  std::vector<PlyColumn> columns;
  for (const auto& name : inriaPlyPropertyNames()) {
    if (name == "x" || name == "y" || name == "z") {
      columns.push_back(plyColumn<float>(name, component(map.means, 3, static_cast<std::size_t>(name[0] - 'x'))));
    } else if (name.starts_with("f_dc_")) {
      const std::vector<float>& rgb = map.rgb;
      const auto k = static_cast<std::size_t>(name[5] - '0');
      // In double, then rounded once, as a PLY property value is.
      columns.push_back(
          plyColumn<float>(name, [&rgb, k](std::size_t i) { return static_cast<float>((rgb[3 * i + k] - 0.5) / kShC0); }));
    } else if (name == "opacity") {
      columns.push_back(plyColumn<float>(name, component(map.opacity_logits, 1, 0)));
    } else if (name.starts_with("scale_")) {
      columns.push_back(
          plyColumn<float>(name, component(map.log_scales, sd, sd == 3 ? static_cast<std::size_t>(name[6] - '0') : 0)));
    } else if (name.starts_with("rot_")) {
      const auto k = static_cast<std::size_t>(name[4] - '0');
      columns.push_back(map.anisotropic() ? plyColumn<float>(name, component(map.rotations, 4, k))
                                          : plyColumn<float>(name, constant(k == 0 ? 1.f : 0.f)));
    } else {
      columns.push_back(plyColumn<float>(name, constant(0.f)));
    }
  }
  writePlyColumns(path, "vertex", map.size(), columns);
}

GaussianMap loadGaussianPly(const std::string& path) {
  const PlyData d = readPly(path);
  const PlyElement& v = d.require("vertex", path);
  const std::size_t n = v.count;
  auto col = [&](const std::string& name) -> const std::vector<double>& { return v.require(name, path).values; };
  const auto &x = col("x"), &y = col("y"), &z = col("z");
  const auto &dc0 = col("f_dc_0"), &dc1 = col("f_dc_1"), &dc2 = col("f_dc_2");
  const auto& op = col("opacity");
  const auto &s0 = col("scale_0"), &s1 = col("scale_1"), &s2 = col("scale_2");
  const auto &r0 = col("rot_0"), &r1 = col("rot_1"), &r2 = col("rot_2"), &r3 = col("rot_3");
  bool aniso = false;
  for (std::size_t i = 0; i < n && !aniso; ++i) {
    aniso = s0[i] != s1[i] || s0[i] != s2[i] || r1[i] != 0 || r2[i] != 0 || r3[i] != 0 || r0[i] <= 0;
  }
  GaussianMap m(aniso);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f c(static_cast<float>(dc0[i] * kShC0 + 0.5), static_cast<float>(dc1[i] * kShC0 + 0.5),
                  static_cast<float>(dc2[i] * kShC0 + 0.5));
    m.add(Vec3f(static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(z[i])), static_cast<float>(s0[i]),
          static_cast<float>(op[i]), c);
    if (aniso) {
      m.log_scales[3 * i + 1] = static_cast<float>(s1[i]);
      m.log_scales[3 * i + 2] = static_cast<float>(s2[i]);
      const double qn = std::sqrt(r0[i] * r0[i] + r1[i] * r1[i] + r2[i] * r2[i] + r3[i] * r3[i]);
      if (!(qn > 0)) throw FormatError(path + ": vertex " + std::to_string(i) + " has a zero rotation quaternion");
      const double q[4] = {r0[i], r1[i], r2[i], r3[i]};
      for (int k = 0; k < 4; ++k) m.rotations[4 * i + k] = static_cast<float>(q[k]);
    }
  }
  m.validate(path);
  return m;
}

std::vector<Vec3f> thinnedCenters(const GaussianMap& map, double voxel_m) {
  if (!(voxel_m > 0)) throw ConfigError("thinnedCenters: voxel_m must be positive");
  std::unordered_set<std::uint64_t> seen;
  std::vector<Vec3f> out;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Vec3f p(map.means[3 * i], map.means[3 * i + 1], map.means[3 * i + 2]);
    const auto q = [&](float c) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(c / voxel_m)) & 0x1FFFFF);
    };
    const std::uint64_t key = q(p.x()) | (q(p.y()) << 21) | (q(p.z()) << 42);
    if (seen.insert(key).second) out.push_back(p);
  }
  return out;
}

GaussianParams<float> gaussianParams(const GaussianMap& map) {
  GaussianParams<float> g;
  g.means = map.means.data();
  g.log_scales = map.log_scales.data();
  g.scale_dims = map.scaleDims();
  g.rotations = map.anisotropic() ? map.rotations.data() : nullptr;
  g.opacity_logits = map.opacity_logits.data();
  g.rgb = map.rgb.data();
  g.n = map.size();
  return g;
}

}  // namespace occamview
