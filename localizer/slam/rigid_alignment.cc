#include "localizer/slam/rigid_alignment.h"

#include <cmath>

namespace rl::slam {

std::optional<SE2> AlignRigid2D(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                                const std::vector<double>& weights, std::optional<double> fixed_yaw,
                                double* rms_m) {
  const size_t n = from.size();
  if (n != to.size() || n != weights.size() || n < (fixed_yaw ? 1u : 2u)) return std::nullopt;
  double w_sum = 0.0;
  Eigen::Vector2d cf = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    w_sum += weights[i];
    cf += weights[i] * from[i];
    ct += weights[i] * to[i];
  }
  if (!(w_sum > 0.0)) return std::nullopt;
  cf /= w_sum;
  ct /= w_sum;
  double yaw = 0.0;
  if (fixed_yaw.has_value()) {
    yaw = *fixed_yaw;
  } else {
    double s_cross = 0.0, s_dot = 0.0, spread = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d a = from[i] - cf, b = to[i] - ct;
      s_cross += weights[i] * (a.x() * b.y() - a.y() * b.x());
      s_dot += weights[i] * a.dot(b);
      spread += weights[i] * a.squaredNorm();
    }
    if (spread / w_sum < 1e-6) return std::nullopt;
    yaw = std::atan2(s_cross, s_dot);
  }
  const Eigen::Vector2d t = ct - Rotation2(yaw) * cf;
  const SE2 T(t, yaw);
  if (rms_m != nullptr) {
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) s += weights[i] * (to[i] - T * from[i]).squaredNorm();
    *rms_m = std::sqrt(s / w_sum);
  }
  return T;
}

}  // namespace rl::slam
