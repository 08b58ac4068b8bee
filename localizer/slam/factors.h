#pragma once

// Error functions e_i of the graph (paper Eq. 1-2) as Ceres cost functors. Parameter blocks:
// pose [east_m, north_m, yaw_rad] of the vehicle frame in m; point landmark [east_m, north_m];
// line landmark [theta_rad, d_m] (normal angle and distance of n(theta) . p = d in m).
// All functors are differentiated with ceres::AutoDiffCostFunction; tests compare them against
// ceres::NumericDiffCostFunction. The marginal prior is linear and has a hand-written Jacobian.

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "common/se2.h"

namespace rl::slam {

template <typename T>
T WrapAngleT(const T& a) {
  using std::atan2;
  using std::cos;
  using std::sin;
  return atan2(sin(a), cos(a));
}

// Odometry factor between poses i and j: e = (R_i^T (t_j - t_i) - t_ij, yaw_j - yaw_i - yaw_ij),
// weighted by the square-root information of the integrated motion.
struct RelativePoseError {
  RelativePoseError(const SE2& T_i_j, const Eigen::Matrix3d& sqrt_information)
      : T_i_j_(T_i_j), sqrt_information_(sqrt_information) {}
  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose_i[2]), s = sin(pose_i[2]);
    const T dx = pose_j[0] - pose_i[0], dy = pose_j[1] - pose_i[1];
    Eigen::Matrix<T, 3, 1> e;
    e[0] = c * dx + s * dy - T(T_i_j_.x());
    e[1] = -s * dx + c * dy - T(T_i_j_.y());
    e[2] = WrapAngleT(pose_j[2] - pose_i[2] - T(T_i_j_.yaw()));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }
  static ceres::CostFunction* Create(const SE2& T_i_j, const Eigen::Matrix3d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePoseError, 3, 3, 3>(
        new RelativePoseError(T_i_j, sqrt_information));
  }
  SE2 T_i_j_;
  Eigen::Matrix3d sqrt_information_;
};

// Odometry factor with the radar odometry's systematic errors as a state b = (k, delta): the
// radar measures omega + k vx and vy + delta vx. Both are what mounting self-calibration leaves
// in the directions it cannot see (localizer/radar/calibration.h): delta (rad) is a rotation
// of all mountings by one common angle; k (rad/m) the direction of yaw corrections k x_j and
// Doppler scale corrections -k y_j of every radar j, which explains straight driving at
// omega = 0 as well as at omega = k vx. Over the interval the integrated yaw carries k L_w and
// the lateral translation delta L_y (L: radar-weighted distances,
// MotionIntegrator::RadarYawLeverSinceMark / RadarSideLeverSinceMark), and the translation is
// turned by about half the yaw error: T_ij(b) = (R(-k L_w / 2) (t_ij - (0, delta L_y)), yaw_ij - k L_w).
struct RelativePoseRadarBiasError {
  RelativePoseRadarBiasError(const SE2& T_i_j, const Eigen::Matrix3d& sqrt_information, double yaw_lever_m,
                             double side_lever_m)
      : T_i_j_(T_i_j), sqrt_information_(sqrt_information), yaw_lever_m_(yaw_lever_m), side_lever_m_(side_lever_m) {}
  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, const T* bias, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose_i[2]), s = sin(pose_i[2]);
    const T dx = pose_j[0] - pose_i[0], dy = pose_j[1] - pose_i[1];
    const T dyaw = bias[0] * yaw_lever_m_;
    const T ch = cos(-0.5 * dyaw), sh = sin(-0.5 * dyaw);
    const T ux = T(T_i_j_.x());
    const T uy = T_i_j_.y() - bias[1] * side_lever_m_;
    Eigen::Matrix<T, 3, 1> e;
    e[0] = c * dx + s * dy - (ch * ux - sh * uy);
    e[1] = -s * dx + c * dy - (sh * ux + ch * uy);
    e[2] = WrapAngleT(pose_j[2] - pose_i[2] - (T(T_i_j_.yaw()) - dyaw));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }
  static ceres::CostFunction* Create(const SE2& T_i_j, const Eigen::Matrix3d& sqrt_information, double yaw_lever_m,
                                     double side_lever_m) {
    return new ceres::AutoDiffCostFunction<RelativePoseRadarBiasError, 3, 3, 3, 2>(
        new RelativePoseRadarBiasError(T_i_j, sqrt_information, yaw_lever_m, side_lever_m));
  }
  SE2 T_i_j_;
  Eigen::Matrix3d sqrt_information_;
  double yaw_lever_m_, side_lever_m_;
};

// Global position factor (GNSS): the antenna, at `antenna_in_node` in the node's vehicle frame
// (lever arm plus the motion between the fix time and the node time), should be at z:
// e = (t_i + R_i a - z) / sigma.
struct GlobalPositionError {
  GlobalPositionError(const Eigen::Vector2d& z_in_map, const Eigen::Vector2d& antenna_in_node,
                      double sigma_m)
      : z_(z_in_map), a_(antenna_in_node), inv_sigma_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    residual[0] = (pose[0] + c * a_.x() - s * a_.y() - z_.x()) * inv_sigma_;
    residual[1] = (pose[1] + s * a_.x() + c * a_.y() - z_.y()) * inv_sigma_;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& z, const Eigen::Vector2d& a, double sigma_m) {
    return new ceres::AutoDiffCostFunction<GlobalPositionError, 2, 3>(new GlobalPositionError(z, a, sigma_m));
  }
  Eigen::Vector2d z_, a_;
  double inv_sigma_;
};

// Point landmark observation: e = S (R_i^T (l - t_i) - z), z in the node's vehicle frame.
struct PointObservationError {
  PointObservationError(const Eigen::Vector2d& z_in_node, const Eigen::Matrix2d& sqrt_information)
      : z_(z_in_node), sqrt_information_(sqrt_information) {}
  template <typename T>
  bool operator()(const T* pose, const T* landmark, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    const T dx = landmark[0] - pose[0], dy = landmark[1] - pose[1];
    Eigen::Matrix<T, 2, 1> e(c * dx + s * dy - T(z_.x()), -s * dx + c * dy - T(z_.y()));
    Eigen::Map<Eigen::Matrix<T, 2, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& z, const Eigen::Matrix2d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<PointObservationError, 2, 3, 2>(
        new PointObservationError(z, sqrt_information));
  }
  Eigen::Vector2d z_;
  Eigen::Matrix2d sqrt_information_;
};

// Line landmark observation: the observed segment's end points a, b (node frame) mapped into m
// must lie on the line: e_k = n(theta) . (t_i + R_i p_k) - d, weighted as the mid point's offset
// (e_a + e_b) / 2 and the direction (e_b - e_a) / |b - a| with a sigma each. Only the distance
// across the line is measured; the position along it is free (a wall is seen in parts).
struct LineObservationError {
  // sigma_offset_m: of the observed segment's mid point across the line; sigma_angle_rad: of its
  // direction against the line's. The end-point form (both end points' distances to the line,
  // sigma_m each) is sigma_offset = sigma_m / sqrt(2), sigma_angle = sqrt(2) sigma_m / length
  // (EndPointSigmas): the same cost, as the residuals are an orthogonal transform of those.
  struct Sigmas {
    double offset_m = 0.0;
    double angle_rad = 0.0;
  };
  static Sigmas EndPointSigmas(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double sigma_m) {
    return {sigma_m / std::sqrt(2.0), std::sqrt(2.0) * sigma_m / std::max((b - a).norm(), kMinLengthM)};
  }
  LineObservationError(const Eigen::Vector2d& a_in_node, const Eigen::Vector2d& b_in_node, const Sigmas& sigmas)
      : a_(a_in_node),
        b_(b_in_node),
        inv_length_(1.0 / std::max((b_in_node - a_in_node).norm(), kMinLengthM)),
        inv_sigma_offset_(1.0 / sigmas.offset_m),
        inv_sigma_angle_(1.0 / sigmas.angle_rad) {}
  template <typename T>
  bool operator()(const T* pose, const T* line, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    const T nx = cos(line[0]), ny = sin(line[0]);
    T e[2];
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d& p = k == 0 ? a_ : b_;
      const T px = pose[0] + c * p.x() - s * p.y();
      const T py = pose[1] + s * p.x() + c * p.y();
      e[k] = nx * px + ny * py - line[1];  // Signed distance of the end point to the line (m).
    }
    residual[0] = T(0.5) * (e[0] + e[1]) * inv_sigma_offset_;
    residual[1] = (e[1] - e[0]) * inv_length_ * inv_sigma_angle_;  // sin of the angle between them.
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Sigmas& sigmas) {
    return new ceres::AutoDiffCostFunction<LineObservationError, 2, 3, 2>(new LineObservationError(a, b, sigmas));
  }
  static constexpr double kMinLengthM = 1e-3;
  Eigen::Vector2d a_, b_;
  double inv_length_, inv_sigma_offset_, inv_sigma_angle_;
};

// Map prior for a point landmark, paper Eq. (2): e^map = x^l - m_i, Omega = I / sigma^2 where
// sigma combines the map's own uncertainty with the class's modelling error.
struct MapPointError {
  MapPointError(const Eigen::Vector2d& m, double sigma_m) : m_(m), inv_sigma_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* landmark, T* residual) const {
    residual[0] = (landmark[0] - m_.x()) * inv_sigma_;
    residual[1] = (landmark[1] - m_.y()) * inv_sigma_;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& m, double sigma_m) {
    return new ceres::AutoDiffCostFunction<MapPointError, 2, 2>(new MapPointError(m, sigma_m));
  }
  Eigen::Vector2d m_;
  double inv_sigma_;
};

// Map prior for a line landmark, Eq. (2) in line form: the map segment's end points a, b
// (clipped to the landmark's observed extent) lie on the landmark line: e_k = (n . m_k - d)/sigma.
// This is x^l - m_i measured as the two distances across the line, free of the (theta, d) vs
// (theta + pi, -d) ambiguity.
struct MapLineError {
  MapLineError(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double sigma_m)
      : a_(a), b_(b), inv_sigma_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* line, T* residual) const {
    using std::cos;
    using std::sin;
    const T nx = cos(line[0]), ny = sin(line[0]);
    residual[0] = (nx * a_.x() + ny * a_.y() - line[1]) * inv_sigma_;
    residual[1] = (nx * b_.x() + ny * b_.y() - line[1]) * inv_sigma_;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double sigma_m) {
    return new ceres::AutoDiffCostFunction<MapLineError, 2, 2>(new MapLineError(a, b, sigma_m));
  }
  Eigen::Vector2d a_, b_;
  double inv_sigma_;
};

// Which coordinate of a parameter block is an angle (wrapped in differences); -1 for none.
// Poses: index 2 (yaw). Lines: index 0 (theta). Points: none.
struct BlockLayout {
  int size = 3;
  int angle_index = 2;
};

// A linear(ised) prior on several parameter blocks: r = S (x [-] x0) + r0, the result of the
// Schur-complement marginalisation (see marginalization.h). [-] wraps angle coordinates.
// Jacobian: d r / d x_k = S[:, cols of block k] (exact; angle wrapping has unit derivative).
class LinearPriorCost : public ceres::CostFunction {
 public:
  LinearPriorCost(std::vector<BlockLayout> layouts, Eigen::VectorXd x0, Eigen::MatrixXd sqrt_information,
                  Eigen::VectorXd r0);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  const std::vector<BlockLayout>& layouts() const { return layouts_; }

 private:
  std::vector<BlockLayout> layouts_;
  std::vector<int> offsets_;
  Eigen::VectorXd x0_;
  Eigen::MatrixXd sqrt_information_;
  Eigen::VectorXd r0_;
};

}  // namespace rl::slam
