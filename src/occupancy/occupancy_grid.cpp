#include "occamview/occupancy/occupancy_grid.h"

#include <zlib.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"

namespace occamview {

void OccupancyGridConfig::validate() const {
  if (!(voxel_size_m > 0.0 && voxel_size_m < 10.0)) {
    throw ConfigError("occupancy: voxel_size_m " + std::to_string(voxel_size_m) + " must lie in (0, 10)");
  }
  if (!(margin_m >= 0.0)) throw ConfigError("occupancy: margin_m " + std::to_string(margin_m) + " must be >= 0");
  if (!(surface_dist_m > 0.0) || surface_dist_m / voxel_size_m > 250.0) {
    throw ConfigError("occupancy: surface_dist_m " + std::to_string(surface_dist_m) + " must be positive and at most 250 voxels");
  }
  if (!(occupied_band_m > 0.0)) {
    throw ConfigError("occupancy: occupied_band_m " + std::to_string(occupied_band_m) + " must be positive");
  }
}

OccupancyGrid::OccupancyGrid(const Aabb& bounds_W, OccupancyGridConfig config) : config_(config) {
  config_.validate();
  if (bounds_W.empty()) throw ConfigError("occupancy: scene bounds are empty");
  const Vec3d lo = bounds_W.min.cast<double>() - Vec3d::Constant(config_.margin_m);
  const Vec3d hi = bounds_W.max.cast<double>() + Vec3d::Constant(config_.margin_m);
  Vec3i dims;
  for (int a = 0; a < 3; ++a) {
    dims[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / config_.voxel_size_m - 1e-9)));
  }
  init(lo, dims);
}

OccupancyGrid::OccupancyGrid(const Vec3d& origin_W, const Vec3i& dims, OccupancyGridConfig config) : config_(config) {
  config_.validate();
  if ((dims.array() <= 0).any()) throw ConfigError("occupancy: grid dimensions must be positive");
  init(origin_W, dims);
}

void OccupancyGrid::init(const Vec3d& origin_W, const Vec3i& dims) {
  revision_.value = 0;
  origin_W_ = origin_W;
  dims_ = dims;
  const double n = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
  if (n > 2e9) throw ConfigError("occupancy: grid of " + std::to_string(n) + " voxels is too large");
  states_.assign(static_cast<std::size_t>(n), static_cast<std::uint8_t>(VoxelState::kUnknown));
  const double r = config_.surface_dist_m / config_.voxel_size_m;
  surface_r_sq_vox_ = static_cast<int>(std::floor(r * r + 1e-9));
  dist_cap_sq_ = static_cast<std::uint16_t>(surface_r_sq_vox_ + 1);  // "farther than surface_dist"
  occ_dist_sq_.assign(states_.size(), dist_cap_sq_);
  occ_site_.assign(states_.size(), {-1, -1, -1});
  if (std::max({dims_.x(), dims_.y(), dims_.z()}) > 32767) {
    throw ConfigError("occupancy: more than 32767 voxels along an axis");
  }
}

void OccupancyGrid::copyFrom(const OccupancyGrid& o) {
  config_ = o.config_;
  dims_ = o.dims_;
  origin_W_ = o.origin_W_;
  states_ = o.states_;
  occ_dist_sq_ = o.occ_dist_sq_;
  occ_site_ = o.occ_site_;
  dist_cap_sq_ = o.dist_cap_sq_;
  surface_r_sq_vox_ = o.surface_r_sq_vox_;
  revision_.value = o.revision();
}

std::uint64_t OccupancyGrid::revision() const {
  static std::atomic<std::uint64_t> next{1};
  if (revision_.value == 0) revision_.value = next.fetch_add(1, std::memory_order_relaxed);
  return revision_.value;
}

VoxelIndex OccupancyGrid::fromLinear(std::size_t i) const {
  const auto nx = static_cast<std::size_t>(dims_.x()), ny = static_cast<std::size_t>(dims_.y());
  return {static_cast<int>(i % nx), static_cast<int>((i / nx) % ny), static_cast<int>(i / (nx * ny))};
}

VoxelIndex OccupancyGrid::voxelAt(const Vec3d& p) const {
  const Vec3d q = (p - origin_W_) / config_.voxel_size_m;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())), static_cast<int>(std::floor(q.z()))};
}

Vec3d OccupancyGrid::corner(const VoxelIndex& v) const { return origin_W_ + Vec3d(v.x, v.y, v.z) * config_.voxel_size_m; }

void OccupancyGrid::set(const VoxelIndex& v, VoxelState s) {
  if (!inBounds(v)) {
    throw ConfigError("occupancy: voxel (" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) +
                      ") is outside the grid");
  }
  revision_.value = 0;
  if (s == VoxelState::kOccupied) {
    markOccupied({linear(v)});
  } else {
    states_[linear(v)] = static_cast<std::uint8_t>(s);
  }
}

VoxelCounts OccupancyGrid::counts() const {
  VoxelCounts c;
  for (auto s : states_) {
    switch (static_cast<VoxelState>(s)) {
      case VoxelState::kUnknown:
        ++c.unknown;
        break;
      case VoxelState::kFree:
        ++c.free;
        break;
      case VoxelState::kFreeNearSurface:
        ++c.free_near_surface;
        break;
      case VoxelState::kOccupied:
        ++c.occupied;
        break;
    }
  }
  return c;
}

// Site propagation (brushfire): each voxel keeps its nearest occupied site; a wave from the new
// sites relaxes 26-neighbours while the squared distance to the carried site improves and stays
// within surface_dist (a voxel's parent on the wave is nearer the site than the voxel, so capping
// at the radius loses nothing inside it). Sequential, so the result does not depend on the thread
// count.
void OccupancyGrid::markOccupied(const std::vector<std::size_t>& idx) {
  struct Item {
    std::uint32_t li;
    std::int16_t x, y, z;
  };
  revision_.value = 0;
  std::vector<Item> queue;
  queue.reserve(idx.size() * 8);
  for (auto i : idx) {
    states_[i] = static_cast<std::uint8_t>(VoxelState::kOccupied);
    if (occ_dist_sq_[i] != 0) {
      occ_dist_sq_[i] = 0;
      const VoxelIndex v = fromLinear(i);
      occ_site_[i] = {static_cast<std::int16_t>(v.x), static_cast<std::int16_t>(v.y), static_cast<std::int16_t>(v.z)};
      queue.push_back({static_cast<std::uint32_t>(i), static_cast<std::int16_t>(v.x), static_cast<std::int16_t>(v.y),
                       static_cast<std::int16_t>(v.z)});
    }
  }
  const long sx = 1, sy = dims_.x(), sz = static_cast<long>(dims_.x()) * dims_.y();
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Item cur = queue[head];
    const auto site = occ_site_[cur.li];
    const int x0 = std::max(0, cur.x - 1), x1 = std::min(dims_.x() - 1, cur.x + 1);
    const int y0 = std::max(0, cur.y - 1), y1 = std::min(dims_.y() - 1, cur.y + 1);
    const int z0 = std::max(0, cur.z - 1), z1 = std::min(dims_.z() - 1, cur.z + 1);
    for (int z = z0; z <= z1; ++z) {
      const int ez = z - site[2];
      for (int y = y0; y <= y1; ++y) {
        const int ey = y - site[1];
        const int eyz = ey * ey + ez * ez;
        long ni = z * sz + y * sy + x0 * sx;
        for (int x = x0; x <= x1; ++x, ++ni) {
          const int ex = x - site[0];
          const int d = ex * ex + eyz;
          if (d >= dist_cap_sq_ || d >= occ_dist_sq_[ni]) continue;
          occ_dist_sq_[ni] = static_cast<std::uint16_t>(d);
          occ_site_[ni] = site;
          queue.push_back({static_cast<std::uint32_t>(ni), static_cast<std::int16_t>(x), static_cast<std::int16_t>(y),
                           static_cast<std::int16_t>(z)});
        }
      }
    }
  }
}

bool OccupancyGrid::nearOccupied(std::size_t i) const { return occ_dist_sq_[i] <= surface_r_sq_vox_; }

namespace {
constexpr char kMagic[16] = "OCCAMVIEW-GRID1";
template <typename T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
T get(const std::string& s, std::size_t& pos, const std::string& path, const char* field) {
  if (pos + sizeof(T) > s.size()) throw FormatError(path + ": truncated at field '" + field + "'");
  T v;
  std::memcpy(&v, s.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}
}  // namespace

void OccupancyGrid::save(const std::string& path) const {
  std::string out(kMagic, sizeof(kMagic));
  for (int a = 0; a < 3; ++a) put(out, static_cast<std::int32_t>(dims_[a]));
  for (int a = 0; a < 3; ++a) put(out, origin_W_[a]);
  put(out, config_.voxel_size_m);
  put(out, config_.margin_m);
  put(out, config_.surface_dist_m);
  put(out, config_.occupied_band_m);
  put(out, static_cast<std::uint8_t>(config_.shell));
  put(out, static_cast<std::uint8_t>(config_.integrator));
  uLongf clen = compressBound(static_cast<uLong>(states_.size()));
  std::string comp(clen, '\0');
  if (compress2(reinterpret_cast<Bytef*>(comp.data()), &clen, states_.data(), static_cast<uLong>(states_.size()), 6) != Z_OK) {
    throw IoError("saving grid " + path + ": compression failed");
  }
  comp.resize(clen);
  put(out, static_cast<std::uint64_t>(clen));
  out += comp;
  writeFileAtomically(path, out);
}

OccupancyGrid OccupancyGrid::load(const std::string& path) {
  requireRegularFile(path, "grid");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError("cannot open grid " + path);
  const std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (s.size() < sizeof(kMagic) || std::memcmp(s.data(), kMagic, sizeof(kMagic)) != 0) {
    throw FormatError(path + ": not an OccamView grid file (bad magic)");
  }
  std::size_t pos = sizeof(kMagic);
  Vec3i dims;
  for (int a = 0; a < 3; ++a) dims[a] = get<std::int32_t>(s, pos, path, "dims");
  Vec3d origin;
  for (int a = 0; a < 3; ++a) origin[a] = get<double>(s, pos, path, "origin");
  OccupancyGridConfig cfg;
  cfg.voxel_size_m = get<double>(s, pos, path, "voxel_size_m");
  cfg.margin_m = get<double>(s, pos, path, "margin_m");
  cfg.surface_dist_m = get<double>(s, pos, path, "surface_dist_m");
  cfg.occupied_band_m = get<double>(s, pos, path, "occupied_band_m");
  const auto shell = get<std::uint8_t>(s, pos, path, "shell");
  const auto integ = get<std::uint8_t>(s, pos, path, "integrator");
  if (shell > 1) throw FormatError(path + ": field 'shell' has unknown value " + std::to_string(shell));
  if (integ > 1) throw FormatError(path + ": field 'integrator' has unknown value " + std::to_string(integ));
  cfg.shell = static_cast<ShellRule>(shell);
  cfg.integrator = static_cast<IntegratorType>(integ);
  if ((dims.array() <= 0).any()) throw FormatError(path + ": field 'dims' is not positive");
  const std::uint64_t clen = get<std::uint64_t>(s, pos, path, "compressed_size");
  if (pos + clen != s.size()) {
    throw FormatError(path + ": field 'compressed_size' is " + std::to_string(clen) + " but " + std::to_string(s.size() - pos) +
                      " bytes follow");
  }
  OccupancyGrid g(origin, dims, cfg);
  const std::size_t n = g.numVoxels();
  uLongf dlen = static_cast<uLongf>(n);
  if (uncompress(g.states_.data(), &dlen, reinterpret_cast<const Bytef*>(s.data() + pos), static_cast<uLong>(clen)) != Z_OK ||
      dlen != n) {
    throw FormatError(path + ": voxel labels are corrupt (decompression failed)");
  }
  std::vector<std::size_t> occ;
  for (std::size_t i = 0; i < n; ++i) {
    if (g.states_[i] > 3) throw FormatError(path + ": voxel " + std::to_string(i) + " has label " + std::to_string(g.states_[i]));
    if (g.states_[i] == static_cast<std::uint8_t>(VoxelState::kOccupied)) occ.push_back(i);
  }
  g.markOccupied(occ);
  return g;
}

namespace {
void stateColor(VoxelState s, std::uint8_t* rgb) {
  static const std::uint8_t c[4][3] = {{110, 110, 110}, {205, 240, 205}, {170, 210, 245}, {150, 20, 20}};
  const auto k = static_cast<int>(s);
  rgb[0] = c[k][0];
  rgb[1] = c[k][1];
  rgb[2] = c[k][2];
}
}  // namespace

ImageRgb8 OccupancyGrid::sliceImage(double z_m, int ppv) const {
  const int iz = static_cast<int>(std::floor((z_m - origin_W_.z()) / config_.voxel_size_m));
  if (iz < 0 || iz >= dims_.z()) {
    throw ConfigError("occupancy slice: z " + std::to_string(z_m) + " m is outside the grid [" + std::to_string(origin_W_.z()) +
                      ", " + std::to_string(origin_W_.z() + dims_.z() * config_.voxel_size_m) + ")");
  }
  ppv = std::max(1, ppv);
  ImageRgb8 img(dims_.x() * ppv, dims_.y() * ppv, 3);
  for (int v = 0; v < img.height(); ++v) {
    for (int u = 0; u < img.width(); ++u) {
      stateColor(state({u / ppv, dims_.y() - 1 - v / ppv, iz}), &img.at(u, v, 0));
    }
  }
  return img;
}

ImageRgb8 OccupancyGrid::topDownImage(int ppv) const {
  ppv = std::max(1, ppv);
  ImageRgb8 img(dims_.x() * ppv, dims_.y() * ppv, 3);
  for (int y = 0; y < dims_.y(); ++y) {
    for (int x = 0; x < dims_.x(); ++x) {
      VoxelState best = VoxelState::kUnknown;
      for (int z = 0; z < dims_.z(); ++z) {
        const VoxelState s = state({x, y, z});
        if (s == VoxelState::kOccupied) {
          best = s;
          break;
        }
        if (s != VoxelState::kUnknown && best == VoxelState::kUnknown) best = VoxelState::kFree;
      }
      for (int dv = 0; dv < ppv; ++dv) {
        for (int du = 0; du < ppv; ++du) stateColor(best, &img.at(x * ppv + du, (dims_.y() - 1 - y) * ppv + dv, 0));
      }
    }
  }
  return img;
}

}  // namespace occamview
