#include "occamview/core/camera.h"

#include "occamview/core/error.h"

namespace occamview {

PinholeCamera PinholeCamera::fromHfov(int width, int height, double hfov_rad) {
  if (!(hfov_rad > 0.0 && hfov_rad < 3.1)) {
    throw ConfigError("camera: hfov_rad " + std::to_string(hfov_rad) + " must lie in (0, 3.1)");
  }
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = static_cast<float>(width / (2.0 * std::tan(hfov_rad / 2.0)));
  c.cx = (width - 1) / 2.f;
  c.cy = (height - 1) / 2.f;
  c.validate("camera");
  return c;
}

void PinholeCamera::validate(const std::string& what) const {
  if (width <= 0 || height <= 0) {
    throw ConfigError(what + ": image size " + std::to_string(width) + "x" + std::to_string(height) + " must be positive");
  }
  if (!(fx > 0.f && fy > 0.f)) {
    throw ConfigError(what + ": focal lengths fx=" + std::to_string(fx) + " fy=" + std::to_string(fy) + " must be positive");
  }
}

}  // namespace occamview
