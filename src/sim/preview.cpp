#include "occamview/sim/preview.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"

namespace occamview {

ImageRgb8 renderTopDownPreview(const Scene& scene, const Raycaster& rc, const PreviewConfig& cfg) {
  const Aabb& b = scene.bounds_W;
  const Vec3f size = b.size();
  const int w = std::max(1, static_cast<int>(std::ceil(size.x() * cfg.pixels_per_m)));
  const int h = std::max(1, static_cast<int>(std::ceil(size.y() * cfg.pixels_per_m)));
  if (static_cast<long long>(w) * h > 64LL * 1024 * 1024) {
    throw ConfigError("preview: " + std::to_string(w) + "x" + std::to_string(h) + " pixels is too large; lower pixels_per_m");
  }
  std::vector<char> skip(scene.objects.size(), 0);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const std::string& c = scene.objects[i].class_name;
    skip[i] = c == "ceiling" || c == "roof";
  }
  ImageRgb8 img(w, h, 3);
  const float top = static_cast<float>(std::min<double>(b.max.z() + 0.01, cfg.max_height_m));
  const float zr = std::max(1e-3f, top - b.min.z());
#pragma omp parallel for schedule(dynamic, 8)
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vec3f o(b.min.x() + (u + 0.5f) / static_cast<float>(cfg.pixels_per_m),
                    b.max.y() - (v + 0.5f) / static_cast<float>(cfg.pixels_per_m), top);
      float t0 = 0.f;
      for (int k = 0; k < 64; ++k) {
        const RayHit hit = rc.intersect(o, -Vec3f::UnitZ(), t0);
        if (!hit.hit()) break;
        const auto id = scene.mesh.face_instance[hit.triangle];
        if (skip[id]) {
          t0 = hit.t + 1e-4f;
          continue;
        }
        const auto& c = scene.mesh.face_colors[hit.triangle];
        const float z = top - hit.t;
        const float shade = 0.45f + 0.55f * std::clamp((z - b.min.z()) / zr, 0.f, 1.f);
        const float lit = 0.6f + 0.4f * std::abs(hit.normal_W.z());
        for (int ch = 0; ch < 3; ++ch) {
          img.at(u, v, ch) = static_cast<std::uint8_t>(std::clamp(c[ch] * shade * lit, 0.f, 255.f));
        }
        break;
      }
    }
  }
  return img;
}

}  // namespace occamview
