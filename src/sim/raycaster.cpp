#include "occamview/sim/raycaster.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>

#include "occamview/core/error.h"

namespace occamview {

namespace {
void embreeError(void* user, RTCError code, const char* str) {
  auto* last = static_cast<std::string*>(user);
  *last = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (str ? str : "");
}
}  // namespace

struct Raycaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string last_error;
  std::vector<Vec3f> normals;         // per-triangle unit normals (front = counter-clockwise side)
  const float* vertices = nullptr;    // Embree's vertex buffer (the scene keeps it alive)
  const unsigned* indices = nullptr;  // Embree's index buffer

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  void check(const char* what) const {
    if (!last_error.empty()) throw Error(std::string("Raycaster ") + what + ": " + last_error);
  }
};

Raycaster::Raycaster(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  mesh.validate("Raycaster mesh");
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) throw Error("Raycaster: cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, embreeError, &impl_->last_error);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.numVertices() + 1));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), std::max<std::size_t>(mesh.numTriangles(), 1)));
  impl_->check("buffer allocation");
  impl_->vertices = vb;
  impl_->indices = ib;
  for (std::size_t i = 0; i < mesh.numVertices(); ++i) {
    vb[3 * i] = mesh.positions_W[i].x();
    vb[3 * i + 1] = mesh.positions_W[i].y();
    vb[3 * i + 2] = mesh.positions_W[i].z();
  }
  impl_->normals.resize(mesh.numTriangles());
  for (std::size_t f = 0; f < mesh.numTriangles(); ++f) {
    const auto& t = mesh.triangles[f];
    ib[3 * f] = t[0];
    ib[3 * f + 1] = t[1];
    ib[3 * f + 2] = t[2];
    const Vec3f n = (mesh.positions_W[t[1]] - mesh.positions_W[t[0]]).cross(mesh.positions_W[t[2]] - mesh.positions_W[t[0]]);
    impl_->normals[f] = n.norm() > 0.f ? Vec3f(n.normalized()) : Vec3f::UnitZ();
  }
  if (mesh.numTriangles() == 0) {
    rtcReleaseGeometry(geom);
  } else {
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  impl_->check("scene build");
}

Raycaster::~Raycaster() = default;

RayHit Raycaster::intersect(const Vec3f& o, const Vec3f& d, float t_near, float t_far) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = t_near;
  rh.ray.tfar = t_far;
  rh.ray.mask = 0xffffffffu;
  rh.ray.time = 0.f;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  RayHit out;
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    out.t = rh.ray.tfar;
    out.triangle = static_cast<std::int32_t>(rh.hit.primID);
    out.normal_W = impl_->normals[rh.hit.primID];
    out.u = rh.hit.u;
    out.v = rh.hit.v;
  }
  return out;
}

bool Raycaster::occluded(const Vec3f& o, const Vec3f& d, float t_near, float t_far) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = o.x();
  r.org_y = o.y();
  r.org_z = o.z();
  r.dir_x = d.x();
  r.dir_y = d.y();
  r.dir_z = d.z();
  r.tnear = t_near;
  r.tfar = t_far;
  r.mask = 0xffffffffu;
  r.time = 0.f;
  r.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar < 0.f;  // Embree sets tfar = -inf on a hit
}

Vec3d closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;  // vertex region a
  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;  // vertex region b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));  // edge ab
  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;  // vertex region c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));  // edge bc
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return a;  // degenerate triangle: any vertex (its edges were tested)
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;  // inside the face
}

namespace {
struct PointQueryState {
  const float* vertices;
  const unsigned* indices;
  Vec3d p;
  double best2;  // squared distance of the best triangle so far (starts at max_distance²)
  bool found;
};
bool closestTriangle(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<PointQueryState*>(args->userPtr);
  const unsigned* t = s->indices + 3 * static_cast<std::size_t>(args->primID);
  auto vert = [&](unsigned i) { return Vec3d(s->vertices[3 * i], s->vertices[3 * i + 1], s->vertices[3 * i + 2]); };
  const Vec3d q = closestPointOnTriangle(s->p, vert(t[0]), vert(t[1]), vert(t[2]));
  const double d2 = (q - s->p).squaredNorm();
  if (d2 <= s->best2) {
    s->best2 = d2;
    s->found = true;
    args->query->radius = static_cast<float>(std::sqrt(d2));  // shrink the search
    return true;
  }
  return false;
}
}  // namespace

float Raycaster::surfaceDistance(const Vec3f& p, float max_distance) const {
  if (!impl_->indices || impl_->normals.empty()) return std::numeric_limits<float>::infinity();
  RTCPointQuery q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  q.time = 0.f;
  q.radius = max_distance;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  const double r = max_distance;
  PointQueryState s{impl_->vertices, impl_->indices, p.cast<double>(),
                    std::isfinite(r) ? r * r : std::numeric_limits<double>::infinity(), false};
  rtcPointQuery(impl_->scene, &q, &ctx, closestTriangle, &s);
  return s.found ? static_cast<float>(std::sqrt(s.best2)) : std::numeric_limits<float>::infinity();
}

void Raycaster::intersect8(const Vec3f* o, const Vec3f* d, const bool* valid, RayHit* hits) const {
  alignas(32) int mask[8];
  alignas(32) RTCRayHit8 rh;
  for (int i = 0; i < 8; ++i) {
    mask[i] = valid[i] ? -1 : 0;
    rh.ray.org_x[i] = o[i].x();
    rh.ray.org_y[i] = o[i].y();
    rh.ray.org_z[i] = o[i].z();
    rh.ray.dir_x[i] = d[i].x();
    rh.ray.dir_y[i] = d[i].y();
    rh.ray.dir_z[i] = d[i].z();
    rh.ray.tnear[i] = 0.f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.mask[i] = 0xffffffffu;
    rh.ray.time[i] = 0.f;
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect8(mask, impl_->scene, &ctx, &rh);
  for (int i = 0; i < 8; ++i) {
    hits[i] = RayHit{};
    if (valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) {
      hits[i].t = rh.ray.tfar[i];
      hits[i].triangle = static_cast<std::int32_t>(rh.hit.primID[i]);
      hits[i].normal_W = impl_->normals[rh.hit.primID[i]];
      hits[i].u = rh.hit.u[i];
      hits[i].v = rh.hit.v[i];
    }
  }
}

}  // namespace occamview
