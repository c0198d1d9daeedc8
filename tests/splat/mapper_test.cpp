// Mapping an analytic box room from 10 ground-truth frames, evaluated on held-out views.

#include "occamview/splat/mapper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "occamview/scene/primitives.h"
#include "occamview/sim/simulator.h"

using namespace occamview;

TEST(Mapper, BoxRoomFromTenFramesRendersHeldOutViews) {
  const Scene scene = makeBoxRoom();
  Simulator sim(scene);
  const PinholeCamera cam = sim.config().camera;
  Mapper mapper(cam);  // SplaTAM-S settings: 15 iterations per call
  const Vec3f eye(2.0f, 1.5f, 1.3f);
  std::vector<Pose> train;
  for (int k = 0; k < 10; ++k) {
    const float a = static_cast<float>(2 * std::numbers::pi * k / 10);
    train.push_back(lookAt(eye + Vec3f(0.2f * std::cos(a), 0.2f * std::sin(a), 0), Vec3f(std::cos(a), std::sin(a), -0.25f)));
  }
  std::vector<DepthImage> train_depth;
  for (int k = 0; k < 10; ++k) {
    const Frame f = sim.render(train[k]);
    train_depth.push_back(f.depth);
    const MappingStats st = mapper.update(f, k);
    mapper.addKeyframe(f, k);
    EXPECT_GT(st.gaussians, 0u);
  }
  std::vector<Pose> train_inv;
  for (const Pose& Tt : train) train_inv.push_back(Tt.inverse());
  struct Quality {
    double mean_s, median_depth_err_m, psnr_db;
    std::size_t observed;
  };
  auto evaluate = [&]() {
    // Held-out views: between the training directions.
    double psnr_sum = 0, s_sum = 0;
    std::vector<double> derr;
    std::size_t observed = 0;
    for (int k = 0; k < 5; ++k) {
      const float a = static_cast<float>(2 * std::numbers::pi * (k * 2 + 0.5) / 10);
      const Pose T = lookAt(eye, Vec3f(std::cos(a), std::sin(a), -0.2f));
      const Frame gt = sim.render(T);
      const auto r = mapper.render(T);
      double se = 0;
      for (std::size_t i = 0; i < r.color.size(); ++i) {
        const double d = r.color[i] - gt.rgb.data()[i] / 255.0;
        se += d * d;
      }
      psnr_sum += 10 * std::log10(1.0 / (se / static_cast<double>(r.color.size())));
      for (int v = 0; v < cam.height; ++v) {
        for (int u = 0; u < cam.width; ++u) {
          // Observed: the surface point seen here was seen (unoccluded) by some training frame.
          const float d = gt.depth.at(u, v);
          const Vec3f p = T * cam.unproject(Vec2f(static_cast<float>(u), static_cast<float>(v)), d);
          bool seen = false;
          for (std::size_t t = 0; t < train.size(); ++t) {
            const Vec3f q = train_inv[t] * p;
            if (q.z() <= 0.2f) continue;
            const Vec2f uv = cam.project(q);
            const int iu = static_cast<int>(std::lround(uv.x())), iv = static_cast<int>(std::lround(uv.y()));
            if (iu < 0 || iv < 0 || iu >= cam.width || iv >= cam.height) continue;
            if (std::abs(train_depth[t].at(iu, iv) - q.z()) < 0.02f) {
              seen = true;
              break;
            }
          }
          if (!seen) continue;
          ++observed;
          const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
          s_sum += r.silhouette[i];
          derr.push_back(std::abs(d - r.depth[i] / std::max(r.silhouette[i], 1e-6f)));
        }
      }
    }

    std::nth_element(derr.begin(), derr.begin() + static_cast<long>(derr.size() / 2), derr.end());
    return Quality{s_sum / static_cast<double>(observed), derr[derr.size() / 2], psnr_sum / 5, observed};
  };
  const Quality q = evaluate();
  std::printf(
      "after 10 mapping calls: mean S %.4f over %zu observed pixels, median |D - D/S| %.4f m, "
      "PSNR %.2f dB, %zu Gaussians\n",
      q.mean_s, q.observed, q.median_depth_err_m, q.psnr_db, mapper.map().size());
  ASSERT_GT(q.observed, 1000u);
  EXPECT_GT(q.mean_s, 0.95);
  EXPECT_LT(q.median_depth_err_m, 0.015);
  // ActiveGAMER's post-refinement (60 iterations on the keyframes) brings depth under 1 cm.
  mapper.refine(60);
  const Quality r = evaluate();
  std::printf("after post-refinement: mean S %.4f, median |D - D/S| %.4f m, PSNR %.2f dB\n", r.mean_s, r.median_depth_err_m,
              r.psnr_db);
  EXPECT_GT(r.mean_s, 0.95);
  EXPECT_LT(r.median_depth_err_m, 0.01);
}
