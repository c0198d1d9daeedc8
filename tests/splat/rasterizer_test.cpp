#include "occamview/splat/rasterizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>

#include "occamview/core/error.h"
#include "occamview/splat/gaussian_map.h"
#include "occamview/splat/loss.h"

using namespace occamview;

namespace {

// A random map in front of a camera at the origin looking along +z.
struct RandomMap {
  std::vector<double> means, log_scales, rotations, opac, rgb;
  std::size_t n;
  int sd;
  RandomMap(std::size_t count, bool aniso, unsigned seed, double spread = 1.0) : n(count), sd(aniso ? 3 : 1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    for (std::size_t i = 0; i < n; ++i) {
      means.insert(means.end(), {0.5 * spread * U(rng), 0.35 * spread * U(rng), 2.0 + 0.8 * U(rng)});
      for (int k = 0; k < sd; ++k) log_scales.push_back(std::log(0.06 + 0.04 * U(rng)));
      if (aniso) {
        Eigen::Vector4d q(1 + 0.3 * U(rng), 0.4 * U(rng), 0.4 * U(rng), 0.4 * U(rng));
        rotations.insert(rotations.end(), {q[0], q[1], q[2], q[3]});
      }
      opac.push_back(0.8 * U(rng) - 0.5);
      rgb.insert(rgb.end(), {0.5 + 0.4 * U(rng), 0.5 + 0.4 * U(rng), 0.5 + 0.4 * U(rng)});
    }
  }
  template <typename T>
  GaussianParams<T> params(std::vector<std::vector<T>>& store) const {
    store = {cast<T>(means), cast<T>(log_scales), cast<T>(rotations), cast<T>(opac), cast<T>(rgb)};
    GaussianParams<T> g;
    g.means = store[0].data();
    g.log_scales = store[1].data();
    g.scale_dims = sd;
    g.rotations = sd == 3 ? store[2].data() : nullptr;
    g.opacity_logits = store[3].data();
    g.rgb = store[4].data();
    g.n = n;
    return g;
  }
  template <typename T>
  static std::vector<T> cast(const std::vector<double>& v) {
    return std::vector<T>(v.begin(), v.end());
  }
};

PinholeCamera smallCamera() { return PinholeCamera::fromHfov(40, 32, 1.2); }

// Random weights of a linear loss on the render (colour, depth, silhouette), uniform in [−1, 1]:
// the gradient images of L = Σ w·render.
struct RandomLossWeights {
  std::vector<double> color, depth, sil;
  RandomLossWeights(const PinholeCamera& cam, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    const std::size_t np = static_cast<std::size_t>(cam.width) * cam.height;
    color.resize(3 * np);
    depth.resize(np);
    sil.resize(np);
    for (auto& v : color) v = U(rng);
    for (auto& v : depth) v = U(rng);
    for (auto& v : sil) v = U(rng);
  }
};

// For finite differences: thresholds moved out of the way (alpha_min = t_min = 0, a footprint
// covering the whole image) so the render is smooth in every parameter.
RasterConfig smoothConfig() {
  RasterConfig cfg;
  cfg.alpha_min = 0;
  cfg.t_min = 0;
  cfg.sigma_extent = 60;
  return cfg;
}

// Central differences (h = 1e-6) of `loss` in every entry of `param` against `analytic`: relative
// error < 1e-4, relative to max(|fd|, |analytic|, floor).
template <typename Loss>
void expectMatchesCentralDifferences(std::vector<double>& param, const std::vector<double>& analytic, Loss loss, const char* name,
                                     double floor) {
  ASSERT_EQ(param.size(), analytic.size()) << name;
  for (std::size_t k = 0; k < param.size(); ++k) {
    const double keep = param[k], h = 1e-6;
    param[k] = keep + h;
    const double lp = loss();
    param[k] = keep - h;
    const double lm = loss();
    param[k] = keep;
    const double fd = (lp - lm) / (2 * h);
    const double err = std::abs(fd - analytic[k]) / std::max({std::abs(fd), std::abs(analytic[k]), floor});
    EXPECT_LT(err, 1e-4) << name << "[" << k << "] fd " << fd << " analytic " << analytic[k];
  }
}

}  // namespace

TEST(Rasterizer, TiledEqualsPerPixelReference) {
  for (bool aniso : {false, true}) {
    const RandomMap m(300, aniso, 1);
    const PinholeCamera cam = PinholeCamera::fromHfov(70, 45, 1.3);  // partial tiles on both axes
    const Pose T = Pose::Identity();
    {
      std::vector<std::vector<double>> s;
      const auto g = m.params<double>(s);
      Rasterizer<double> r;
      const auto a = r.forward(g, cam, T), b = r.forwardReference(g, cam, T);
      for (std::size_t i = 0; i < a.color.size(); ++i) ASSERT_NEAR(a.color[i], b.color[i], 1e-12);
      for (std::size_t i = 0; i < a.depth.size(); ++i) {
        ASSERT_NEAR(a.depth[i], b.depth[i], 1e-12);
        ASSERT_NEAR(a.silhouette[i], b.silhouette[i], 1e-12);
        // n_contrib counts list entries, and the tiled lists leave out what cannot contribute to
        // a tile (the exact tile test): whether a pixel has a contributor is what must agree.
        ASSERT_EQ(a.n_contrib[i] > 0, b.n_contrib[i] > 0);
      }
    }
    {
      // Float kernels (SIMD, approximate exp) against the double reference.
      std::vector<std::vector<float>> s;
      std::vector<std::vector<double>> sd;
      const auto g = m.params<float>(s);
      const auto gd = m.params<double>(sd);
      const auto a = Rasterizer<float>().forward(g, cam, T);
      const auto b = Rasterizer<double>().forwardReference(gd, cam, T);
      double worst = 0;
      for (std::size_t i = 0; i < a.color.size(); ++i) worst = std::max(worst, std::abs(a.color[i] - b.color[i]));
      for (std::size_t i = 0; i < a.depth.size(); ++i) {
        worst = std::max(worst, std::abs(a.silhouette[i] - b.silhouette[i]));
        worst = std::max(worst, std::abs(a.depth[i] - b.depth[i]) / 3.0);  // depth is ~3 m: relative
      }
      EXPECT_LT(worst, 1e-5);
    }
  }
}

// The pair counts the benchmarks divide by. A pair (entry j of a pixel's tile list, pixel) is
// evaluated when the pixel is still compositing at j and its row lies within the entry's
// row_reach (the rows where it can reach alpha_min; the loops skip the others). With the
// thresholds out of the way every Gaussian is in every tile's list, reaches every row and no
// pixel stops: forward and backward each evaluate n · W · H pairs. With the SplaTAM thresholds
// the backward pass evaluates each pixel for the reaching entries before its last contributor,
// exactly; the forward pass at least those and at most every reaching entry of the list.
TEST(Rasterizer, PairCountsAreExact) {
  const RandomMap m(120, false, 5);
  const PinholeCamera cam = PinholeCamera::fromHfov(70, 45, 1.3);
  for (const bool smooth : {true, false}) {
    const RasterConfig cfg = smooth ? smoothConfig() : RasterConfig{};
    std::vector<std::vector<float>> s;
    const auto g = m.params<float>(s);
    const Rasterizer<float> r(cfg);
    const auto out = r.forward(g, cam, Pose::Identity());
    // Counted from the render's own lists, per pixel.
    // The backward pass also skips the vectors of kBackwardLanes pixels of a tile row that hold
    // no column within the entry's col_reach (the columns of the last tile past the image count
    // as outside).
    std::uint64_t before_last = 0, reaching = 0, skipped = 0;
    const int tiles_x = (cam.width + kTileSize - 1) / kTileSize;
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        const int tile = (y / kTileSize) * tiles_x + x / kTileSize;
        const std::uint32_t nc = out.n_contrib[static_cast<std::size_t>(y) * cam.width + x];
        const int v0 = (x / kTileSize) * kTileSize + (x % kTileSize) / kBackwardLanes * kBackwardLanes;
        const int v1 = std::min(v0 + kBackwardLanes, cam.width) - 1;  // the pixel's vector [v0, v1]
        for (std::uint32_t e = out.tile_offsets[tile]; e < out.tile_offsets[tile + 1]; ++e) {
          const std::uint32_t i = out.tile_ids[e];
          const float my = out.proj.mean2d[2 * i + 1], h = out.proj.row_reach[i];
          const float mx = out.proj.mean2d[2 * i], hx = out.proj.col_reach[i];
          const bool reaches = h >= 0 && std::ceil(my - h) <= y && y <= std::floor(my + h);
          const bool vector_reached = hx >= 0 && std::ceil(mx - hx) <= v1 && v0 <= std::floor(mx + hx);
          reaching += reaches;
          before_last += reaches && vector_reached && e - out.tile_offsets[tile] < nc;
          skipped += !reaches;
        }
      }
    }
    const std::uint64_t all = 120ull * 70 * 45;
    std::vector<float> gc(out.color.size(), 0.01f), gd(out.depth.size(), -0.02f);
    std::uint64_t back = 0, back_listed = 0, contrib = 0;
    r.backward(g, cam, Pose::Identity(), out, gc, gd, {}, &back, &back_listed);
    for (const auto nc : out.n_contrib) contrib += nc;
    EXPECT_EQ(back, before_last) << smooth;
    EXPECT_EQ(back_listed, contrib) << smooth;
    // Without the row bound the forward loop visits each pixel at least up to its last contributor.
    EXPECT_GE(out.pairs_listed, contrib) << smooth;
    EXPECT_GE(out.pairs_listed, out.pairs_evaluated) << smooth;
    if (smooth) {
      EXPECT_EQ(out.pairs_evaluated, all);
      EXPECT_EQ(out.pairs_listed, all);
      EXPECT_EQ(before_last, all);
      EXPECT_EQ(skipped, 0u);
    } else {
      EXPECT_GE(out.pairs_evaluated, before_last);
      EXPECT_LE(out.pairs_evaluated, reaching);
      EXPECT_LT(out.pairs_listed, all);
      EXPECT_GT(before_last, 0u);
      EXPECT_GT(skipped, reaching / 10);  // the row bound does skip work
    }
  }
}

// The exact tile test is safe: over random maps (isotropic and anisotropic, many opacities), every
// pixel that gets α >= alpha_min from a Gaussian (checked in double on the exact power) has that
// Gaussian in its tile's list; and it does leave out tiles the footprint's rectangle covers.
TEST(Rasterizer, ExactTileTestNeverDropsAContributingPair) {
  std::size_t dropped = 0, kept = 0;
  for (unsigned seed : {2u, 9u, 14u}) {
    const RandomMap m(400, seed != 2u, seed, 1.8);
    std::vector<std::vector<float>> s;
    const auto g = m.params<float>(s);
    const PinholeCamera cam = PinholeCamera::fromHfov(150, 100, 1.3);
    const RasterConfig cfg;
    const auto out = Rasterizer<float>(cfg).forward(g, cam, Pose::Identity());
    const int tiles_x = (cam.width + kTileSize - 1) / kTileSize;
    for (std::size_t i = 0; i < m.n; ++i) {
      const auto* rc = &out.proj.tile_rect[4 * i];
      if (rc[0] >= rc[2]) continue;
      const double mx = out.proj.mean2d[2 * i], my = out.proj.mean2d[2 * i + 1];
      const double a = out.proj.conic[3 * i], b = out.proj.conic[3 * i + 1], c = out.proj.conic[3 * i + 2];
      const double o = out.proj.opacity[i];
      for (int ty = rc[1]; ty < rc[3]; ++ty) {
        for (int tx = rc[0]; tx < rc[2]; ++tx) {
          const int tile = ty * tiles_x + tx;
          const auto* b0 = out.tile_ids.data() + out.tile_offsets[tile];
          const auto* b1 = out.tile_ids.data() + out.tile_offsets[tile + 1];
          const bool listed = std::find(b0, b1, static_cast<std::uint32_t>(i)) != b1;
          (listed ? kept : dropped) += 1;
          for (int y = ty * kTileSize; y < std::min(cam.height, (ty + 1) * kTileSize); ++y) {
            for (int x = tx * kTileSize; x < std::min(cam.width, (tx + 1) * kTileSize); ++x) {
              const double dx = x - mx, dy = y - my;
              const double power = -0.5 * (a * dx * dx + c * dy * dy) - b * dx * dy;
              if (std::min(cfg.alpha_max, o * std::exp(power)) >= cfg.alpha_min) {
                ASSERT_TRUE(listed) << "Gaussian " << i << " contributes to pixel (" << x << ", " << y << ") of tile " << tile;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_GT(dropped, kept / 50) << "the test leaves out tiles the rectangle covers";
}

// The row and column bounds are safe: no pixel outside an entry's row_reach (col_reach) gets
// alpha >= alpha_min from it (checked in double on the exact power, over random maps, isotropic
// and anisotropic), and each is tight to within its margin.
TEST(Rasterizer, RowAndColumnReachBoundTheContributingPixels) {
  for (unsigned seed : {3u, 8u}) {
    const RandomMap m(150, seed == 8u, seed, 1.6);
    std::vector<std::vector<float>> s;
    const auto g = m.params<float>(s);
    const PinholeCamera cam = PinholeCamera::fromHfov(64, 48, 1.3);
    const RasterConfig cfg;
    const auto out = Rasterizer<float>(cfg).forward(g, cam, Pose::Identity());
    int inside = 0;
    double tightest = 1e9, tightest_x = 1e9;
    for (std::size_t i = 0; i < m.n; ++i) {
      const auto* rc = &out.proj.tile_rect[4 * i];
      if (rc[0] >= rc[2]) continue;
      const double mx = out.proj.mean2d[2 * i], my = out.proj.mean2d[2 * i + 1];
      const double a = out.proj.conic[3 * i], b = out.proj.conic[3 * i + 1], c = out.proj.conic[3 * i + 2];
      const double o = out.proj.opacity[i], h = out.proj.row_reach[i], hx = out.proj.col_reach[i];
      double highest = -1, widest = -1;  // largest |dy| and |dx| of a contributing pixel
      for (int y = 0; y < cam.height; ++y) {
        for (int x = 0; x < cam.width; ++x) {
          const double dx = x - mx, dy = y - my;
          const double power = -0.5 * (a * dx * dx + c * dy * dy) - b * dx * dy;
          if (power <= 0 && std::min(cfg.alpha_max, o * std::exp(power)) >= cfg.alpha_min) {
            highest = std::max(highest, std::abs(dy));
            widest = std::max(widest, std::abs(dx));
          }
        }
      }
      if (highest < 0) continue;
      ++inside;
      EXPECT_LE(highest, h) << i;
      EXPECT_LE(widest, hx) << i;
      tightest = std::min(tightest, h - highest);
      tightest_x = std::min(tightest_x, hx - widest);
    }
    EXPECT_GT(inside, 20);
    EXPECT_LT(tightest, 1.0);  // some entry's bound is within a pixel of its last contributing row
    EXPECT_LT(tightest_x, 1.0);
  }
}

TEST(Rasterizer, SameImageAndGradientsAtAnyThreadCount) {
  const RandomMap m(500, false, 2);
  std::vector<std::vector<float>> s;
  const auto g = m.params<float>(s);
  RasterConfig c1, c2;
  c1.num_threads = 1;
  c2.num_threads = 2;
  const PinholeCamera cam = PinholeCamera::activeGamerQuarter();
  const auto a = Rasterizer<float>(c1).forward(g, cam, Pose::Identity());
  const auto b = Rasterizer<float>(c2).forward(g, cam, Pose::Identity());
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.depth, b.depth);
  std::vector<float> gc(a.color.size(), 0.01f), gd(a.depth.size(), -0.02f);
  const auto ga = Rasterizer<float>(c1).backward(g, cam, Pose::Identity(), a, gc, gd, {});
  const auto gb = Rasterizer<float>(c2).backward(g, cam, Pose::Identity(), b, gc, gd, {});
  EXPECT_EQ(ga.means, gb.means);
  EXPECT_EQ(ga.log_scales, gb.log_scales);
  EXPECT_EQ(ga.opacity_logits, gb.opacity_logits);
  // Into buffers that held another map's gradients (more Gaussians, other values): overwritten.
  const RandomMap big(800, false, 4);
  std::vector<std::vector<float>> sb;
  const auto gbig = big.params<float>(sb);
  const auto obig = Rasterizer<float>(c2).forward(gbig, cam, Pose::Identity());
  GaussianGrads<float> reused = Rasterizer<float>(c2).backward(gbig, cam, Pose::Identity(), obig, gc, gd, {});
  Rasterizer<float>(c2).backward(g, cam, Pose::Identity(), b, gc, gd, {}, reused);
  EXPECT_EQ(ga.means, reused.means);
  EXPECT_EQ(ga.log_scales, reused.log_scales);
  EXPECT_EQ(ga.opacity_logits, reused.opacity_logits);
  EXPECT_EQ(ga.rgb, reused.rgb);
}

// The tile lists of a large map (depths rounded to a few values so that ties are everywhere) are
// in depth order, ties by index,
// and hold every Gaussian as often as its tiles, the same at any thread count. A reused output
// gives the same render as a fresh one.
TEST(Rasterizer, TileListsAreTheSameAtAnyThreadCount) {
  RandomMap m(90000, false, 6, 1.4);
  for (std::size_t i = 0; i < m.n; ++i) m.means[3 * i + 2] = 1.5 + 0.25 * std::round(4 * (m.means[3 * i + 2] - 1.5));
  std::vector<std::vector<float>> s;
  const auto g = m.params<float>(s);
  const PinholeCamera cam = PinholeCamera::fromHfov(96, 64, 1.3);
  RasterConfig c1;
  c1.num_threads = 1;
  const auto a = Rasterizer<float>(c1).forward(g, cam, Pose::Identity());
  ASSERT_GT(a.tile_ids.size(), 70000u);
  // Lists in depth order, ties by index; each Gaussian in as many lists as its tile mask says.
  for (std::size_t t = 0; t + 1 < a.tile_offsets.size(); ++t) {
    for (std::uint32_t e = a.tile_offsets[t]; e + 1 < a.tile_offsets[t + 1]; ++e) {
      const std::uint32_t i = a.tile_ids[e], j = a.tile_ids[e + 1];
      const float zi = a.proj.p_C[3 * i + 2], zj = a.proj.p_C[3 * j + 2];
      ASSERT_TRUE(zi < zj || (zi == zj && i < j)) << t << " " << e;
    }
  }
  std::vector<int> seen(m.n, 0);
  for (const std::uint32_t id : a.tile_ids) ++seen[id];
  for (std::size_t i = 0; i < m.n; ++i) {
    const auto* r = &a.proj.tile_rect[4 * i];
    const int w = r[2] - r[0], h = r[3] - r[1];
    if (w <= 0 || h <= 0) {
      ASSERT_EQ(seen[i], 0) << i;
      continue;
    }
    // A rectangle of at most 2 × 2 tiles: the tiles its mask keeps (bit dy·2 + dx); else all.
    const unsigned inside = 1u | (w == 2 ? 2u : 0u) | (h == 2 ? 4u : 0u) | (w == 2 && h == 2 ? 8u : 0u);
    const int cells = w <= 2 && h <= 2 ? std::popcount(static_cast<unsigned>(a.proj.tile_mask[i]) & inside) : w * h;
    ASSERT_EQ(seen[i], cells) << i;
  }
  for (const int threads : {2, 3}) {
    RasterConfig c;
    c.num_threads = threads;
    RenderOutput<float> b = Rasterizer<float>(c).forward(g, PinholeCamera::fromHfov(40, 30, 1.0), Pose::Identity());
    Rasterizer<float>(c).forward(g, cam, Pose::Identity(), b);  // reused at another size
    EXPECT_EQ(a.tile_ids, b.tile_ids) << threads;
    EXPECT_EQ(a.tile_offsets, b.tile_offsets) << threads;
    EXPECT_EQ(a.color, b.color) << threads;
    EXPECT_EQ(a.final_T, b.final_T) << threads;
    EXPECT_EQ(a.n_contrib, b.n_contrib) << threads;
  }
}

// Finite differences in double (see smoothConfig).
TEST(Rasterizer, BackwardMatchesFiniteDifferences) {
  for (bool aniso : {false, true}) {
    SCOPED_TRACE(aniso ? "anisotropic" : "isotropic");
    RandomMap m(12, aniso, 3, 0.6);
    const RasterConfig cfg = smoothConfig();
    Rasterizer<double> r(cfg);
    const PinholeCamera cam = smallCamera();
    const Pose T = lookAt(Vec3f(0.1f, -0.05f, 0.f), Vec3f(0.02f, 0.03f, 1.f));
    const std::size_t np = static_cast<std::size_t>(cam.width) * cam.height;
    const RandomLossWeights lw(cam, 5);
    const std::vector<double>& wc = lw.color;
    const std::vector<double>& wd = lw.depth;
    const std::vector<double>& ws = lw.sil;
    auto loss = [&]() {
      std::vector<std::vector<double>> s;
      const auto out = r.forward(m.params<double>(s), cam, T);
      double L = 0;
      for (std::size_t i = 0; i < 3 * np; ++i) L += wc[i] * out.color[i];
      for (std::size_t i = 0; i < np; ++i) L += wd[i] * out.depth[i] + ws[i] * out.silhouette[i];
      return L;
    };
    std::vector<std::vector<double>> s;
    const auto g = m.params<double>(s);
    const auto fwd = r.forward(g, cam, T);
    const auto grads = r.backward(g, cam, T, fwd, wc, wd, ws);
    expectMatchesCentralDifferences(m.means, grads.means, loss, "means", 1e-3);
    expectMatchesCentralDifferences(m.log_scales, grads.log_scales, loss, "log_scales", 1e-3);
    expectMatchesCentralDifferences(m.opac, grads.opacity_logits, loss, "opacity_logits", 1e-3);
    expectMatchesCentralDifferences(m.rgb, grads.rgb, loss, "rgb", 1e-3);
    if (aniso) expectMatchesCentralDifferences(m.rotations, grads.rotations, loss, "rotations", 1e-3);
  }
}

// The float kernels (vector lanes, approximate exp, the B recursion) against the double kernels,
// with the SplaTAM thresholds on a map dense enough that pixels stop: each gradient group within
// 1e-3 of the double one (relative L2). A threshold decision flipped by float rounding changes one
// pair's share only.
TEST(Rasterizer, FloatBackwardMatchesDouble) {
  for (bool aniso : {false, true}) {
    SCOPED_TRACE(aniso ? "anisotropic" : "isotropic");
    const RandomMap m(2000, aniso, 11);
    const PinholeCamera cam = PinholeCamera::fromHfov(70, 45, 1.3);
    const Pose T = Pose::Identity();
    std::vector<std::vector<float>> sf;
    std::vector<std::vector<double>> sd;
    const auto gf = m.params<float>(sf);
    const auto gd = m.params<double>(sd);
    const Rasterizer<float> rf;
    const Rasterizer<double> rd;
    const auto of = rf.forward(gf, cam, T);
    const auto od = rd.forward(gd, cam, T);
    std::uint64_t stopped = 0;
    for (const double t : od.final_T) stopped += t < 1e-3;
    EXPECT_GT(stopped, od.final_T.size() / 10);  // the t_min rule is exercised
    const RandomLossWeights lw(cam, 9);
    const std::vector<double>& wc = lw.color;
    const std::vector<double>& wd = lw.depth;
    const std::vector<double>& ws = lw.sil;
    const std::vector<float> wcf(wc.begin(), wc.end()), wdf(wd.begin(), wd.end()), wsf(ws.begin(), ws.end());
    const auto a = rf.backward(gf, cam, T, of, wcf, wdf, wsf);
    const auto b = rd.backward(gd, cam, T, od, wc, wd, ws);
    auto relative = [](const std::vector<float>& x, const std::vector<double>& y) {
      double num = 0, den = 0;
      for (std::size_t i = 0; i < y.size(); ++i) {
        num += (x[i] - y[i]) * (x[i] - y[i]);
        den += y[i] * y[i];
      }
      return std::sqrt(num / den);
    };
    EXPECT_LT(relative(a.means, b.means), 1e-3);
    EXPECT_LT(relative(a.log_scales, b.log_scales), 1e-3);
    EXPECT_LT(relative(a.opacity_logits, b.opacity_logits), 1e-3);
    EXPECT_LT(relative(a.rgb, b.rgb), 1e-3);
    if (aniso) {
      EXPECT_LT(relative(a.rotations, b.rotations), 1e-3);
    }
  }
}

TEST(Rasterizer, RejectsSettingsOutsideTheirRange) {
  auto message = [](auto edit) {
    RasterConfig c;
    edit(c);
    try {
      Rasterizer<float> r(c);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([](RasterConfig& c) { c.alpha_min = -0.1; }).find("alpha_min"), std::string::npos);
  EXPECT_NE(message([](RasterConfig& c) { c.alpha_max = 1.5; }).find("alpha_max"), std::string::npos);
  EXPECT_NE(message([](RasterConfig& c) { c.alpha_min = 0.995; }).find("alpha_min"), std::string::npos);
  EXPECT_NE(message([](RasterConfig& c) { c.t_min = 1; }).find("t_min"), std::string::npos);
  EXPECT_NE(message([](RasterConfig& c) { c.near_m = 0; }).find("near_m"), std::string::npos);
  EXPECT_NE(message([](RasterConfig& c) { c.sigma_extent = -1; }).find("sigma_extent"), std::string::npos);
  EXPECT_NE(message([](RasterConfig& c) { c.dilation_px2 = -1; }).find("dilation_px2"), std::string::npos);
  EXPECT_EQ(message([](RasterConfig&) {}), "");
}

TEST(Rasterizer, WholeLossGradientMatchesFiniteDifferences) {
  RandomMap m(10, false, 7, 0.6);
  Rasterizer<double> r(smoothConfig());
  const PinholeCamera cam = smallCamera();
  const Pose T = Pose::Identity();
  const std::size_t np = static_cast<std::size_t>(cam.width) * cam.height;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<double> gt_c(3 * np), gt_d(np);
  for (auto& v : gt_c) v = U(rng);
  for (std::size_t i = 0; i < np; ++i) gt_d[i] = i % 7 == 0 ? 0.0 : 0.5 + 3 * U(rng);  // some invalid
  auto loss = [&]() {
    std::vector<std::vector<double>> s;
    const auto out = r.forward(m.params<double>(s), cam, T);
    return mappingLoss(out.color, out.depth, gt_c, gt_d, cam.width, cam.height).total;
  };
  std::vector<std::vector<double>> s;
  const auto g = m.params<double>(s);
  const auto fwd = r.forward(g, cam, T);
  const auto L = mappingLoss(fwd.color, fwd.depth, gt_c, gt_d, cam.width, cam.height);
  const auto grads = r.backward(g, cam, T, fwd, L.d_color, L.d_depth, {});
  expectMatchesCentralDifferences(m.means, grads.means, loss, "means", 1e-4);
  expectMatchesCentralDifferences(m.log_scales, grads.log_scales, loss, "log_scales", 1e-4);
  expectMatchesCentralDifferences(m.opac, grads.opacity_logits, loss, "opacity_logits", 1e-4);
  expectMatchesCentralDifferences(m.rgb, grads.rgb, loss, "rgb", 1e-4);
}

TEST(Loss, SsimGradientMatchesFiniteDifferencesAndIdentityIsOne) {
  const int W = 17, H = 13;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<double> x(3 * W * H), y(3 * W * H);
  for (auto& v : x) v = U(rng);
  for (auto& v : y) v = U(rng);
  EXPECT_NEAR(ssim(y, y, W, H), 1.0, 1e-12);
  std::vector<double> g;
  ssim(x, y, W, H, &g);
  for (std::size_t k = 0; k < x.size(); k += 7) {
    const double keep = x[k];
    x[k] = keep + 1e-6;
    const double p = ssim(x, y, W, H);
    x[k] = keep - 1e-6;
    const double mm = ssim(x, y, W, H);
    x[k] = keep;
    EXPECT_NEAR((p - mm) / 2e-6, g[k], 1e-6 + 1e-4 * std::abs(g[k]));
  }
}

// The SSIM as first written: one channel at a time, each moment blurred by its own two passes
// (rows into a zero-initialised buffer, one tap at a time), the sum in pixel order. The fast
// path (all channels and moments in row bands on several threads) must equal it bit for bit.
template <typename T>
void referenceBlur(const T* in, T* out, int W, int H, int stride) {
  double wd[11], sum = 0;
  for (int i = 0; i < 11; ++i) sum += wd[i] = std::exp(-((i - 5) * (i - 5)) / (2.0 * 1.5 * 1.5));
  T w[11];
  for (int i = 0; i < 11; ++i) w[i] = static_cast<T>(wd[i] / sum);
  std::vector<T> tmp(static_cast<std::size_t>(W) * H, T(0)), pad(static_cast<std::size_t>(W) + 10, T(0));
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) pad[x + 5] = in[(static_cast<std::size_t>(y) * W + x) * stride];
    for (int k = 0; k < 11; ++k)
      for (int x = 0; x < W; ++x) tmp[static_cast<std::size_t>(y) * W + x] += w[k] * pad[x + k];
  }
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) out[static_cast<std::size_t>(y) * W + x] = T(0);
    for (int k = -5; k <= 5; ++k) {
      if (y + k < 0 || y + k >= H) continue;
      for (int x = 0; x < W; ++x)
        out[static_cast<std::size_t>(y) * W + x] += w[k + 5] * tmp[static_cast<std::size_t>(y + k) * W + x];
    }
  }
}

template <typename T>
T referenceSsim(const std::vector<T>& x, const std::vector<T>& y, int W, int H, std::vector<T>& grad) {
  const std::size_t n = static_cast<std::size_t>(W) * H;
  const T C1 = T(0.01 * 0.01), C2 = T(0.03 * 0.03), inv = T(1) / static_cast<T>(3 * n);
  grad.assign(3 * n, T(0));
  T totals[3] = {0, 0, 0};
  for (int ch = 0; ch < 3; ++ch) {
    std::vector<T> mx(n), my(n), mxx(n), myy(n), mxy(n), xx(n), yy(n), xy(n), ga(n), gb(n), gc(n), ba(n), bb(n), bc(n);
    for (std::size_t i = 0; i < n; ++i) {
      xx[i] = x[3 * i + ch] * x[3 * i + ch];
      yy[i] = y[3 * i + ch] * y[3 * i + ch];
      xy[i] = x[3 * i + ch] * y[3 * i + ch];
    }
    referenceBlur(x.data() + ch, mx.data(), W, H, 3);
    referenceBlur(y.data() + ch, my.data(), W, H, 3);
    referenceBlur(xx.data(), mxx.data(), W, H, 1);
    referenceBlur(yy.data(), myy.data(), W, H, 1);
    referenceBlur(xy.data(), mxy.data(), W, H, 1);
    for (std::size_t i = 0; i < n; ++i) {
      const T ux = mx[i], uy = my[i];
      const T sx = mxx[i] - ux * ux, sy = myy[i] - uy * uy, sxy = mxy[i] - ux * uy;
      const T N1 = 2 * ux * uy + C1, N2 = 2 * sxy + C2, D1 = ux * ux + uy * uy + C1, D2 = sx + sy + C2;
      const T s = (N1 * N2) / (D1 * D2);
      totals[ch] += s;
      ga[i] = inv * ((2 * uy * (N2 - N1)) / (D1 * D2) - 2 * ux * s * (T(1) / D1 - T(1) / D2));
      gb[i] = inv * (-s / D2);
      gc[i] = inv * (2 * N1 / (D1 * D2));
    }
    referenceBlur(ga.data(), ba.data(), W, H, 1);
    referenceBlur(gb.data(), bb.data(), W, H, 1);
    referenceBlur(gc.data(), bc.data(), W, H, 1);
    for (std::size_t i = 0; i < n; ++i) grad[3 * i + ch] = ba[i] + 2 * x[3 * i + ch] * bb[i] + y[3 * i + ch] * bc[i];
  }
  return (totals[0] + totals[1] + totals[2]) * inv;
}

// The loss into a result that held another frame's (another size) equals a fresh one.
TEST(Loss, ReusedResultEqualsAFreshOne) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> U(0, 1);
  auto frame = [&](int W, int H) {
    std::vector<std::vector<float>> f{std::vector<float>(3 * W * H), std::vector<float>(W * H), std::vector<float>(3 * W * H),
                                      std::vector<float>(W * H)};
    for (auto& v : f)
      for (auto& x : v) x = U(rng);
    for (std::size_t i = 0; i < f[3].size(); i += 5) f[3][i] = 0;  // invalid depth
    return f;
  };
  const auto a = frame(31, 17), b = frame(20, 12);
  const LossResult<float> fresh = mappingLoss(a[0], a[1], a[2], a[3], 31, 17, {}, 2);
  LossResult<float> reused = mappingLoss(b[0], b[1], b[2], b[3], 20, 12, {}, 1);
  mappingLoss(a[0], a[1], a[2], a[3], 31, 17, {}, 2, reused);
  EXPECT_EQ(fresh.d_color, reused.d_color);
  EXPECT_EQ(fresh.d_depth, reused.d_depth);
  EXPECT_EQ(fresh.total, reused.total);
  EXPECT_EQ(fresh.ssim, reused.ssim);
}

TEST(Loss, SsimEqualsTheChannelByChannelReferenceBitForBitAtAnyThreadCount) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> U(0, 1);
  for (const auto& [W, H] : {std::pair{37, 23}, std::pair{4, 3}, std::pair{16, 40}, std::pair{300, 170}}) {
    const std::size_t n = static_cast<std::size_t>(W) * H;
    std::vector<float> x(3 * n), y(3 * n);
    for (auto& v : x) v = U(rng);
    for (auto& v : y) v = U(rng);
    std::vector<float> want_g;
    const float want = referenceSsim(x, y, W, H, want_g);
    for (const int threads : {1, 2, 3}) {
      std::vector<float> g;
      const float got = ssim(x, y, W, H, &g, threads);
      EXPECT_EQ(std::bit_cast<std::uint32_t>(got), std::bit_cast<std::uint32_t>(want)) << W << "x" << H << " " << threads;
      ASSERT_EQ(g.size(), want_g.size());
      std::size_t differ = 0;
      for (std::size_t i = 0; i < g.size(); ++i)
        differ += std::bit_cast<std::uint32_t>(g[i]) != std::bit_cast<std::uint32_t>(want_g[i]);
      EXPECT_EQ(differ, 0u) << W << "x" << H << " " << threads;
      EXPECT_EQ(std::bit_cast<std::uint32_t>(ssim<float>(x, y, W, H, nullptr, threads)), std::bit_cast<std::uint32_t>(want));
    }
  }
}

TEST(Rasterizer, CoverageMarksExactlyThePixelsWithAContributor) {
  const RandomMap m(200, false, 11);
  std::vector<std::vector<float>> s;
  const auto g = m.params<float>(s);
  const PinholeCamera cam = PinholeCamera::fromHfov(75, 43, 1.57);
  Rasterizer<float> r;
  const auto cov = r.coverage(g, cam, Pose::Identity());
  const auto full = r.forward(g, cam, Pose::Identity());
  int covered = 0;
  for (std::size_t i = 0; i < cov.size(); ++i) {
    EXPECT_EQ(cov[i] != 0, full.n_contrib[i] > 0) << i;
    covered += cov[i];
  }
  EXPECT_GT(covered, 100);
  EXPECT_LT(covered, static_cast<int>(cov.size()));
  // Several views from one position give what one view at a time gives.
  std::vector<Pose> poses;
  for (const Vec3f& d : {Vec3f(0, 0, 1), Vec3f(0.3f, 0.1f, 1), Vec3f(-0.4f, 0.2f, 1), Vec3f(1, 0, 0.2f)}) {
    poses.push_back(lookAt(Vec3f(0.05f, 0.02f, 0.1f), d, Vec3f(0, -1, 0)));
  }
  const auto cache = r.prepareCoverage(g);
  const auto many = r.coverageViews(g, cam, poses, &cache);
  ASSERT_EQ(many.size(), poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto single = r.forward(g, cam, poses[k]);
    for (std::size_t i = 0; i < single.n_contrib.size(); ++i) ASSERT_EQ(many[k][i] != 0, single.n_contrib[i] > 0);
  }
  poses.back().translation().x() += 0.5f;
  EXPECT_ANY_THROW(r.coverageViews(g, cam, poses));
}
