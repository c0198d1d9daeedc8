// Wall solids of Sweet Home 3D homes: outlines, mitres, round walls and openings
// (docs/scenes.md).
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

namespace {

// One convex piece of a wall's plan outline (left start, left end, right end, right start) with
// u, the coordinate along its centre line from the middle of its start edge.
struct WallPiece {
  Vec2d ls, le, re, rs;
  Vec2d a, e;  // start of the centre line and its unit direction
  double uls = 0, ule = 0, urs = 0, ure = 0, umin = 0, umax = 0;
  double U(const Vec2d& p) const { return (p - a).dot(e); }
};

// The wall's top height at u: straight walls slope with heightAtEnd; round walls by arc step.
struct WallTop {
  const WallSpan& span;
  double total_len, seg_len;
  std::size_t piece, pieces;
  double at(double u) const {
    double frac;
    if (pieces == 1)
      frac = total_len > 0 ? std::clamp(u / total_len, 0.0, 1.0) : 0.0;
    else
      frac = (piece + std::clamp(u / seg_len, 0.0, 1.0)) / pieces;
    return span.top_start + (span.top_end - span.top_start) * frac;
  }
};

struct Rect {
  double u0, u1, z0, z1;
};

// The wall's solid as a grid of cells: u and z boundaries from the piece's corners and every
// opening's hole, each cell solid unless it lies in a hole or above the wall top.
struct WallCells {
  std::vector<double> ub, zb;
  std::vector<char> solid;
  int nu = 0, nz = 0;
  bool S(int i, int j) const { return i >= 0 && i < nu && j >= 0 && j < nz && solid[static_cast<std::size_t>(j) * nu + i]; }
};

// The holes the openings cut in one piece (§4.2), in (u, z); their bounds are added to ub and zb.
std::vector<Rect> openingHoles(const WallPiece& pc, const Wall& w, const std::vector<Opening>& openings, const WallSpan& span,
                               double wall_angle, bool straight, std::vector<double>& ub, std::vector<double>& zb) {
  std::vector<Rect> holes;
  const double top_max = std::max(span.top_start, span.top_end);
  const poly2d::Polygon quad_poly{pc.ls, pc.le, pc.re, pc.rs};
  for (const auto& op : openings) {
    if (op.top <= span.bottom || op.bottom >= top_max) continue;
    // §4.2: a piece parallel to the wall (1°; round walls 10° of the local tangent) that cuts
    // on both sides is widened to depth + 4·thickness so it cuts through.
    const double seg_angle = std::atan2(pc.e.y(), pc.e.x());
    const double diff = std::remainder((straight ? wall_angle : seg_angle) - op.piece->angle, std::numbers::pi);
    const double tol = degToRad(straight ? 1.0 : 10.0);
    const bool widen = std::abs(diff) <= tol && op.piece->wall_cut_out_on_both_sides;
    const poly2d::Polygon fp = pieceFootprint(*op.piece, widen ? 4 * w.thickness : 0.0);
    const poly2d::Polygon inter = poly2d::clipConvex(fp, quad_poly);
    if (inter.size() < 3 || std::abs(poly2d::signedArea(inter)) < 1e-6) continue;
    double u0 = 1e30, u1 = -1e30;
    for (const auto& p : inter) {
      u0 = std::min(u0, pc.U(p));
      u1 = std::max(u1, pc.U(p));
    }
    u0 = std::max(u0, pc.umin);
    u1 = std::min(u1, pc.umax);
    if (u1 - u0 < 1e-6) continue;
    const double z0 = std::max(span.bottom, op.bottom), z1 = std::min(top_max, op.top);
    holes.push_back({u0, u1, z0, z1});
    ub.push_back(u0);
    ub.push_back(u1);
    zb.push_back(z0);
    zb.push_back(z1);
  }
  return holes;
}

WallCells wallCells(const WallPiece& pc, const Wall& w, const std::vector<Opening>& openings, const WallSpan& span,
                    const WallTop& top, double wall_angle) {
  WallCells c;
  c.ub = {pc.umin, pc.umax, pc.uls, pc.ule, pc.urs, pc.ure};
  const double top_max = std::max(span.top_start, span.top_end);
  c.zb = {span.bottom, top_max};
  const std::vector<Rect> holes = openingHoles(pc, w, openings, span, wall_angle, top.pieces == 1, c.ub, c.zb);
  auto uniq = [](std::vector<double>& v, double lo, double hi) {
    for (auto& x : v) x = std::clamp(x, lo, hi);
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end(), [](double x, double y) { return std::abs(x - y) < 1e-7; }), v.end());
  };
  uniq(c.ub, pc.umin, pc.umax);
  uniq(c.zb, span.bottom, top_max);
  c.nu = static_cast<int>(c.ub.size()) - 1, c.nz = static_cast<int>(c.zb.size()) - 1;
  if (c.nu < 1 || c.nz < 1) return c;
  c.solid.assign(static_cast<std::size_t>(c.nu) * c.nz, 0);
  for (int i = 0; i < c.nu; ++i) {
    const double uc = (c.ub[i] + c.ub[i + 1]) / 2;
    for (int j = 0; j < c.nz; ++j) {
      const double zc = (c.zb[j] + c.zb[j + 1]) / 2;
      bool keep = c.zb[j] < std::max(top.at(c.ub[i]), top.at(c.ub[i + 1])) - 1e-7;
      for (const auto& h : holes) {
        if (uc > h.u0 && uc < h.u1 && zc > h.z0 && zc < h.z1) keep = false;
      }
      c.solid[static_cast<std::size_t>(j) * c.nu + i] = keep;
    }
  }
  return c;
}

struct WallColours {
  Rgb8 left, right, top;
};

// The faces of the solid cells that border no solid cell: both sides, the ends, the underside of
// the lowest and the top of the highest, which follows the (possibly sloping) wall top.
void addCellFaces(Mesh& mesh, const WallPiece& pc, const WallCells& c, const WallTop& top, const WallColours& col) {
  auto edgeAt = [](const Vec2d& s, const Vec2d& t, double us, double ut, double u) {
    if (std::abs(ut - us) < 1e-12) return s;
    return Vec2d(s + std::clamp((u - us) / (ut - us), 0.0, 1.0) * (t - s));
  };
  for (int i = 0; i < c.nu; ++i) {
    const double u0 = c.ub[i], u1 = c.ub[i + 1];
    const Vec2d L0 = edgeAt(pc.ls, pc.le, pc.uls, pc.ule, u0), L1 = edgeAt(pc.ls, pc.le, pc.uls, pc.ule, u1);
    const Vec2d R0 = edgeAt(pc.rs, pc.re, pc.urs, pc.ure, u0), R1 = edgeAt(pc.rs, pc.re, pc.urs, pc.ure, u1);
    const double t0 = top.at(u0), t1 = top.at(u1);
    for (int j = 0; j < c.nz; ++j) {
      if (!c.S(i, j)) continue;
      const double zlo = c.zb[j];
      const bool last = !c.S(i, j + 1);
      const double h0 = last ? std::max(zlo, std::min(c.zb[j + 1], t0)) : c.zb[j + 1];
      const double h1 = last ? std::max(zlo, std::min(c.zb[j + 1], t1)) : c.zb[j + 1];
      const Vec3f l0b = planToWorld(L0.x(), L0.y(), zlo), l1b = planToWorld(L1.x(), L1.y(), zlo);
      const Vec3f r0b = planToWorld(R0.x(), R0.y(), zlo), r1b = planToWorld(R1.x(), R1.y(), zlo);
      const Vec3f l0t = planToWorld(L0.x(), L0.y(), h0), l1t = planToWorld(L1.x(), L1.y(), h1);
      const Vec3f r0t = planToWorld(R0.x(), R0.y(), h0), r1t = planToWorld(R1.x(), R1.y(), h1);
      const Vec3f inside = (l0b + l1b + r0b + r1b + l0t + l1t + r0t + r1t) / 8.f;
      addOutwardQuad(mesh, l0b, l1b, l1t, l0t, inside, col.left);
      addOutwardQuad(mesh, r0b, r1b, r1t, r0t, inside, col.right);
      if (!c.S(i - 1, j)) addOutwardQuad(mesh, l0b, r0b, r0t, l0t, inside, col.left);
      if (!c.S(i + 1, j)) addOutwardQuad(mesh, l1b, r1b, r1t, l1t, inside, col.left);
      if (!c.S(i, j - 1)) {
        addOutwardQuad(mesh, l0b, l1b, r1b, r0b, inside, j == 0 ? col.top : col.left);
      }
      if (last) {
        const bool wall_top = j + 1 == c.nz || c.zb[j + 1] >= std::min(t0, t1) - 1e-7;
        addOutwardQuad(mesh, l0t, l1t, r1t, r0t, inside, wall_top ? col.top : col.left);
      }
    }
  }
}

}  // namespace

Mesh buildWallMesh(const Home& home, const Wall& w, const std::vector<Opening>& openings) {
  Mesh mesh;
  const WallSpan span = wallSpan(home, w);
  const Rgb8 white{255, 255, 255};
  const WallColours col{w.left_color ? colorFromArgb(*w.left_color) : white,
                        w.right_color ? colorFromArgb(*w.right_color) : white, w.top_color ? colorFromArgb(*w.top_color) : white};
  const auto quads = wallQuads(home, w);
  const double wall_angle = std::atan2(w.y_end - w.y_start, w.x_end - w.x_start);
  const double total_len = std::hypot(w.x_end - w.x_start, w.y_end - w.y_start);
  for (std::size_t qi = 0; qi < quads.size(); ++qi) {
    WallPiece pc;
    pc.ls = quads[qi][0], pc.le = quads[qi][1], pc.re = quads[qi][2], pc.rs = quads[qi][3];
    pc.a = (pc.ls + pc.rs) / 2;
    const Vec2d b = (pc.le + pc.re) / 2;
    pc.e = b - pc.a;
    if (pc.e.norm() < 1e-9) continue;
    pc.e.normalize();
    pc.uls = pc.U(pc.ls), pc.ule = pc.U(pc.le), pc.urs = pc.U(pc.rs), pc.ure = pc.U(pc.re);
    pc.umin = std::min(pc.uls, pc.urs), pc.umax = std::max(pc.ule, pc.ure);
    const WallTop top{span, total_len, (b - pc.a).norm(), qi, quads.size()};
    const WallCells cells = wallCells(pc, w, openings, span, top, wall_angle);
    if (cells.nu < 1 || cells.nz < 1) continue;
    addCellFaces(mesh, pc, cells, top, col);
  }
  return mesh;
}

}  // namespace occamview::sh3d
