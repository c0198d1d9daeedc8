#include "occamview/splat/mapper.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"
#include "occamview/core/memory.h"
#include "occamview/core/rng.h"
#include "occamview/splat/adam.h"

namespace occamview {

Mapper::Mapper(const PinholeCamera& camera, MapperConfig config)
    : camera_(camera), config_(config), rng_(rngStream(config.seed, RngStream::kMapperWindow)) {
  keepLargeAllocationsInHeap();
  camera_.validate("mapper camera");
  if (config_.iterations < 0 || config_.densify_downscale < 1 || config_.window_pixels <= 0) {
    throw ConfigError("mapper: iterations >= 0, densify_downscale >= 1 and window_pixels > 0 are required");
  }
}

GaussianParams<float> Mapper::params() const { return gaussianParams(map_); }

RenderOutput<float> Mapper::render(const Pose& T_W_C) const {
  return Rasterizer<float>(config_.raster).forward(params(), camera_, T_W_C);
}

Keyframe Mapper::toView(const Frame& f, int index) const {
  if (f.depth.width() != camera_.width || f.depth.height() != camera_.height || f.rgb.channels() != 3) {
    throw ConfigError("mapper: frame " + std::to_string(index) + " is " + std::to_string(f.depth.width()) + "x" +
                      std::to_string(f.depth.height()) + ", the mapper's camera " + std::to_string(camera_.width) + "x" +
                      std::to_string(camera_.height));
  }
  Keyframe k;
  k.frame_index = index;
  k.T_W_C = f.T_W_C;
  k.rgb.resize(f.rgb.size());
  for (std::size_t i = 0; i < f.rgb.size(); ++i) k.rgb[i] = f.rgb.data()[i] / 255.f;
  k.depth = f.depth.values();
  return k;
}

void Mapper::addKeyframe(const Frame& frame, int frame_index) { keyframes_.push_back(toView(frame, frame_index)); }

// New Gaussians at the pixels of the densification image (every `ds`-th pixel) that the map does
// not explain: S < 0.5, or D̂ > D with |D − D̂| > 50 · median |D − D̂|; valid depth only.
std::size_t Mapper::densify(const Keyframe& v, bool everywhere) {
  const int ds = config_.densify_downscale;
  PinholeCamera dc;
  dc.width = (camera_.width + ds - 1) / ds;
  dc.height = (camera_.height + ds - 1) / ds;
  dc.fx = camera_.fx / ds;
  dc.fy = camera_.fy / ds;
  dc.cx = camera_.cx / ds;  // pixel u' of this camera is pixel ds·u' of the sensor
  dc.cy = camera_.cy / ds;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(dc.width) * dc.height, 0);
  auto depthAt = [&](int u, int w) { return v.depth[static_cast<std::size_t>(w * ds) * camera_.width + u * ds]; };
  if (everywhere || map_.size() == 0) {
    for (int y = 0; y < dc.height; ++y)
      for (int x = 0; x < dc.width; ++x) mask[static_cast<std::size_t>(y) * dc.width + x] = depthAt(x, y) > 0;
  } else {
    const auto r = Rasterizer<float>(config_.raster).forward(params(), dc, v.T_W_C);
    std::vector<float> err;
    for (int y = 0; y < dc.height; ++y) {
      for (int x = 0; x < dc.width; ++x) {
        const float d = depthAt(x, y);
        if (d > 0) err.push_back(std::abs(d - r.depth[static_cast<std::size_t>(y) * dc.width + x]));
      }
    }
    float med = 0;
    if (!err.empty()) {
      std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
      med = err[err.size() / 2];
    }
    for (int y = 0; y < dc.height; ++y) {
      for (int x = 0; x < dc.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * dc.width + x;
        const float d = depthAt(x, y);
        if (!(d > 0)) continue;
        const bool hole = r.silhouette[i] < config_.densify_silhouette;
        const bool behind = r.depth[i] > d && std::abs(d - r.depth[i]) > config_.densify_depth_factor * med;
        mask[i] = hole || behind;
      }
    }
  }
  const double f_densify = (dc.fx + dc.fy) / 2.0;
  const float logit0 = static_cast<float>(std::log(config_.initial_opacity / (1 - config_.initial_opacity)));
  std::size_t added = 0;
  for (int y = 0; y < dc.height; ++y) {
    for (int x = 0; x < dc.width; ++x) {
      if (!mask[static_cast<std::size_t>(y) * dc.width + x]) continue;
      const int u = x * ds, w = y * ds;
      const float d = depthAt(x, y);
      const Vec3f p = v.T_W_C * camera_.unproject(Vec2f(static_cast<float>(u), static_cast<float>(w)), d);
      const std::size_t pi = static_cast<std::size_t>(w) * camera_.width + u;
      map_.add(p, static_cast<float>(std::log(d / f_densify)), logit0,
               Vec3f(v.rgb[3 * pi], v.rgb[3 * pi + 1], v.rgb[3 * pi + 2]));
      ++added;
    }
  }
  return added;
}

std::size_t Mapper::prune() {
  const std::size_t n = map_.size();
  std::vector<std::uint8_t> keep(n, 1);
  const float max_scale = static_cast<float>(config_.prune_scale_factor * scene_radius_);
  const int sd = map_.scaleDims();
  std::size_t removed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float o = 1.f / (1.f + std::exp(-map_.opacity_logits[i]));
    float s = 0;
    for (int k = 0; k < sd; ++k) s = std::max(s, std::exp(map_.log_scales[sd * i + k]));
    if (o < config_.prune_opacity || s > max_scale) {
      keep[i] = 0;
      ++removed;
    }
  }
  if (removed) map_.compact(keep);
  return removed;
}

void Mapper::optimise(const std::vector<const Keyframe*>& window, int iterations, MappingStats& stats) {
  if (window.empty() || iterations == 0) return;
  stats.pruned += prune();  // at the first iteration of the call
  if (map_.size() == 0) return;
  std::vector<AdamGroup> groups{{&map_.means, config_.lr_means},
                                {&map_.rgb, config_.lr_rgb},
                                {&map_.opacity_logits, config_.lr_opacity},
                                {&map_.log_scales, config_.lr_log_scale}};
  if (map_.anisotropic()) groups.push_back({&map_.rotations, config_.lr_log_scale});
  Adam adam(groups);  // re-created every call
  const Rasterizer<float> raster(config_.raster);
  std::uniform_int_distribution<std::size_t> pick(0, window.size() - 1);
  // The iterations' images, lists and gradients, reused: nothing allocated or cleared per iteration.
  RenderOutput<float> out;
  LossResult<float> loss;
  GaussianGrads<float> grads;
  for (int it = 0; it < iterations; ++it) {
    const Keyframe& v = *window[pick(rng_)];
    const GaussianParams<float> g = params();
    raster.forward(g, camera_, v.T_W_C, out);
    mappingLoss(out.color, out.depth, v.rgb, v.depth, camera_.width, camera_.height, config_.loss, config_.raster.num_threads,
                loss);
    if (it == 0) stats.first_loss = loss.total;
    stats.last_loss = loss.total;
    raster.backward(g, camera_, v.T_W_C, out, loss.d_color, loss.d_depth, {}, grads);
    std::vector<const std::vector<float>*> gv{&grads.means, &grads.rgb, &grads.opacity_logits, &grads.log_scales};
    if (map_.anisotropic()) gv.push_back(&grads.rotations);
    adam.step(gv, config_.raster.num_threads);
  }
}

MappingStats Mapper::update(const Frame& frame, int frame_index) {
  MappingStats st;
  Keyframe cur = toView(frame, frame_index);
  if (!initialised_) {
    float dmax = 0;
    for (float d : cur.depth) dmax = std::max(dmax, d);
    if (!(dmax > 0)) throw ConfigError("mapper: the first frame has no valid depth");
    scene_radius_ = dmax / 3.0;
    st.added = densify(cur, true);
    initialised_ = true;
  } else {
    st.added = densify(cur, false);
  }
  // Window: keyframes overlapping the current view (1600 sampled valid pixels projected into each).
  std::vector<std::size_t> valid;
  for (std::size_t i = 0; i < cur.depth.size(); ++i) {
    if (cur.depth[i] > 0) valid.push_back(i);
  }
  std::vector<Vec3f> pts;
  if (!valid.empty()) {
    std::uniform_int_distribution<std::size_t> pick(0, valid.size() - 1);
    for (int k = 0; k < config_.window_pixels; ++k) {
      const std::size_t i = valid[pick(rng_)];
      const int u = static_cast<int>(i % camera_.width), w = static_cast<int>(i / camera_.width);
      pts.push_back(cur.T_W_C * camera_.unproject(Vec2f(static_cast<float>(u), static_cast<float>(w)), cur.depth[i]));
    }
  }
  std::vector<const Keyframe*> overlapping;
  const float b = static_cast<float>(config_.overlap_border_px);
  for (const auto& kf : keyframes_) {
    const Pose T_C_W = kf.T_W_C.inverse();
    bool any = false;
    for (const auto& p : pts) {
      const Vec3f q = T_C_W * p;
      if (q.z() <= 0) continue;
      const Vec2f uv = camera_.project(q);
      if (uv.x() >= b && uv.x() < camera_.width - b && uv.y() >= b && uv.y() < camera_.height - b) {
        any = true;
        break;
      }
    }
    if (any) overlapping.push_back(&kf);
  }
  std::shuffle(overlapping.begin(), overlapping.end(), rng_);
  if (static_cast<int>(overlapping.size()) > config_.window_random_keyframes) {
    overlapping.resize(static_cast<std::size_t>(config_.window_random_keyframes));
  }
  if (!keyframes_.empty() && std::find(overlapping.begin(), overlapping.end(), &keyframes_.back()) == overlapping.end()) {
    overlapping.push_back(&keyframes_.back());
  }
  overlapping.push_back(&cur);
  st.window = overlapping.size();
  optimise(overlapping, config_.iterations, st);
  st.gaussians = map_.size();
  return st;
}

MappingStats Mapper::refine(int iterations) {
  MappingStats st;
  std::vector<const Keyframe*> all;
  for (const auto& k : keyframes_) all.push_back(&k);
  st.window = all.size();
  optimise(all, iterations, st);
  st.gaussians = map_.size();
  return st;
}

}  // namespace occamview
