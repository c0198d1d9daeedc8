#include "occamview/occupancy/integrator.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"
#include "occamview/core/threads.h"
#include "occamview/occupancy/ray_query.h"

namespace occamview {

namespace {

void checkInputs(const DepthImage& depth, const PinholeCamera& camera) {
  camera.validate("occupancy integrate");
  if (depth.width() != camera.width || depth.height() != camera.height || depth.channels() != 1) {
    throw ConfigError("occupancy integrate: depth image " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()) +
                      " does not match the camera " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
}

enum class Label : std::uint8_t { kNone, kOccupied, kFreeCandidate, kShell };

// The projective rule for one voxel at camera depth z seen through a pixel of depth d.
Label classify(double d, double z, const OccupancyGridConfig& c) {
  if (!(d > 0.0)) return Label::kNone;  // invalid depth creates no free space
  const double diff = d - z;
  if (std::abs(diff) < c.occupied_band_m) return Label::kOccupied;
  if (diff > c.surface_dist_m) return Label::kFreeCandidate;
  if (diff >= c.occupied_band_m) return Label::kShell;
  return Label::kNone;  // behind the surface
}

// The labels one parallel chunk (a z-slab or an image row) found, in its own deterministic order.
struct LabelLists {
  std::vector<std::size_t> occupied, free_candidates, shell;
  void add(Label label, std::size_t li) {
    switch (label) {
      case Label::kOccupied:
        occupied.push_back(li);
        break;
      case Label::kFreeCandidate:
        free_candidates.push_back(li);
        break;
      case Label::kShell:
        shell.push_back(li);
        break;
      case Label::kNone:
        break;
    }
  }
};

// Applies the labels of one frame, chunks in order: occupied first (updating the distance field),
// then free candidates split by their distance to occupied voxels, then the shell. A free
// candidate that another chunk found occupied in the same frame stays occupied (labelled voxels
// are skipped).
void apply(OccupancyGrid& grid, const std::vector<LabelLists>& chunks, IntegrationStats& st) {
  std::vector<std::size_t> new_occ;
  for (const auto& c : chunks) {
    for (auto i : c.occupied) {
      if (grid.stateLinear(i) == VoxelState::kUnknown) new_occ.push_back(i);
    }
  }
  std::sort(new_occ.begin(), new_occ.end());
  new_occ.erase(std::unique(new_occ.begin(), new_occ.end()), new_occ.end());
  grid.markOccupied(new_occ);
  st.new_occupied += new_occ.size();
  for (const auto& c : chunks) {
    for (auto i : c.free_candidates) {
      if (grid.stateLinear(i) != VoxelState::kUnknown) continue;
      const bool near = grid.nearOccupied(i);
      grid.set(grid.fromLinear(i), near ? VoxelState::kFreeNearSurface : VoxelState::kFree);
      (near ? st.new_free_near_surface : st.new_free) += 1;
    }
  }
  if (grid.config().shell == ShellRule::kResolve) {
    for (const auto& c : chunks) {
      for (auto i : c.shell) {
        if (grid.stateLinear(i) != VoxelState::kUnknown) continue;
        grid.set(grid.fromLinear(i), VoxelState::kFreeNearSurface);
        ++st.new_free_near_surface;
      }
    }
  }
}

int threadsFor(const OccupancyGridConfig& c) { return resolveThreads(c.num_threads); }

}  // namespace

IntegrationStats integrateDepth(OccupancyGrid& grid, const DepthImage& depth, const PinholeCamera& camera, const Pose& T_W_C) {
  return grid.config().integrator == IntegratorType::kRaycast ? integrateRaycast(grid, depth, camera, T_W_C)
                                                              : integrateProjective(grid, depth, camera, T_W_C);
}

IntegrationStats integrateProjective(OccupancyGrid& grid, const DepthImage& depth, const PinholeCamera& cam, const Pose& T_W_C) {
  checkInputs(depth, cam);
  IntegrationStats st;
  const OccupancyGridConfig& cfg = grid.config();
  float d_max = 0.f;
  for (float d : depth.values()) d_max = std::max(d_max, d);
  if (!(d_max > 0.f)) return st;
  // The frustum's box: the camera centre and the four image corners at the largest depth plus
  // the band (no labelled voxel can lie beyond it).
  const Eigen::Matrix3d R = T_W_C.linear().cast<double>();
  const Vec3d t = T_W_C.translation().cast<double>();
  const double reach = d_max + cfg.occupied_band_m + grid.voxelSize();
  Vec3d lo = t, hi = t;
  for (const auto& [u, v] :
       {std::pair{-0.5, -0.5}, {cam.width - 0.5, -0.5}, {-0.5, cam.height - 0.5}, {cam.width - 0.5, cam.height - 0.5}}) {
    const Vec3d p = t + R * (Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0) * reach);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3i dims = grid.dims();
  const VoxelIndex a = grid.voxelAt(lo), b = grid.voxelAt(hi);
  const int x0 = std::max(0, a.x), y0 = std::max(0, a.y), z0 = std::max(0, a.z);
  const int x1 = std::min(dims.x() - 1, b.x), y1 = std::min(dims.y() - 1, b.y), z1 = std::min(dims.z() - 1, b.z);
  if (x0 > x1 || y0 > y1 || z0 > z1) return st;
  const int nz = z1 - z0 + 1;
  st.voxels_in_range = static_cast<std::size_t>(x1 - x0 + 1) * (y1 - y0 + 1) * nz;
  // T_C_W applied to voxel centres, incrementally along x.
  const Eigen::Matrix3d Rt = R.transpose();
  const Vec3d step_x = Rt * Vec3d(grid.voxelSize(), 0, 0);
  const double fx = cam.fx, fy = cam.fy, cx = cam.cx, cy = cam.cy;
  const int W = cam.width, H = cam.height;
  const float* D = depth.data();
  std::vector<LabelLists> lists(nz);
  std::vector<std::size_t> tested(nz, 0);
  // Each x-row of voxel centres is a line p_C(x) = A + x·B in the camera frame; the frustum
  // (0 < z ≤ reach, the four image edges at ±0.5 px) is an intersection of half-spaces that are
  // linear in x, so the row's part inside it is one interval, found without projecting.
  const double zmax = reach;
  const double ul = -0.5, ur = W - 0.5, vt = -0.5, vb = H - 0.5;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threadsFor(cfg))
  for (int kz = 0; kz < nz; ++kz) {
    const int z = z0 + kz;
    for (int y = y0; y <= y1; ++y) {
      const Vec3d A = Rt * (grid.center({x0, y, z}) - t);
      double lo_x = 0.0, hi_x = x1 - x0;
      // Keeps x with a + b·x ≥ 0 (or > 0 when strict) inside [lo_x, hi_x].
      auto clip = [&](double ca, double cb) {
        if (std::abs(cb) < 1e-15) {
          if (ca < 0) hi_x = -1;
          return;
        }
        const double r = -ca / cb;
        if (cb > 0)
          lo_x = std::max(lo_x, std::ceil(r - 1e-9));
        else
          hi_x = std::min(hi_x, std::floor(r + 1e-9));
      };
      const Vec3d& B = step_x;
      clip(A.z() - 1e-9, B.z());                                                   // z > 0
      clip(zmax - A.z(), -B.z());                                                  // z ≤ reach
      clip(fx * A.x() + (cx - ul) * A.z(), fx * B.x() + (cx - ul) * B.z());        // u ≥ −0.5
      clip(-(fx * A.x() + (cx - ur) * A.z()), -(fx * B.x() + (cx - ur) * B.z()));  // u ≤ W − 0.5
      clip(fy * A.y() + (cy - vt) * A.z(), fy * B.y() + (cy - vt) * B.z());        // v ≥ −0.5
      clip(-(fy * A.y() + (cy - vb) * A.z()), -(fy * B.y() + (cy - vb) * B.z()));  // v ≤ H − 0.5
      if (lo_x > hi_x) continue;
      const int xa = x0 + static_cast<int>(lo_x), xb = x0 + static_cast<int>(hi_x);
      Vec3d p_C = A + static_cast<double>(xa - x0) * B;
      std::size_t li = grid.linear({xa, y, z});
      for (int x = xa; x <= xb; ++x, ++li, p_C += step_x) {
        if (grid.stateLinear(li) != VoxelState::kUnknown) continue;
        ++tested[kz];
        if (p_C.z() <= 0.0) continue;
        const double inv = 1.0 / p_C.z();
        const long pu = std::lround(fx * p_C.x() * inv + cx);
        const long pv = std::lround(fy * p_C.y() * inv + cy);
        if (pu < 0 || pv < 0 || pu >= W || pv >= H) continue;
        lists[kz].add(classify(D[pv * W + pu], p_C.z(), cfg), li);
      }
    }
  }
  for (int kz = 0; kz < nz; ++kz) st.unknown_tested += tested[kz];
  apply(grid, lists, st);
  return st;
}

IntegrationStats integrateRaycast(OccupancyGrid& grid, const DepthImage& depth, const PinholeCamera& cam, const Pose& T_W_C) {
  checkInputs(depth, cam);
  IntegrationStats st;
  const OccupancyGridConfig& cfg = grid.config();
  const Eigen::Matrix3d R = T_W_C.linear().cast<double>();
  const Vec3d t = T_W_C.translation().cast<double>();
  const Eigen::Matrix3d Rt = R.transpose();
  const int H = cam.height;
  std::vector<LabelLists> lists(H);
  std::vector<std::size_t> visited(H, 0), tested(H, 0);
#pragma omp parallel for schedule(dynamic, 4) num_threads(threadsFor(cfg))
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const double d = depth.at(u, v);
      if (!(d > 0.0)) continue;
      const Vec3d dir_C((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Vec3d end = t + R * (dir_C * d);
      const VoxelIndex end_v = grid.voxelAt(end);
      if (grid.inBounds(end_v)) lists[v].add(Label::kOccupied, grid.linear(end_v));
      traverseSegment(grid, t, end, [&](const VoxelIndex& vox, double) {
        ++visited[v];
        if (vox == end_v) return false;
        const std::size_t li = grid.linear(vox);
        if (grid.stateLinear(li) != VoxelState::kUnknown) return true;
        ++tested[v];
        const double z = (Rt * (grid.center(vox) - t)).z();
        lists[v].add(classify(d, z, cfg), li);
        return true;
      });
    }
  }
  for (int v = 0; v < H; ++v) {
    st.voxels_in_range += visited[v];
    st.unknown_tested += tested[v];
  }
  apply(grid, lists, st);
  return st;
}

}  // namespace occamview
