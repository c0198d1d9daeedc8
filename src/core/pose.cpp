#include "occamview/core/pose.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "occamview/core/error.h"

namespace occamview {

Pose poseFromTranslationQuaternion(const Vec3f& t_W, const Eigen::Quaternionf& q_W_C) {
  Pose T = Pose::Identity();
  T.linear() = q_W_C.normalized().toRotationMatrix();
  T.translation() = t_W;
  return T;
}

Pose parsePoseTum(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  double v[7];
  for (int i = 0; i < 7; ++i) {
    if (!(in >> v[i])) {
      throw ConfigError(what + ": expected 7 numbers \"x y z qx qy qz qw\", got \"" + text + "\"");
    }
  }
  std::string rest;
  if (in >> rest) {
    throw ConfigError(what + ": trailing text after 7 numbers in \"" + text + "\"");
  }
  const double n = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (!(std::abs(n - 1.0) < 1e-3)) {
    throw ConfigError(what + ": quaternion norm " + std::to_string(n) + " is not 1 in \"" + text + "\"");
  }
  const Eigen::Quaternionf q(static_cast<float>(v[6]), static_cast<float>(v[3]), static_cast<float>(v[4]),
                             static_cast<float>(v[5]));
  return poseFromTranslationQuaternion(Vec3f(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])), q);
}

std::string formatPoseTum(const Pose& T_W_C) {
  const Eigen::Quaternionf q(T_W_C.linear());
  const Vec3f t = T_W_C.translation();
  std::ostringstream out;
  out << std::setprecision(9) << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' '
      << q.w();
  return out.str();
}

Pose lookAt(const Vec3f& eye_W, const Vec3f& forward_W, const Vec3f& up_W) {
  const Vec3f z = forward_W.normalized();
  Vec3f x = z.cross(up_W);  // camera right = forward x up (image y points down)
  if (x.norm() < 1e-6f) {
    throw ConfigError("lookAt: forward direction is parallel to the up direction");
  }
  x.normalize();
  const Vec3f y = z.cross(x);  // camera down
  Pose T = Pose::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye_W;
  return T;
}

}  // namespace occamview
