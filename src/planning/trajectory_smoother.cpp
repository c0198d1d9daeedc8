#include "occamview/planning/trajectory_smoother.h"

#include <cmath>
#include <numbers>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"

namespace occamview {

namespace {
Eigen::Quaterniond shorter(const Eigen::Quaterniond& from, Eigen::Quaterniond to) {
  if (from.dot(to) < 0) to.coeffs() = -to.coeffs();
  return to;
}
double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b); }
}  // namespace

std::vector<Pose> smoothTrajectory(const std::vector<Vec3d>& path, const Eigen::Quaterniond& q_start_in,
                                   const Eigen::Quaterniond& q_goal_in, const SmootherConfig& cfg) {
  if (path.empty()) throw ConfigError("smoother: empty path");
  if (!(cfg.max_step_m > 0) || !(cfg.max_rotation_deg > 0) || cfg.turn_steps <= 0) {
    throw ConfigError("smoother: max_step_m, max_rotation_deg and turn_steps must be positive");
  }
  const double max_rot = degToRad(cfg.max_rotation_deg);
  if (cfg.turn_steps * max_rot < kPi - 1e-9) {
    throw ConfigError("smoother: turn_steps x max_rotation_deg must reach 180 degrees");
  }
  const Eigen::Quaterniond q0 = q_start_in.normalized();
  const Eigen::Quaterniond q1 = shorter(q0, q_goal_in.normalized());
  // Positions: resample every segment to steps of at most max_step (start excluded).
  std::vector<Vec3d> pos;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3d a = path[i - 1], b = path[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / cfg.max_step_m - 1e-9)));
    for (int k = 1; k <= n; ++k) pos.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  if (pos.empty()) pos.push_back(path.back());  // a zero-length path: rotate in place
  std::vector<Eigen::Quaterniond> rot;
  const bool long_path = static_cast<int>(pos.size()) > cfg.long_path_positions;
  if (long_path) {
    Vec3d travel = path.back() - path.front();
    travel.z() = 0;
    Eigen::Quaterniond qt = q0;
    if (travel.norm() > 1e-6) {
      qt = Eigen::Quaterniond(lookAt(Vec3f::Zero(), travel.cast<float>()).linear().cast<double>());
    }
    qt = shorter(q0, qt);
    const Eigen::Quaterniond q1t = shorter(qt, q1);
    const int T = cfg.turn_steps;
    const int N = static_cast<int>(pos.size());
    for (int i = 0; i < N; ++i) {
      if (i < T)
        rot.push_back(q0.slerp(static_cast<double>(i + 1) / T, qt));
      else if (i >= N - T)
        rot.push_back(qt.slerp(static_cast<double>(i - (N - T) + 1) / T, q1t));
      else
        rot.push_back(qt);
    }
  } else {
    const double theta = angleBetween(q0, q1);
    const int n_rot = static_cast<int>(std::ceil(theta / max_rot - 1e-9));
    // Half of the rotation at each end, each half over ceil(n_rot / 2) steps (so neither half
    // exceeds max_rot per step); a rotation of one step happens at the start.
    const int ha = n_rot <= 1 ? n_rot : (n_rot + 1) / 2;
    const int hb = n_rot <= 1 ? 0 : ha;
    while (static_cast<int>(pos.size()) < ha + hb) pos.push_back(pos.back());
    const int N = static_cast<int>(pos.size());
    const Eigen::Quaterniond qm = q0.slerp(0.5, q1);
    for (int i = 0; i < N; ++i) {
      if (n_rot == 0)
        rot.push_back(q1);
      else if (i < ha)
        rot.push_back(hb == 0 ? q0.slerp(static_cast<double>(i + 1) / ha, q1) : q0.slerp(static_cast<double>(i + 1) / ha, qm));
      else if (hb > 0 && i >= N - hb)
        rot.push_back(qm.slerp(static_cast<double>(i - (N - hb) + 1) / hb, q1));
      else
        rot.push_back(hb == 0 ? q1 : qm);
    }
  }
  std::vector<Pose> out;
  out.reserve(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    out.push_back(poseFromTranslationQuaternion(pos[i].cast<float>(), rot[i].cast<float>()));
  }
  return out;
}

}  // namespace occamview
