#pragma once
// Ray casting against a triangle mesh. Embree 3 is hidden behind a pImpl: no Embree header leaks
// into users' builds. Embree's error callback is installed when the device is created; an Embree
// error becomes an occamview::Error.

#include <cstdint>
#include <limits>
#include <memory>

#include "occamview/scene/mesh.h"

namespace occamview {

/// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection §5.1.5).
Vec3d closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c);

/// Result of one ray. If nothing was hit, t = +inf and triangle = -1.
struct RayHit {
  float t = std::numeric_limits<float>::infinity();  ///< distance in units of |direction|
  std::int32_t triangle = -1;                        ///< index into Mesh::triangles
  Vec3f normal_W = Vec3f::Zero();                    ///< unit geometric normal (front side)
  float u = 0.f, v = 0.f;                            ///< barycentrics of vertices 1 and 2
  bool hit() const { return triangle >= 0; }
};

/// Thread-safe for concurrent queries after construction. The mesh is copied into Embree buffers.
class Raycaster {
 public:
  explicit Raycaster(const Mesh& mesh);
  ~Raycaster();
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;

  /// Closest hit along origin + t * direction for t in [t_near, t_far].
  RayHit intersect(const Vec3f& origin_W, const Vec3f& direction_W, float t_near = 0.f,
                   float t_far = std::numeric_limits<float>::infinity()) const;
  /// True if anything is hit in [t_near, t_far].
  bool occluded(const Vec3f& origin_W, const Vec3f& direction_W, float t_near, float t_far) const;
  /// Distance from p to the nearest point of the mesh surface (exact point–triangle distance
  /// through Embree's BVH), searched within max_distance; +inf when nothing is that close.
  float surfaceDistance(const Vec3f& p_W, float max_distance = std::numeric_limits<float>::infinity()) const;
  /// 8 coherent rays at once (AVX2 packet). valid[i] = false lanes are ignored.
  void intersect8(const Vec3f* origins_W, const Vec3f* directions_W, const bool* valid, RayHit* hits) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace occamview
