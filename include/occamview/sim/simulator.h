#pragma once
// The RGB-D simulator: renders colour, z-depth and instance ids of a Scene at a camera pose.
// Each call is one frame of budget for the episode (the simulator itself does not count).

#include <memory>

#include "occamview/core/frame.h"
#include "occamview/scene/scene.h"
#include "occamview/sim/raycaster.h"

namespace occamview {

struct SimulatorConfig {
  PinholeCamera camera = PinholeCamera::activeGamerQuarter();
  /// Shading = albedo * (ambient + diffuse * max(0, n·l)) with a headlight l towards the camera
  /// mixed with a fixed key light from above; enough relief for a COCO detector to see furniture.
  float ambient = 0.35f;
  float diffuse = 0.65f;
  /// Direction the key light comes from (world, normalised at use); mixed 50/50 with the headlight.
  Vec3f key_light_dir_W{0.3f, 0.2f, 1.0f};
  /// Depth beyond this is reported as invalid (0), like a sensor's range limit. ActiveGAMER's
  /// simulator has no limit; the default keeps every hit.
  float max_depth_m = 1e9f;
  int num_threads = 0;  ///< OpenMP threads for render(); 0 = the OpenMP default
  /// The colour image integrates over each pixel, as a real sensor does: the box-filtered mean of
  /// supersample × supersample rays on a fixed stratified grid (1 = one ray at the pixel centre).
  /// Depth and instance stay point-sampled at the centre. 2 (docs/method.md, "The sensor"): it
  /// gives real detectors most of what 4 gives, at about 5 rays per pixel instead of 17.
  int supersample = 2;
};

class Simulator {
 public:
  /// Keeps a reference to `scene`; it must outlive the simulator.
  Simulator(const Scene& scene, SimulatorConfig config = {});
  ~Simulator();

  /// Renders one frame at T_W_C (camera-to-world, OpenCV camera axes). Depth is z-depth in
  /// metres (0 = no hit), instance = -1 where no hit. Deterministic at any thread count; safe to
  /// call concurrently. Throws ConfigError for a supersample outside 1..8.
  Frame render(const Pose& T_W_C) const;
  /// Same, with another camera.
  Frame render(const Pose& T_W_C, const PinholeCamera& camera) const;

  const SimulatorConfig& config() const { return config_; }
  const Raycaster& raycaster() const { return *raycaster_; }
  const Scene& scene() const { return scene_; }

 private:
  const Scene& scene_;
  SimulatorConfig config_;
  std::unique_ptr<Raycaster> raycaster_;
};

}  // namespace occamview
