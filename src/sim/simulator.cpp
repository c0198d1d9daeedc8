#include "occamview/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "occamview/core/error.h"
#include "occamview/core/threads.h"

namespace occamview {

Simulator::Simulator(const Scene& scene, SimulatorConfig config)
    : scene_(scene), config_(std::move(config)), raycaster_(std::make_unique<Raycaster>(scene.mesh)) {
  config_.camera.validate("simulator camera");
  if (config_.supersample < 1 || config_.supersample > 8) {
    throw ConfigError("sim.supersample: " + std::to_string(config_.supersample) + " is not in 1..8");
  }
}

Simulator::~Simulator() = default;

Frame Simulator::render(const Pose& T_W_C) const { return render(T_W_C, config_.camera); }

namespace {

// Shaded colour of one hit in 0..255, before rounding: the albedo (vertex colours interpolated,
// else the face colour) under an ambient term and a diffuse term, half from a head light and half
// from the key light.
struct Shader {
  const Mesh& mesh;
  const SimulatorConfig& config;
  Vec3f key;  // unit key-light direction

  Vec3f operator()(const RayHit& h, const Vec3f& dir) const {
    Vec3f albedo;
    if (!mesh.vertex_colors.empty()) {
      const auto& t = mesh.triangles[h.triangle];
      const float w0 = 1.f - h.u - h.v;
      albedo = Vec3f::Zero();
      const float w[3] = {w0, h.u, h.v};
      for (int j = 0; j < 3; ++j) {
        const auto& c = mesh.vertex_colors[t[j]];
        albedo += w[j] * Vec3f(c[0], c[1], c[2]);
      }
    } else {
      const auto& c = mesh.face_colors[h.triangle];
      albedo = Vec3f(c[0], c[1], c[2]);
    }
    const Vec3f view = -dir.normalized();
    const float head = std::abs(h.normal_W.dot(view));
    const float keyl = std::abs(h.normal_W.dot(key));
    return Vec3f(albedo * (config.ambient + config.diffuse * (0.5f * head + 0.5f * keyl)));
  }
};

// A packet of 8 rays through pixel centres: 4 columns x 2 rows from (u0, v0).
struct RayPacket {
  Vec3f origins[8], dirs[8];
  bool valid[8];
  int us[8], vs[8];

  RayPacket(const PinholeCamera& cam, const Mat3f& R, const Vec3f& o, int u0, int v0) {
    for (int k = 0; k < 8; ++k) {
      us[k] = u0 + (k & 3);
      vs[k] = v0 + (k >> 2);
      valid[k] = us[k] < cam.width && vs[k] < cam.height;
      origins[k] = o;
      dirs[k] = R * cam.rayDirection(static_cast<float>(us[k]), static_cast<float>(vs[k]));
    }
  }
};

// The colour integrated over each pixel of the packet: the mean of n × n samples on a fixed
// stratified grid (offsets (i + 1/2) / n − 1/2 of a pixel), a box filter. Misses add black, like
// the centre.
void supersampleColour(const Raycaster& rc, const Shader& shade, const PinholeCamera& cam, const Mat3f& R, const RayPacket& p,
                       int n, float max_depth_m, ImageRgb8& rgb) {
  const float inv_samples = 1.f / static_cast<float>(n * n);
  Vec3f sum[8];
  for (auto& s : sum) s = Vec3f::Zero();
  for (int sy = 0; sy < n; ++sy) {
    for (int sx = 0; sx < n; ++sx) {
      const float du = (static_cast<float>(sx) + 0.5f) / static_cast<float>(n) - 0.5f;
      const float dv = (static_cast<float>(sy) + 0.5f) / static_cast<float>(n) - 0.5f;
      Vec3f sdirs[8];
      for (int k = 0; k < 8; ++k)
        sdirs[k] = R * cam.rayDirection(static_cast<float>(p.us[k]) + du, static_cast<float>(p.vs[k]) + dv);
      RayHit sh[8];
      rc.intersect8(p.origins, sdirs, p.valid, sh);
      for (int k = 0; k < 8; ++k) {
        if (!p.valid[k] || !sh[k].hit() || sh[k].t > max_depth_m) continue;
        sum[k] += shade(sh[k], sdirs[k]).cwiseMax(0.f).cwiseMin(255.f);
      }
    }
  }
  for (int k = 0; k < 8; ++k) {
    if (!p.valid[k]) continue;
    for (int ch = 0; ch < 3; ++ch)
      rgb.at(p.us[k], p.vs[k], ch) = static_cast<std::uint8_t>(std::clamp(sum[k][ch] * inv_samples + 0.5f, 0.f, 255.f));
  }
}

}  // namespace

Frame Simulator::render(const Pose& T_W_C, const PinholeCamera& cam) const {
  cam.validate("simulator camera");
  Frame f;
  f.camera = cam;
  f.T_W_C = T_W_C;
  f.rgb = ImageRgb8(cam.width, cam.height, 3);
  f.depth = DepthImage(cam.width, cam.height, 1, 0.f);
  f.instance = InstanceImage(cam.width, cam.height, 1, -1);
  const Mat3f R = T_W_C.linear();
  const Vec3f o = T_W_C.translation();
  const Mesh& mesh = scene_.mesh;
  const Shader shade{mesh, config_, config_.key_light_dir_W.normalized()};
  const int n = config_.supersample;
  const int tiles_x = (cam.width + 3) / 4, tiles_y = (cam.height + 1) / 2;
  const int n_tiles = tiles_x * tiles_y;
  const int threads = resolveThreads(config_.num_threads);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (int tile = 0; tile < n_tiles; ++tile) {
    const RayPacket p(cam, R, o, (tile % tiles_x) * 4, (tile / tiles_x) * 2);
    // The pixel centre: depth and instance (a depth sensor does not average across edges), and
    // the colour when n = 1.
    RayHit hits[8];
    raycaster_->intersect8(p.origins, p.dirs, p.valid, hits);
    for (int k = 0; k < 8; ++k) {
      if (!p.valid[k] || !hits[k].hit()) continue;
      const RayHit& h = hits[k];
      if (h.t > config_.max_depth_m) continue;
      const int u = p.us[k], v = p.vs[k];
      f.depth.at(u, v) = h.t;  // direction has unit camera-z, so t is z-depth
      f.instance.at(u, v) = mesh.face_instance[h.triangle];
      if (n == 1) {
        const Vec3f c = shade(h, p.dirs[k]);
        for (int ch = 0; ch < 3; ++ch) f.rgb.at(u, v, ch) = static_cast<std::uint8_t>(std::clamp(c[ch] + 0.5f, 0.f, 255.f));
      }
    }
    if (n > 1) supersampleColour(*raycaster_, shade, cam, R, p, n, config_.max_depth_m, f.rgb);
  }
  return f;
}

}  // namespace occamview
