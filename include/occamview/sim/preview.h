#pragma once
// A top-down orthographic preview of a scene, for people to look at.

#include "occamview/core/image.h"
#include "occamview/scene/scene.h"
#include "occamview/sim/raycaster.h"

namespace occamview {

struct PreviewConfig {
  double pixels_per_m = 50.0;
  /// Only geometry below this height is shown (ceilings and roofs are skipped by class anyway).
  double max_height_m = 1e9;
};

/// Renders the scene from straight above: each pixel shows the first non-ceiling, non-roof
/// surface below (shaded by height), with the scene bounds as the image extent.
ImageRgb8 renderTopDownPreview(const Scene& scene, const Raycaster& raycaster, const PreviewConfig& config = {});

}  // namespace occamview
