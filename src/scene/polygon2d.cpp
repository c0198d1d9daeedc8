#include "occamview/scene/polygon2d.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace occamview::poly2d {

double signedArea(const Polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2d& u = p[i];
    const Vec2d& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return a / 2.0;
}

bool contains(const Polygon& p, const Vec2d& q) {
  bool inside = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const Vec2d& a = p[i];
    const Vec2d& b = p[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

std::optional<Vec2d> lineIntersection(const Vec2d& a0, const Vec2d& a1, const Vec2d& b0, const Vec2d& b1) {
  const Vec2d r = a1 - a0, s = b1 - b0;
  const double den = r.x() * s.y() - r.y() * s.x();
  if (std::abs(den) < 1e-9 * r.norm() * s.norm() || std::abs(den) < 1e-12) return std::nullopt;
  const Vec2d d = b0 - a0;
  const double t = (d.x() * s.y() - d.y() * s.x()) / den;
  return a0 + t * r;
}

Polygon cleaned(const Polygon& p, double eps) {
  Polygon out;
  for (const auto& q : p) {
    if (out.empty() || (q - out.back()).norm() > eps) out.push_back(q);
  }
  while (out.size() > 1 && (out.front() - out.back()).norm() <= eps) out.pop_back();
  return out;
}

namespace {
double cross(const Vec2d& o, const Vec2d& a, const Vec2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
bool inTriangle(const Vec2d& q, const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  const double d1 = cross(a, b, q), d2 = cross(b, c, q), d3 = cross(c, a, q);
  return d1 >= -1e-12 && d2 >= -1e-12 && d3 >= -1e-12;
}
}  // namespace

std::vector<std::array<std::uint32_t, 3>> triangulate(const Polygon& p) {
  std::vector<std::array<std::uint32_t, 3>> tris;
  const std::size_t n = p.size();
  if (n < 3) return tris;
  std::vector<std::uint32_t> idx(n);
  const bool ccw = signedArea(p) > 0.0;
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(ccw ? i : n - 1 - i);
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 4 * n * n) {
    bool clipped = false;
    const std::size_t m = idx.size();
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint32_t ia = idx[(i + m - 1) % m], ib = idx[i], ic = idx[(i + 1) % m];
      const Vec2d &a = p[ia], &b = p[ib], &c = p[ic];
      const double cr = cross(a, b, c);
      if (cr <= 1e-12) {
        if (std::abs(cr) <= 1e-12) {  // collinear or duplicate vertex: drop it without a triangle
          idx.erase(idx.begin() + static_cast<long>(i));
          clipped = true;
          break;
        }
        continue;  // reflex
      }
      bool ear = true;
      for (std::size_t k = 0; k < m && ear; ++k) {
        const std::uint32_t iq = idx[k];
        if (iq == ia || iq == ib || iq == ic) continue;
        if ((p[iq] - a).norm() < 1e-12 || (p[iq] - b).norm() < 1e-12 || (p[iq] - c).norm() < 1e-12) {
          continue;
        }
        if (inTriangle(p[iq], a, b, c)) ear = false;
      }
      if (ear) {
        tris.push_back({ia, ib, ic});
        idx.erase(idx.begin() + static_cast<long>(i));
        clipped = true;
        break;
      }
    }
    if (!clipped) {
      // Not simple (self-touching): fall back to a fan over what is left.
      for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
        if (cross(p[idx[0]], p[idx[k]], p[idx[k + 1]]) > 1e-12) {
          tris.push_back({idx[0], idx[k], idx[k + 1]});
        }
      }
      return tris;
    }
    ++guard;
  }
  if (idx.size() == 3 && cross(p[idx[0]], p[idx[1]], p[idx[2]]) > 1e-12) {
    tris.push_back({idx[0], idx[1], idx[2]});
  }
  return tris;
}

Polygon clipConvex(const Polygon& subject, const Polygon& clip_in) {
  Polygon clip = clip_in;
  if (signedArea(clip) < 0) clip = Polygon(clip.rbegin(), clip.rend());
  Polygon out = subject;
  for (std::size_t i = 0; i < clip.size() && !out.empty(); ++i) {
    const Vec2d& a = clip[i];
    const Vec2d& b = clip[(i + 1) % clip.size()];
    Polygon in = out;
    out.clear();
    for (std::size_t k = 0; k < in.size(); ++k) {
      const Vec2d& p = in[k];
      const Vec2d& q = in[(k + 1) % in.size()];
      const double cp = cross(a, b, p), cq = cross(a, b, q);
      if (cp >= 0) out.push_back(p);
      if ((cp >= 0) != (cq >= 0)) {
        const double t = cp / (cp - cq);
        out.push_back(p + t * (q - p));
      }
    }
  }
  return out;
}

Polygon clipHalfPlane(const Polygon& in, const Vec2d& a, const Vec2d& b) {
  Polygon out;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const Vec2d& p = in[k];
    const Vec2d& q = in[(k + 1) % in.size()];
    const double cp = cross(a, b, p), cq = cross(a, b, q);
    if (cp >= 0) out.push_back(p);
    if ((cp >= 0) != (cq >= 0)) out.push_back(p + cp / (cp - cq) * (q - p));
  }
  return out;
}

std::vector<Polygon> subtractConvex(const Polygon& subject, const Polygon& hole_in, double eps) {
  Polygon hole = hole_in;
  if (signedArea(hole) < 0) hole = Polygon(hole.rbegin(), hole.rend());
  std::vector<Polygon> out;
  Polygon rest = subject;
  for (std::size_t i = 0; i < hole.size() && rest.size() >= 3; ++i) {
    const Vec2d& a = hole[i];
    const Vec2d& b = hole[(i + 1) % hole.size()];
    Polygon outside = cleaned(clipHalfPlane(rest, b, a), 1e-12);
    if (outside.size() >= 3 && std::abs(signedArea(outside)) > eps) out.push_back(std::move(outside));
    rest = cleaned(clipHalfPlane(rest, a, b), 1e-12);
  }
  // Nothing of the subject inside the hole: it stays whole rather than in pieces.
  if (rest.size() < 3 || std::abs(signedArea(rest)) <= eps) return {subject};
  return out;
}

std::vector<Polygon> subtract(const std::vector<Polygon>& pieces, const Polygon& hole, std::vector<std::size_t>* source,
                              double eps) {
  std::vector<Polygon> cur = pieces;
  std::vector<std::size_t> src = source ? *source : std::vector<std::size_t>(pieces.size(), 0);
  for (const auto& t : triangulate(hole)) {
    const Polygon tri{hole[t[0]], hole[t[1]], hole[t[2]]};
    std::vector<Polygon> next;
    std::vector<std::size_t> next_src;
    for (std::size_t i = 0; i < cur.size(); ++i) {
      for (auto& p : subtractConvex(cur[i], tri, eps)) {
        next.push_back(std::move(p));
        next_src.push_back(src[i]);
      }
    }
    cur = std::move(next);
    src = std::move(next_src);
  }
  if (source) *source = std::move(src);
  return cur;
}

std::optional<Polygon> parseSvgPolyline(const std::string& path) {
  Polygon out;
  Vec2d cur(0, 0), start(0, 0);
  std::size_t i = 0;
  auto skip = [&] {
    while (i < path.size() && (path[i] == ' ' || path[i] == ',' || path[i] == '\t' || path[i] == '\n')) ++i;
  };
  auto number = [&](double& v) -> bool {
    skip();
    const char* b = path.c_str() + i;
    char* e = nullptr;
    v = std::strtod(b, &e);
    if (e == b || !std::isfinite(v)) return false;
    i += static_cast<std::size_t>(e - b);
    return true;
  };
  char cmd = 0;
  while (true) {
    skip();
    if (i >= path.size()) break;
    if (std::isalpha(static_cast<unsigned char>(path[i])))
      cmd = path[i++];
    else if (cmd == 0)
      return std::nullopt;
    const bool rel = std::islower(static_cast<unsigned char>(cmd));
    double x = 0, y = 0;
    switch (std::tolower(static_cast<unsigned char>(cmd))) {
      case 'm':
      case 'l':
        if (!number(x) || !number(y)) return std::nullopt;
        cur = rel ? cur + Vec2d(x, y) : Vec2d(x, y);
        if (std::tolower(static_cast<unsigned char>(cmd)) == 'm') {
          if (!out.empty()) return std::nullopt;  // one closed outline only
          start = cur;
          cmd = rel ? 'l' : 'L';  // further pairs after M are line-tos
        }
        out.push_back(cur);
        break;
      case 'h':
        if (!number(x)) return std::nullopt;
        cur.x() = rel ? cur.x() + x : x;
        out.push_back(cur);
        break;
      case 'v':
        if (!number(y)) return std::nullopt;
        cur.y() = rel ? cur.y() + y : y;
        out.push_back(cur);
        break;
      case 'z':
        cur = start;
        cmd = 0;
        skip();
        if (i < path.size()) return std::nullopt;
        break;
      default:
        return std::nullopt;
    }
  }
  out = cleaned(out, 1e-12);
  if (out.size() < 3) return std::nullopt;
  return out;
}

double segmentDistance(const Vec2d& q, const Vec2d& a, const Vec2d& b) {
  const Vec2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

}  // namespace occamview::poly2d
