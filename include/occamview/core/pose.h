#pragma once
// Rigid poses. A pose T_A_B maps points from frame B into frame A: p_A = T_A_B * p_B.
// World frame: z up, metres. Camera frame: OpenCV (x right, y down, z forward).

#include <Eigen/Geometry>
#include <string>

namespace occamview {

using Pose = Eigen::Isometry3f;
using Vec3f = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;
using Vec2f = Eigen::Vector2f;
using Vec2d = Eigen::Vector2d;
using Vec3i = Eigen::Vector3i;
using Mat3f = Eigen::Matrix3f;

/// Pose from a translation and a unit quaternion (x, y, z, w order as in TUM files).
Pose poseFromTranslationQuaternion(const Vec3f& t_W, const Eigen::Quaternionf& q_W_C);

/// Parses "x y z qx qy qz qw" (TUM order). Throws ConfigError naming `what` on bad text or a
/// quaternion whose norm is not within 1e-3 of 1 after parsing (it is then normalised).
Pose parsePoseTum(const std::string& text, const std::string& what);

/// "x y z qx qy qz qw" with 9 significant digits.
std::string formatPoseTum(const Pose& T_W_C);

/// Camera pose (OpenCV camera axes) at eye position p_W looking along forward_W with the image's
/// up direction as close as possible to up_W. forward_W need not be normalised; it must not be
/// parallel to up_W.
Pose lookAt(const Vec3f& eye_W, const Vec3f& forward_W, const Vec3f& up_W = Vec3f::UnitZ());

}  // namespace occamview
