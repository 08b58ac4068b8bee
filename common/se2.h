#pragma once

#include <cmath>

#include <Eigen/Core>

namespace rl {

// Wraps an angle to [-pi, pi).
inline double WrapAngle(double angle_rad) {
  double a = std::fmod(angle_rad + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

inline Eigen::Matrix2d Rotation2(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

// A rigid transform in the plane. Named after the frames it maps between: T_a_b maps points
// from frame b into frame a (p_a = T_a_b * p_b). As a pose, T_map_vehicle is the pose of the
// vehicle frame in the map frame: translation = position (m), yaw = heading (rad, CCW).
class SE2 {
 public:
  SE2() = default;
  SE2(double x_m, double y_m, double yaw_rad) : translation_(x_m, y_m), yaw_rad_(WrapAngle(yaw_rad)) {}
  SE2(const Eigen::Vector2d& translation_m, double yaw_rad)
      : translation_(translation_m), yaw_rad_(WrapAngle(yaw_rad)) {}

  static SE2 Identity() { return SE2(); }

  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  double yaw() const { return yaw_rad_; }
  const Eigen::Vector2d& translation() const { return translation_; }
  Eigen::Matrix2d rotation() const { return Rotation2(yaw_rad_); }
  Eigen::Vector3d ToVector() const { return {translation_.x(), translation_.y(), yaw_rad_}; }
  static SE2 FromVector(const Eigen::Vector3d& v) { return SE2(v.x(), v.y(), v.z()); }

  SE2 Inverse() const {
    const Eigen::Matrix2d r_t = rotation().transpose();
    return SE2(-(r_t * translation_), -yaw_rad_);
  }

  // T_a_c = T_a_b * T_b_c.
  SE2 operator*(const SE2& other) const {
    return SE2(translation_ + rotation() * other.translation_, yaw_rad_ + other.yaw_rad_);
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return translation_ + rotation() * p; }

  // Exponential map of a body-frame twist (vx, vy, yaw rate) integrated over dt (constant
  // velocity and yaw rate: exact arc motion).
  static SE2 FromTwist(double vx_mps, double vy_mps, double yaw_rate_radps, double dt_s);

 private:
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  double yaw_rad_ = 0.0;
};

inline SE2 SE2::FromTwist(double vx_mps, double vy_mps, double yaw_rate_radps, double dt_s) {
  const double dtheta = yaw_rate_radps * dt_s;
  double a, b;  // V matrix entries: [a -b; b a].
  if (std::abs(dtheta) < 1e-9) {
    a = 1.0 - dtheta * dtheta / 6.0;
    b = 0.5 * dtheta;
  } else {
    a = std::sin(dtheta) / dtheta;
    b = (1.0 - std::cos(dtheta)) / dtheta;
  }
  const double dx = (a * vx_mps - b * vy_mps) * dt_s;
  const double dy = (b * vx_mps + a * vy_mps) * dt_s;
  return SE2(dx, dy, dtheta);
}

// Linear interpolation between two poses (angle on the shorter arc), fraction in [0, 1].
inline SE2 Interpolate(const SE2& a, const SE2& b, double fraction) {
  const Eigen::Vector2d t = a.translation() + fraction * (b.translation() - a.translation());
  return SE2(t, a.yaw() + fraction * WrapAngle(b.yaw() - a.yaw()));
}

}  // namespace rl
