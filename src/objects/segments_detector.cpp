#include "occamview/objects/segments_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/objects/detector_registry.h"

namespace occamview {

void SegmentsConfig::validate() const {
  const auto fail = [](const std::string& field, double v, const std::string& rule) {
    throw ConfigError("detector.segments." + field + ": " + std::to_string(v) + " is not " + rule);
  };
  if (max_planes < 0 || max_planes > 64) fail("max_planes", max_planes, "in [0, 64]");
  if (hypotheses < 1 || hypotheses > 4096) fail("hypotheses", hypotheses, "in [1, 4096]");
  if (sample_step < 1 || sample_step > 64) fail("sample_step", sample_step, "in [1, 64]");
  if (!(plane_distance_m >= 0)) fail("plane_distance_m", plane_distance_m, ">= 0");
  if (!(plane_distance_rel >= 0)) fail("plane_distance_rel", plane_distance_rel, ">= 0");
  if (!(plane_normal_deg > 0 && plane_normal_deg <= 90)) fail("plane_normal_deg", plane_normal_deg, "in (0, 90]");
  if (!(axis_tolerance_deg >= 0 && axis_tolerance_deg < 45)) fail("axis_tolerance_deg", axis_tolerance_deg, "in [0, 45)");
  if (!(min_plane_share > 0 && min_plane_share <= 1)) fail("min_plane_share", min_plane_share, "in (0, 1]");
  if (!(max_beyond_share >= 0 && max_beyond_share <= 1)) fail("max_beyond_share", max_beyond_share, "in [0, 1]");
  if (!(beyond_margin_m >= 0)) fail("beyond_margin_m", beyond_margin_m, ">= 0");
  if (!(connect_distance_m >= 0)) fail("connect_distance_m", connect_distance_m, ">= 0");
  if (!(connect_distance_rel >= 0)) fail("connect_distance_rel", connect_distance_rel, ">= 0");
  if (!(connect_color >= 0 && connect_color <= 255)) fail("connect_color", connect_color, "in [0, 255]");
  if (!(merge_color >= 0 && merge_color <= 255)) fail("merge_color", merge_color, "in [0, 255]");
  if (min_pixels < 1) fail("min_pixels", min_pixels, ">= 1");
  if (!(merge_gap_m >= 0)) fail("merge_gap_m", merge_gap_m, ">= 0");
  if (hole_bridge_px < 0 || hole_bridge_px > 64) fail("hole_bridge_px", hole_bridge_px, "in [0, 64]");
  if (!(min_size_m >= 0)) fail("min_size_m", min_size_m, ">= 0");
  if (!(max_size_m > min_size_m)) fail("max_size_m", max_size_m, "> min_size_m");
  if (!(area_scale_px > 0)) fail("area_scale_px", area_scale_px, "> 0");
  if (!(border_penalty >= 0 && border_penalty <= 1)) fail("border_penalty", border_penalty, "in [0, 1]");
  if (!(hole_penalty >= 0 && hole_penalty <= 1)) fail("hole_penalty", hole_penalty, "in [0, 1]");
}

SegmentsDetector::SegmentsDetector(SegmentsConfig config, double score_threshold)
    : config_(config), score_threshold_(score_threshold) {
  config_.validate();
}

namespace {

constexpr std::int32_t kNoDepth = -1, kStructure = -2, kRejected = -3, kFree = -4;

// The frame back-projected into the world: a point and (where its four neighbours continue the
// surface) a unit normal facing the camera, per pixel.
struct Cloud {
  int w = 0, h = 0;
  std::vector<float> depth;
  std::vector<Vec3f> p_W, n_W;
  std::vector<std::uint8_t> valid, has_normal;
  std::size_t n_valid = 0;
};

bool finitePositive(float d) { return d > 0 && std::isfinite(d); }

Cloud backProject(const Frame& f, const SegmentsConfig& cfg) {
  Cloud c;
  c.w = f.depth.width();
  c.h = f.depth.height();
  const std::size_t n = static_cast<std::size_t>(c.w) * static_cast<std::size_t>(c.h);
  c.depth.assign(f.depth.data(), f.depth.data() + n);
  c.p_W.assign(n, Vec3f::Zero());
  c.n_W.assign(n, Vec3f::Zero());
  c.valid.assign(n, 0);
  c.has_normal.assign(n, 0);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(c.w) + static_cast<std::size_t>(x);
      if (!finitePositive(c.depth[i])) {
        c.depth[i] = 0;
        continue;
      }
      c.valid[i] = 1;
      ++c.n_valid;
      c.p_W[i] = f.T_W_C * f.camera.unproject(Vec2f(static_cast<float>(x), static_cast<float>(y)), c.depth[i]);
    }
  const Vec3f eye = f.T_W_C.translation();
  const auto continuous = [&](std::size_t a, std::size_t b) {
    const float d = std::min(c.depth[a], c.depth[b]);
    return c.valid[b] && std::abs(c.depth[a] - c.depth[b]) <= cfg.connect_distance_m + cfg.connect_distance_rel * d;
  };
  const auto W = static_cast<std::size_t>(c.w);
  for (int y = 1; y + 1 < c.h; ++y)
    for (int x = 1; x + 1 < c.w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + static_cast<std::size_t>(x);
      if (!c.valid[i] || !continuous(i, i - 1) || !continuous(i, i + 1) || !continuous(i, i - W) || !continuous(i, i + W))
        continue;
      Vec3f nrm = (c.p_W[i + 1] - c.p_W[i - 1]).cross(c.p_W[i + W] - c.p_W[i - W]);
      const float len = nrm.norm();
      if (!(len > 0)) continue;
      nrm /= len;
      if (nrm.dot(eye - c.p_W[i]) < 0) nrm = -nrm;
      c.n_W[i] = nrm;
      c.has_normal[i] = 1;
    }
  return c;
}

// One plane hypothesis n · p + offset = 0 (n unit, towards the camera).
struct PlaneFit {
  Vec3f n = Vec3f::Zero();
  float offset = 0;
};

float tolerance(const SegmentsConfig& cfg, float depth) {
  return static_cast<float>(cfg.plane_distance_m + cfg.plane_distance_rel * depth);
}

bool onPlane(const Cloud& c, std::size_t i, const PlaneFit& pl, const SegmentsConfig& cfg, float cos_normal) {
  if (std::abs(pl.n.dot(c.p_W[i]) + pl.offset) > tolerance(cfg, c.depth[i])) return false;
  return !c.has_normal[i] || pl.n.dot(c.n_W[i]) >= cos_normal;
}

// The hypothesis of one pixel's normal, snapped to gravity (horizontal: ±z; vertical: its
// horizontal part), or none when the normal is neither within the axis tolerance.
bool axisHypothesis(const Cloud& c, std::size_t i, const SegmentsConfig& cfg, PlaneFit* out) {
  const Vec3f& nrm = c.n_W[i];
  const float tol = static_cast<float>(degToRad(cfg.axis_tolerance_deg));
  Vec3f n;
  if (std::abs(nrm.z()) >= std::cos(tol)) {
    n = Vec3f(0, 0, nrm.z() > 0 ? 1.f : -1.f);
  } else if (std::abs(nrm.z()) <= std::sin(tol)) {
    n = Vec3f(nrm.x(), nrm.y(), 0);
    const float len = n.norm();
    if (!(len > 0)) return false;
    n /= len;
  } else {
    return false;
  }
  out->n = n;
  out->offset = -n.dot(c.p_W[i]);
  return true;
}

// Refits the plane to its sample inliers: the mean offset; for a vertical plane also the normal,
// the direction of least spread of the inliers' (x, y) (the normal kept on the camera's side).
void refit(const Cloud& c, const std::vector<std::size_t>& inliers, PlaneFit* pl) {
  if (inliers.size() < 3) return;
  const bool vertical = pl->n.z() == 0;
  if (vertical) {
    double mx = 0, my = 0;
    for (std::size_t i : inliers) {
      mx += c.p_W[i].x();
      my += c.p_W[i].y();
    }
    mx /= static_cast<double>(inliers.size());
    my /= static_cast<double>(inliers.size());
    double sxx = 0, sxy = 0, syy = 0;
    for (std::size_t i : inliers) {
      const double dx = c.p_W[i].x() - mx, dy = c.p_W[i].y() - my;
      sxx += dx * dx;
      sxy += dx * dy;
      syy += dy * dy;
    }
    // The eigenvector of the smaller eigenvalue of [[sxx, sxy], [sxy, syy]].
    const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
    const double lmin = tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det));
    Eigen::Vector2d v =
        std::abs(sxy) > 1e-12 ? Eigen::Vector2d(lmin - syy, sxy) : (sxx < syy ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1));
    if (v.norm() > 0) {
      v.normalize();
      Vec3f n(static_cast<float>(v.x()), static_cast<float>(v.y()), 0);
      if (n.dot(pl->n) < 0) n = -n;
      pl->n = n;
    }
  }
  double off = 0;
  for (std::size_t i : inliers) off += -pl->n.dot(c.p_W[i]);
  pl->offset = static_cast<float>(off / static_cast<double>(inliers.size()));
}

}  // namespace

SegmentsResult SegmentsDetector::segment(const Frame& f) const {
  const SegmentsConfig& cfg = config_;
  const Cloud c = backProject(f, cfg);
  SegmentsResult r;
  r.width = c.w;
  r.height = c.h;
  const std::size_t n = c.depth.size();
  r.label.assign(n, kNoDepth);
  for (std::size_t i = 0; i < n; ++i)
    if (c.valid[i]) r.label[i] = kFree;
  if (c.n_valid == 0) return r;
  const auto W = static_cast<std::size_t>(c.w), H = static_cast<std::size_t>(c.h);
  const Vec3f eye = f.T_W_C.translation();
  const float cos_normal = static_cast<float>(std::cos(degToRad(cfg.plane_normal_deg)));
  const float cos_corner = 0.5f;  // 60°
  const auto step = static_cast<std::size_t>(cfg.sample_step);
  const double min_plane = cfg.min_plane_share * static_cast<double>(c.n_valid);
  // Fitted planes' pixels leave the sampling: a plane taken as structure leaves the image too; one
  // that is not (a table top) stays for the segments but is not fitted again.
  std::vector<std::uint8_t> fitted(n, 0);
  std::vector<std::size_t> sample, pool, inliers;
  for (std::size_t y = 0; y < static_cast<std::size_t>(c.h); y += step)
    for (std::size_t x = 0; x < W; x += step)
      if (c.valid[y * W + x]) sample.push_back(y * W + x);
  const double sample_weight = static_cast<double>(c.n_valid) / static_cast<double>(std::max<std::size_t>(1, sample.size()));
  for (int k = 0; k < cfg.max_planes; ++k) {
    pool.clear();
    for (std::size_t i : sample)
      if (!fitted[i] && c.has_normal[i]) pool.push_back(i);
    if (static_cast<double>(pool.size()) * sample_weight < min_plane) break;
    // Hypotheses from evenly spread pool pixels (no random draw: the same frame, the same planes).
    PlaneFit best;
    std::size_t best_count = 0;
    const auto n_hyp = static_cast<std::size_t>(cfg.hypotheses);
    for (std::size_t h = 0; h < n_hyp; ++h) {
      const std::size_t at = std::min(pool.size() - 1, (2 * h + 1) * pool.size() / (2 * n_hyp));
      PlaneFit pl;
      if (!axisHypothesis(c, pool[at], cfg, &pl)) continue;
      std::size_t count = 0;
      for (std::size_t i : sample) count += !fitted[i] && onPlane(c, i, pl, cfg, cos_normal);
      if (count > best_count) {
        best_count = count;
        best = pl;
      }
    }
    if (static_cast<double>(best_count) * sample_weight < min_plane) break;
    inliers.clear();
    for (std::size_t i : sample)
      if (!fitted[i] && onPlane(c, i, best, cfg, cos_normal)) inliers.push_back(i);
    refit(c, inliers, &best);
    if (best.n.dot(eye) + best.offset < 0) {  // keep the camera on the positive side
      best.n = -best.n;
      best.offset = -best.offset;
    }
    SegmentsResult::Plane plane;
    plane.normal_W = best.n;
    plane.offset = best.offset;
    // The plane's surface in the image: per row and per column, the span of its pixels. What is
    // measured beyond the plane counts only outside both spans of its pixel: a doorway or a window
    // has the wall on both sides in its row, the wall around a cabinet front or the floor around
    // a table top does not.
    std::vector<int> row_lo(H, c.w), row_hi(H, -1), col_lo(W, c.h), col_hi(W, -1);
    for (std::size_t i = 0; i < n; ++i) {
      if (!c.valid[i] || fitted[i] || !onPlane(c, i, best, cfg, cos_normal)) continue;
      ++plane.pixels;
      const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
      row_lo[i / W] = std::min(row_lo[i / W], x);
      row_hi[i / W] = std::max(row_hi[i / W], x);
      col_lo[i % W] = std::min(col_lo[i % W], y);
      col_hi[i % W] = std::max(col_hi[i % W], y);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!c.valid[i]) continue;
      const float s = best.n.dot(c.p_W[i]) + best.offset;
      if (!(s < -(tolerance(cfg, c.depth[i]) + static_cast<float>(cfg.beyond_margin_m)))) continue;
      const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
      const bool in_row = x >= row_lo[i / W] && x <= row_hi[i / W], in_col = y >= col_lo[i % W] && y <= col_hi[i % W];
      plane.beyond += !in_row && !in_col;
    }
    plane.structure = static_cast<double>(plane.pixels) >= min_plane &&
                      static_cast<double>(plane.beyond) <= cfg.max_beyond_share * static_cast<double>(c.n_valid);
    // Structure takes the pixels close to its plane with a normal within 60° of its own (a room
    // corner's pixels, whose normal mixes two walls, but not an object's side standing on the
    // floor); a plane that is not structure only its own surface.
    for (std::size_t i = 0; i < n; ++i) {
      if (!c.valid[i] || fitted[i]) continue;
      if (plane.structure) {
        if (!onPlane(c, i, best, cfg, cos_corner)) continue;
        r.label[i] = kStructure;
      } else if (!onPlane(c, i, best, cfg, cos_normal)) {
        continue;
      }
      fitted[i] = 1;
    }
    r.planes.push_back(plane);
  }
  // Segments: 4-connected components of what is left, continuous in depth (and colour), seeded in
  // row-major order.
  std::vector<std::int32_t> comp(n, -1);
  struct Part {
    std::size_t pixels = 0;
    Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
    Vec3d rgb_sum = Vec3d::Zero();
  };
  std::vector<Part> parts;
  const bool colour = f.rgb.width() == c.w && f.rgb.height() == c.h && f.rgb.channels() == 3;
  const auto rgbAt = [&](std::size_t i) {
    const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
    return Vec3d(f.rgb.at(x, y, 0), f.rgb.at(x, y, 1), f.rgb.at(x, y, 2));
  };
  const auto joins = [&](std::size_t a, std::size_t b) {
    const float d = std::min(c.depth[a], c.depth[b]);
    if (std::abs(c.depth[a] - c.depth[b]) >
        static_cast<float>(cfg.connect_distance_m + cfg.connect_distance_rel * static_cast<double>(d)))
      return false;
    return !(colour && cfg.connect_color > 0) || (rgbAt(a) - rgbAt(b)).cwiseAbs().maxCoeff() <= cfg.connect_color;
  };
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (r.label[seed] != kFree || comp[seed] >= 0) continue;
    const auto id = static_cast<std::int32_t>(parts.size());
    Part part;
    stack.assign(1, seed);
    comp[seed] = id;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++part.pixels;
      part.lo = part.lo.cwiseMin(c.p_W[i]);
      part.hi = part.hi.cwiseMax(c.p_W[i]);
      if (colour && cfg.merge_color > 0) part.rgb_sum += rgbAt(i);
      const std::size_t x = i % W, y = i / W;
      const std::size_t nb[4] = {x > 0 ? i - 1 : n, x + 1 < W ? i + 1 : n, y > 0 ? i - W : n, y + 1 < H ? i + W : n};
      for (std::size_t j : nb)
        if (j < n && r.label[j] == kFree && comp[j] < 0 && joins(i, j)) {
          comp[j] = id;
          stack.push_back(j);
        }
    }
    parts.push_back(part);
  }
  // Parts of one object that a depth step separates in the image (a chair's back leg below its
  // seat, a lamp on a table): neighbours in the image whose world boxes, grown by merge_gap_m,
  // overlap join, longest shared outline first, as long as the joined box stays ≤ max_size_m.
  std::vector<std::pair<std::uint64_t, std::size_t>> pairs;  // (a << 32 | b, shared outline)
  {
    std::vector<std::uint64_t> keys;
    for (std::size_t i = 0; i < n; ++i) {
      if (comp[i] < 0) continue;
      const std::size_t x = i % W, y = i / W;
      // The next pixel right and down, across at most hole_bridge_px pixels without depth (a
      // band of missing depth through an object does not cut it in two).
      const auto across = [&](std::size_t at, std::size_t left, std::size_t stride) {
        for (std::size_t k = 0; k <= static_cast<std::size_t>(cfg.hole_bridge_px) && k < left; ++k, at += stride)
          if (c.valid[at]) return at;
        return n;
      };
      for (std::size_t j : {x + 1 < W ? across(i + 1, W - 1 - x, 1) : n, y + 1 < H ? across(i + W, H - 1 - y, W) : n}) {
        if (j >= n || comp[j] < 0 || comp[j] == comp[i]) continue;
        const auto lo = static_cast<std::uint64_t>(std::min(comp[i], comp[j])),
                   hi = static_cast<std::uint64_t>(std::max(comp[i], comp[j]));
        keys.push_back(lo << 32 | hi);
      }
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t k = 0; k < keys.size();) {
      std::size_t e = k;
      while (e < keys.size() && keys[e] == keys[k]) ++e;
      pairs.emplace_back(keys[k], e - k);
      k = e;
    }
    std::stable_sort(pairs.begin(), pairs.end(), [](const auto& u, const auto& v) { return u.second > v.second; });
  }
  std::vector<std::int32_t> root(parts.size());
  for (std::size_t k = 0; k < root.size(); ++k) root[k] = static_cast<std::int32_t>(k);
  const auto find = [&](std::int32_t k) {
    while (root[static_cast<std::size_t>(k)] != k)
      k = root[static_cast<std::size_t>(k)] = root[static_cast<std::size_t>(root[static_cast<std::size_t>(k)])];
    return k;
  };
  const float gap = static_cast<float>(cfg.merge_gap_m);
  for (const auto& [key, shared] : pairs) {
    std::int32_t ra = find(static_cast<std::int32_t>(key >> 32)), rb = find(static_cast<std::int32_t>(key & 0xFFFFFFFFu));
    if (ra == rb) continue;
    Part& pa = parts[static_cast<std::size_t>(ra)];
    Part& pb = parts[static_cast<std::size_t>(rb)];
    const bool touch = (pa.lo.array() - gap <= pb.hi.array()).all() && (pb.lo.array() - gap <= pa.hi.array()).all();
    const double size = (pa.hi.cwiseMax(pb.hi) - pa.lo.cwiseMin(pb.lo)).maxCoeff();
    if (!touch || size > cfg.max_size_m) continue;
    if (colour && cfg.merge_color > 0 &&
        (pa.rgb_sum / static_cast<double>(pa.pixels) - pb.rgb_sum / static_cast<double>(pb.pixels)).cwiseAbs().maxCoeff() >
            cfg.merge_color)
      continue;
    if (rb < ra) std::swap(ra, rb);  // the root is the part seeded first
    Part& into = parts[static_cast<std::size_t>(ra)];
    const Part& from = parts[static_cast<std::size_t>(rb)];
    into.pixels += from.pixels;
    into.rgb_sum += from.rgb_sum;
    into.lo = into.lo.cwiseMin(from.lo);
    into.hi = into.hi.cwiseMax(from.hi);
    root[static_cast<std::size_t>(rb)] = ra;
  }
  // Each joined segment: kept or rejected, its box and outline; detections in seed order.
  std::vector<std::int32_t> group(parts.size(), kRejected);
  struct Box {
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
    std::size_t border = 0, hole = 0, outline = 0;
  };
  std::vector<Box> boxes;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const auto rk = static_cast<std::size_t>(find(static_cast<std::int32_t>(k)));
    if (rk != k) continue;
    const Part& p = parts[k];
    const double size = (p.hi - p.lo).maxCoeff();
    if (static_cast<int>(p.pixels) < cfg.min_pixels || size < cfg.min_size_m || size > cfg.max_size_m) continue;
    group[k] = static_cast<std::int32_t>(boxes.size());
    boxes.emplace_back();
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (comp[i] < 0) continue;
    const std::int32_t g = group[static_cast<std::size_t>(find(comp[i]))];
    r.label[i] = g;
    if (g < 0) continue;
    Box& b = boxes[static_cast<std::size_t>(g)];
    const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
    b.x0 = std::min(b.x0, x);
    b.x1 = std::max(b.x1, x);
    b.y0 = std::min(b.y0, y);
    b.y1 = std::max(b.y1, y);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t g = r.label[i];
    if (g < 0) continue;
    Box& b = boxes[static_cast<std::size_t>(g)];
    const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
    const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
    for (int e = 0; e < 4; ++e) {
      if (nx[e] < 0 || ny[e] < 0 || nx[e] >= c.w || ny[e] >= c.h) {
        ++b.border;
        ++b.outline;
        continue;
      }
      const std::size_t j = static_cast<std::size_t>(ny[e]) * W + static_cast<std::size_t>(nx[e]);
      if (r.label[j] == g) continue;  // inside the segment
      ++b.outline;
      b.hole += !c.valid[j];
    }
  }
  std::vector<std::size_t> pixels(boxes.size(), 0);
  for (std::size_t k = 0; k < parts.size(); ++k)
    if (group[k] >= 0) pixels[static_cast<std::size_t>(group[k])] = parts[k].pixels;
  for (std::size_t g = 0; g < boxes.size(); ++g) {
    const Box& b = boxes[g];
    const double bs = b.outline ? static_cast<double>(b.border) / static_cast<double>(b.outline) : 0.0;
    const double hs = b.outline ? static_cast<double>(b.hole) / static_cast<double>(b.outline) : 0.0;
    const double score = (1.0 - std::exp(-static_cast<double>(pixels[g]) / cfg.area_scale_px)) * (1.0 - cfg.border_penalty * bs) *
                         (1.0 - cfg.hole_penalty * hs);
    Detection d;
    d.x0 = static_cast<float>(b.x0);
    d.y0 = static_cast<float>(b.y0);
    d.x1 = static_cast<float>(b.x1 + 1);
    d.y1 = static_cast<float>(b.y1 + 1);
    d.label = "object";
    d.score = static_cast<float>(score);
    r.detections.push_back(d);
  }
  return r;
}

std::vector<Detection> SegmentsDetector::detect(const Frame& frame, int /*frame_index*/) {
  std::vector<Detection> out;
  for (Detection& d : segment(frame).detections)
    if (d.score >= score_threshold_) out.push_back(std::move(d));
  return out;
}

std::unique_ptr<Detector> makeSegmentsDetector(const DetectorSetup& setup);
std::unique_ptr<Detector> makeSegmentsDetector(const DetectorSetup& setup) {
  return std::make_unique<SegmentsDetector>(setup.segments, setup.score_threshold);
}
void checkSegmentsSetup(const DetectorSetup& setup);
void checkSegmentsSetup(const DetectorSetup& setup) { setup.segments.validate(); }

}  // namespace occamview
