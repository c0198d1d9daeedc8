// Wall solids of Sweet Home 3D homes: outlines, mitres, round walls and openings
// (../shared/spec/sh3d.md §4).
//
// A wall quad is cut into cells on a grid of breakpoints along its axis (u) and in height (z):
// the ends of the outline and of each opening. A cell is solid unless its centre lies inside an
// opening; solid cells emit their two side faces, and an end/bottom/top face only where the
// neighbouring cell is not solid. That gives the wall below and above each hole, with reveal faces,
// and a closed solid everywhere else.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "sh3d_geometry.h"

namespace occamview::sh3d {

Rgb8 colorFromArgb(std::uint32_t argb) {
  return {static_cast<std::uint8_t>((argb >> 16) & 0xff), static_cast<std::uint8_t>((argb >> 8) & 0xff),
          static_cast<std::uint8_t>(argb & 0xff)};
}

WallSpan wallSpan(const Home& home, const Wall& w) {
  WallSpan s;
  const Level* lvl = w.level.empty() ? nullptr : home.findLevel(w.level);
  const double elev = lvl ? lvl->elevation : 0.0;
  const bool lowest = !lvl || home.levels.empty() || lvl == &home.levels.front();
  s.bottom = lowest ? elev : elev - lvl->floor_thickness;
  const double h = w.height.value_or(lvl ? lvl->height : home.wall_height);
  s.top_start = elev + h;
  s.top_end = elev + w.height_at_end.value_or(h);
  return s;
}

namespace {

struct Outline {
  Vec2d ls, le, re, rs;  // left start/end, right end/start (plan)
};

Outline straightOutline(const Wall& w) {
  const double th = std::atan2(w.y_end - w.y_start, w.x_end - w.x_start);
  const double s = std::sin(th) * w.thickness / 2, c = std::cos(th) * w.thickness / 2;
  return {{w.x_start + s, w.y_start - c}, {w.x_end + s, w.y_end - c}, {w.x_end - s, w.y_end + c}, {w.x_start - s, w.y_start + c}};
}

const Wall* findWall(const Home& h, const std::string& id) {
  if (id.empty()) return nullptr;
  for (const auto& w : h.walls) {
    if (w.id == id) return &w;
  }
  return nullptr;
}

// Moves `corner` to the intersection of line (a0,a1) with line (b0,b1), unless the lines are
// (nearly) parallel or the intersection is more than 2·thickness away.
void miter(Vec2d& corner, const Vec2d& a0, const Vec2d& a1, const Vec2d& b0, const Vec2d& b1, double thickness) {
  const auto x = poly2d::lineIntersection(a0, a1, b0, b1);
  if (x && (*x - corner).norm() <= 2 * thickness) corner = *x;
}

}  // namespace

std::vector<std::array<Vec2d, 4>> wallQuads(const Home& home, const Wall& w) {
  std::vector<std::array<Vec2d, 4>> quads;
  const double len = std::hypot(w.x_end - w.x_start, w.y_end - w.y_start);
  if (w.arc_extent && std::abs(*w.arc_extent) > 1e-6 && len > 1e-6) {
    const double a = *w.arc_extent;
    const double beta = std::abs(a) > std::numbers::pi ? -(std::numbers::pi + a) / 2 : (std::numbers::pi - a) / 2;
    const double k = -std::tan(beta) * len / 2;
    const double phi = std::atan2(w.x_start - w.x_end, w.y_end - w.y_start);
    const Vec2d mid((w.x_start + w.x_end) / 2, (w.y_start + w.y_end) / 2);
    const Vec2d ctr = mid + k * Vec2d(std::cos(phi), std::sin(phi));
    const double r = (ctr - Vec2d(w.x_start, w.y_start)).norm();
    const double a0 =
        std::atan2(ctr.y() - w.y_start, ctr.x() - w.x_start) + 2 * std::atan2(w.y_start - w.y_end, w.x_end - w.x_start);
    double delta = a / std::sqrt((r + w.thickness / 2) * std::abs(a));
    int n = static_cast<int>(std::trunc(a / delta));
    if (n * delta != a) {
      n += 1;
      delta = a / n;
    }
    n = std::max(n, 1);
    const double r_out = r + w.thickness / 2, r_in = std::max(0.0, r - w.thickness / 2);
    auto at = [&](int i, double R) {
      const double ang = a0 + a - i * delta;
      return Vec2d(ctr.x() + R * std::cos(ang), ctr.y() - R * std::sin(ang));
    };
    for (int i = 0; i < n; ++i) {
      Vec2d e0 = at(i, r_out), e1 = at(i + 1, r_out), i0 = at(i, r_in), i1 = at(i + 1, r_in);
      // Orient so that the first edge is on the left of the segment's direction.
      const Vec2d c0 = (e0 + i0) / 2, c1 = (e1 + i1) / 2, dir = c1 - c0;
      const Vec2d toE = (e0 + e1) / 2 - (c0 + c1) / 2;
      // In plan coordinates (y down) "left of dir" is (dir.y, -dir.x).
      const bool e_left = toE.dot(Vec2d(dir.y(), -dir.x())) > 0;
      if (e_left)
        quads.push_back({e0, e1, i1, i0});
      else
        quads.push_back({i0, i1, e1, e0});
    }
    return quads;
  }
  Outline o = straightOutline(w);
  if (const Wall* n = findWall(home, w.wall_at_start); n && !n->arc_extent) {
    const Outline no = straightOutline(*n);
    if (n->wall_at_end == w.id) {
      miter(o.ls, o.ls, o.le, no.ls, no.le, w.thickness);
      miter(o.rs, o.rs, o.re, no.rs, no.re, w.thickness);
    } else if (n->wall_at_start == w.id) {
      miter(o.ls, o.ls, o.le, no.rs, no.re, w.thickness);
      miter(o.rs, o.rs, o.re, no.ls, no.le, w.thickness);
    }
  }
  if (const Wall* n = findWall(home, w.wall_at_end); n && !n->arc_extent) {
    const Outline no = straightOutline(*n);
    if (n->wall_at_start == w.id) {
      miter(o.le, o.ls, o.le, no.ls, no.le, w.thickness);
      miter(o.re, o.rs, o.re, no.rs, no.re, w.thickness);
    } else if (n->wall_at_end == w.id) {
      miter(o.le, o.ls, o.le, no.rs, no.re, w.thickness);
      miter(o.re, o.rs, o.re, no.ls, no.le, w.thickness);
    }
  }
  quads.push_back({o.ls, o.le, o.re, o.rs});
  return quads;
}

poly2d::Polygon pieceFootprint(const Piece& p, double extra_depth) {
  const double w = p.width_in_plan.value_or(p.width) / 2;
  const double d = (p.depth_in_plan.value_or(p.depth) + extra_depth) / 2;
  const double c = std::cos(p.angle), s = std::sin(p.angle);
  poly2d::Polygon out;
  for (const auto& [cx, cy] : {std::pair{-w, -d}, {w, -d}, {w, d}, {-w, d}}) {
    out.emplace_back(p.x + cx * c - cy * s, p.y + cx * s + cy * c);
  }
  return out;
}

namespace {

// Adds a planar quad oriented so its normal points away from `inside` (a point in the solid).
void addOutwardQuad(Mesh& m, const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, const Vec3f& inside, Rgb8 color) {
  const Vec3f n = (b - a).cross(c - a) + (c - a).cross(d - a);
  if (n.norm() < 1e-10f) return;  // degenerate (mitre zone, zero-height sliver)
  if (n.dot((a + b + c + d) / 4.f - inside) >= 0.f)
    m.addQuad(a, b, c, d, color, 0);
  else
    m.addQuad(a, d, c, b, color, 0);
}

}  // namespace

Mesh buildWallMesh(const Home& home, const Wall& w, const std::vector<Opening>& openings) {
  Mesh mesh;
  const WallSpan span = wallSpan(home, w);
  const Rgb8 white{255, 255, 255};
  const Rgb8 left_col = w.left_color ? colorFromArgb(*w.left_color) : white;
  const Rgb8 right_col = w.right_color ? colorFromArgb(*w.right_color) : white;
  const Rgb8 top_col = w.top_color ? colorFromArgb(*w.top_color) : white;
  const auto quads = wallQuads(home, w);
  const double wall_angle = std::atan2(w.y_end - w.y_start, w.x_end - w.x_start);
  const double total_len = std::hypot(w.x_end - w.x_start, w.y_end - w.y_start);
  for (std::size_t qi = 0; qi < quads.size(); ++qi) {
    const auto& q = quads[qi];
    const Vec2d ls = q[0], le = q[1], re = q[2], rs = q[3];
    const Vec2d a = (ls + rs) / 2, b = (le + re) / 2;
    Vec2d e = b - a;
    if (e.norm() < 1e-9) continue;
    e.normalize();
    auto U = [&](const Vec2d& p) { return (p - a).dot(e); };
    const double uls = U(ls), ule = U(le), urs = U(rs), ure = U(re);
    const double umin = std::min(uls, urs), umax = std::max(ule, ure);
    // Top height along the wall (straight walls slope with heightAtEnd; round walls by step).
    const double seg_len = (b - a).norm();
    auto topAt = [&](double u) {
      double frac;
      if (quads.size() == 1)
        frac = total_len > 0 ? std::clamp(u / total_len, 0.0, 1.0) : 0.0;
      else
        frac = (qi + std::clamp(u / seg_len, 0.0, 1.0)) / quads.size();
      return span.top_start + (span.top_end - span.top_start) * frac;
    };
    auto edgeAt = [](const Vec2d& s, const Vec2d& t, double us, double ut, double u) {
      if (std::abs(ut - us) < 1e-12) return s;
      return Vec2d(s + std::clamp((u - us) / (ut - us), 0.0, 1.0) * (t - s));
    };
    const poly2d::Polygon quad_poly{ls, le, re, rs};
    struct Rect {
      double u0, u1, z0, z1;
    };
    std::vector<Rect> holes;
    std::vector<double> ub{umin, umax, uls, ule, urs, ure};
    const double top_max = std::max(span.top_start, span.top_end);
    std::vector<double> zb{span.bottom, top_max};
    for (const auto& op : openings) {
      if (op.top <= span.bottom || op.bottom >= top_max) continue;
      // §4.2: a piece parallel to the wall (1°; round walls 10° of the local tangent) that cuts
      // on both sides is widened to depth + 4·thickness so it cuts through.
      const double seg_angle = std::atan2(e.y(), e.x());
      const double diff = std::remainder((quads.size() == 1 ? wall_angle : seg_angle) - op.piece->angle, std::numbers::pi);
      const double tol = degToRad(quads.size() == 1 ? 1.0 : 10.0);
      const bool widen = std::abs(diff) <= tol && op.piece->wall_cut_out_on_both_sides;
      const poly2d::Polygon fp = pieceFootprint(*op.piece, widen ? 4 * w.thickness : 0.0);
      const poly2d::Polygon inter = poly2d::clipConvex(fp, quad_poly);
      if (inter.size() < 3 || std::abs(poly2d::signedArea(inter)) < 1e-6) continue;
      double u0 = 1e30, u1 = -1e30;
      for (const auto& p : inter) {
        u0 = std::min(u0, U(p));
        u1 = std::max(u1, U(p));
      }
      u0 = std::max(u0, umin);
      u1 = std::min(u1, umax);
      if (u1 - u0 < 1e-6) continue;
      const double z0 = std::max(span.bottom, op.bottom), z1 = std::min(top_max, op.top);
      holes.push_back({u0, u1, z0, z1});
      ub.push_back(u0);
      ub.push_back(u1);
      zb.push_back(z0);
      zb.push_back(z1);
    }
    auto uniq = [](std::vector<double>& v, double lo, double hi) {
      for (auto& x : v) x = std::clamp(x, lo, hi);
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end(), [](double x, double y) { return std::abs(x - y) < 1e-7; }), v.end());
    };
    uniq(ub, umin, umax);
    uniq(zb, span.bottom, top_max);
    const int nu = static_cast<int>(ub.size()) - 1, nz = static_cast<int>(zb.size()) - 1;
    if (nu < 1 || nz < 1) continue;
    std::vector<char> solid(static_cast<std::size_t>(nu) * nz, 0);
    auto S = [&](int i, int j) -> bool {
      return i >= 0 && i < nu && j >= 0 && j < nz && solid[static_cast<std::size_t>(j) * nu + i];
    };
    for (int i = 0; i < nu; ++i) {
      const double uc = (ub[i] + ub[i + 1]) / 2;
      for (int j = 0; j < nz; ++j) {
        const double zc = (zb[j] + zb[j + 1]) / 2;
        bool keep = zb[j] < std::max(topAt(ub[i]), topAt(ub[i + 1])) - 1e-7;
        for (const auto& h : holes) {
          if (uc > h.u0 && uc < h.u1 && zc > h.z0 && zc < h.z1) keep = false;
        }
        solid[static_cast<std::size_t>(j) * nu + i] = keep;
      }
    }
    for (int i = 0; i < nu; ++i) {
      const double u0 = ub[i], u1 = ub[i + 1];
      const Vec2d L0 = edgeAt(ls, le, uls, ule, u0), L1 = edgeAt(ls, le, uls, ule, u1);
      const Vec2d R0 = edgeAt(rs, re, urs, ure, u0), R1 = edgeAt(rs, re, urs, ure, u1);
      const double t0 = topAt(u0), t1 = topAt(u1);
      for (int j = 0; j < nz; ++j) {
        if (!S(i, j)) continue;
        const double zlo = zb[j];
        const bool last = !S(i, j + 1);
        // The top of the last solid cell follows the (possibly sloping) wall top.
        const double h0 = last ? std::max(zlo, std::min(zb[j + 1], t0)) : zb[j + 1];
        const double h1 = last ? std::max(zlo, std::min(zb[j + 1], t1)) : zb[j + 1];
        const Vec3f l0b = planToWorld(L0.x(), L0.y(), zlo), l1b = planToWorld(L1.x(), L1.y(), zlo);
        const Vec3f r0b = planToWorld(R0.x(), R0.y(), zlo), r1b = planToWorld(R1.x(), R1.y(), zlo);
        const Vec3f l0t = planToWorld(L0.x(), L0.y(), h0), l1t = planToWorld(L1.x(), L1.y(), h1);
        const Vec3f r0t = planToWorld(R0.x(), R0.y(), h0), r1t = planToWorld(R1.x(), R1.y(), h1);
        const Vec3f inside = (l0b + l1b + r0b + r1b + l0t + l1t + r0t + r1t) / 8.f;
        addOutwardQuad(mesh, l0b, l1b, l1t, l0t, inside, left_col);
        addOutwardQuad(mesh, r0b, r1b, r1t, r0t, inside, right_col);
        if (!S(i - 1, j)) addOutwardQuad(mesh, l0b, r0b, r0t, l0t, inside, left_col);
        if (!S(i + 1, j)) addOutwardQuad(mesh, l1b, r1b, r1t, l1t, inside, left_col);
        if (!S(i, j - 1)) {
          addOutwardQuad(mesh, l0b, l1b, r1b, r0b, inside, j == 0 ? top_col : left_col);
        }
        if (last) {
          const bool wall_top = j + 1 == nz || zb[j + 1] >= std::min(t0, t1) - 1e-7;
          addOutwardQuad(mesh, l0t, l1t, r1t, r0t, inside, wall_top ? top_col : left_col);
        }
      }
    }
  }
  return mesh;
}

}  // namespace occamview::sh3d
