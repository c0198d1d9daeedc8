#pragma once
// The 3D Gaussian map (structure of arrays). Isotropic by default (docs/backbone.md §2: one log-scale,
// identity rotation); anisotropic maps keep three log-scales and a rotation quaternion each.

#include <cstdint>
#include <string>
#include <vector>

#include "occamview/core/pose.h"
#include "occamview/splat/rasterizer.h"

namespace occamview {

class GaussianMap {
 public:
  explicit GaussianMap(bool anisotropic = false) : anisotropic_(anisotropic) {}
  GaussianMap(const GaussianMap&) = delete;  // large: copy explicitly
  GaussianMap& operator=(const GaussianMap&) = delete;
  GaussianMap(GaussianMap&&) noexcept = default;
  GaussianMap& operator=(GaussianMap&&) noexcept = default;
  void copyFrom(const GaussianMap& other);

  std::size_t size() const { return opacity_logits.size(); }
  bool anisotropic() const { return anisotropic_; }
  int scaleDims() const { return anisotropic_ ? 3 : 1; }

  /// Appends one Gaussian. `log_scale` is used for all axes of an anisotropic map; rotation is
  /// the identity (w, x, y, z) = (1, 0, 0, 0).
  void add(const Vec3f& mean_W, float log_scale, float opacity_logit, const Vec3f& rgb);
  /// Keeps the Gaussians with keep[i] != 0, in order.
  void compact(const std::vector<std::uint8_t>& keep);
  void clear();
  /// Throws FormatError naming `what` if the arrays disagree in length or hold non-finite values.
  void validate(const std::string& what) const;

  // Parameters (the optimiser works on these arrays directly).
  std::vector<float> means;           ///< [N, 3] world metres
  std::vector<float> log_scales;      ///< [N, 1] or [N, 3], log of the standard deviation in metres
  std::vector<float> rotations;       ///< [N, 4] (w, x, y, z), anisotropic maps only
  std::vector<float> opacity_logits;  ///< [N], opacity = sigmoid(logit)
  std::vector<float> rgb;             ///< [N, 3] colour in [0, 1] (no activation, as SplaTAM)

 private:
  bool anisotropic_ = false;
};

/// Standard Inria 3DGS PLY: vertex x, y, z, nx, ny, nz, f_dc_0..2, f_rest_0..44 (zeros), opacity
/// (logit), scale_0..2 (log), rot_0..3 (w, x, y, z), all float. Colour ↔ SH DC: f_dc = (rgb − ½)/C0
/// with C0 = 0.28209479177387814. Written atomically.
void saveGaussianPly(const GaussianMap& map, const std::string& path);
/// Reads that layout (files without f_rest too). The map is isotropic when every Gaussian has
/// equal scales and an identity rotation, else anisotropic. Errors name the file and property.
GaussianMap loadGaussianPly(const std::string& path);

/// The vertex property names of the Inria layout, in order (62 names).
std::vector<std::string> inriaPlyPropertyNames();

/// Gaussian centres thinned to one per voxel of `voxel_m` (1 cm for evaluation): the lowest-index
/// Gaussian of each voxel, in order of first appearance.
std::vector<Vec3f> thinnedCenters(const GaussianMap& map, double voxel_m = 0.01);

constexpr double kShC0 = 0.28209479177387814;

/// Read-only rasteriser view of a map's arrays (valid while the map is unchanged).
GaussianParams<float> gaussianParams(const GaussianMap& map);

}  // namespace occamview
