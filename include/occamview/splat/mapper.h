#pragma once
// SplaTAM-S mapping with ground-truth poses (docs/backbone.md §2): densification, keyframes, the
// overlap window, pruning and Adam, on a GaussianMap.

#include <cstdint>
#include <random>
#include <vector>

#include "occamview/core/frame.h"
#include "occamview/splat/gaussian_map.h"
#include "occamview/splat/loss.h"
#include "occamview/splat/rasterizer.h"

namespace occamview {

struct MapperConfig {
  int iterations = 15;               ///< optimisation iterations per mapping call
  int window_pixels = 1600;          ///< sampled valid-depth pixels for the overlap test
  int window_random_keyframes = 30;  ///< random overlapping keyframes kept (+ last + current)
  int overlap_border_px = 20;        ///< a keyframe's border ignored in the overlap test
  int densify_downscale = 2;         ///< the densification image is every 2nd pixel (half resolution)
  double densify_silhouette = 0.5;   ///< add where S < this
  double densify_depth_factor = 50;  ///< … or where D̂ > D and |D − D̂| > factor · median |D − D̂|
  double initial_opacity = 0.5;
  double prune_opacity = 0.005;
  double prune_scale_factor = 0.1;  ///< prune scale > factor · scene radius (= max depth of frame 0 / 3)
  double lr_means = 1e-4, lr_rgb = 2.5e-3, lr_opacity = 0.05, lr_log_scale = 1e-3;
  LossWeights loss;
  RasterConfig raster;
  std::uint64_t seed = 0;
};

/// A stored view: pose, colour in [0, 1] [H, W, 3] and depth [H, W].
struct Keyframe {
  int frame_index = 0;
  Pose T_W_C = Pose::Identity();
  std::vector<float> rgb;
  std::vector<float> depth;
};

struct MappingStats {
  std::size_t added = 0, pruned = 0, gaussians = 0, window = 0;
  double first_loss = 0, last_loss = 0;
};

class Mapper {
 public:
  Mapper(const PinholeCamera& camera, MapperConfig config = {});

  /// One mapping call on a frame (frame 0 initialises the map from every valid pixel of the
  /// densification image). Deterministic for a given seed and call sequence.
  MappingStats update(const Frame& frame, int frame_index);
  /// Stores a keyframe (the episode decides which frames: every 5th, never a planning frame).
  void addKeyframe(const Frame& frame, int frame_index);
  /// ActiveGAMER's post-refinement: `iterations` steps, each on a random stored keyframe.
  MappingStats refine(int iterations);

  const GaussianMap& map() const { return map_; }
  GaussianMap& map() { return map_; }
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  double sceneRadius() const { return scene_radius_; }
  const MapperConfig& config() const { return config_; }
  /// Renders the current map (float) at a pose with the mapper's camera.
  RenderOutput<float> render(const Pose& T_W_C) const;

 private:
  Keyframe toView(const Frame& f, int index) const;
  std::size_t densify(const Keyframe& view, bool everywhere);
  std::size_t prune();
  void optimise(const std::vector<const Keyframe*>& window, int iterations, MappingStats& stats);
  GaussianParams<float> params() const;

  PinholeCamera camera_;
  MapperConfig config_;
  GaussianMap map_;
  std::vector<Keyframe> keyframes_;
  double scene_radius_ = 0;
  bool initialised_ = false;
  std::mt19937_64 rng_;
};

}  // namespace occamview
