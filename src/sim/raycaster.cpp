#include "occamview/sim/raycaster.h"

#include <embree3/rtcore.h>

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
  std::vector<Vec3f> normals;  // per-triangle unit normals (front = counter-clockwise side)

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
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         mesh.numVertices() + 1));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
      std::max<std::size_t>(mesh.numTriangles(), 1)));
  impl_->check("buffer allocation");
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
    const Vec3f n = (mesh.positions_W[t[1]] - mesh.positions_W[t[0]])
                        .cross(mesh.positions_W[t[2]] - mesh.positions_W[t[0]]);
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

void Raycaster::intersect8(const Vec3f* o, const Vec3f* d, const bool* valid,
                           RayHit* hits) const {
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
