#pragma once

// Dead reckoning of the vehicle frame from twist samples of any subset of motion sources
// (radar odometry, wheel speed, wheel/IMU yaw rate), the motion model of the odometry factors.
// Per component (vx, vy, yaw rate) the fresh samples of all sources are fused by inverse
// variance; a wheel speed also measures vy = 0 (non-holonomic). The twist is held between
// samples and integrated on arcs (SE2::FromTwist). The relative motion since the last Mark()
// carries a first-order covariance (the odometry factor's information).

#include <array>
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "common/se2.h"
#include "common/status.h"
#include "common/time.h"
#include "localizer/slam/slam_types.h"

namespace rl::slam {

struct MotionIntegratorOptions {
  // Default 1-sigma for samples that carry none. Larger: odometry trusted less (more weight on
  // landmarks and GNSS); smaller: smoother but biased odometry pulls harder.
  double wheel_speed_sigma_mps = 0.05;
  double wheel_speed_sigma_fraction = 0.05;  // Scale error and slip, per unit of speed.
  double wheel_vy_sigma_mps = 0.10;          // The non-holonomic constraint (side slip).
  double wheel_yaw_rate_sigma_radps = 0.03;
  double imu_yaw_rate_sigma_radps = 0.005;
  double radar_vx_sigma_mps = 0.05;
  double radar_vy_sigma_mps = 0.05;
  double radar_yaw_rate_sigma_radps = 0.01;
  // A sample older than this no longer counts for its component.
  double max_sample_age_s = 0.5;
  // Nothing measures a component: it is held at zero with this uncertainty (e.g. lidar only).
  double no_motion_sigma_mps = 3.0;
  double no_motion_sigma_radps = 0.5;
  // Velocity errors are correlated over this time (scale errors, biases): the variance of the
  // integrated motion grows as sigma^2 * tau * dt, not as sigma^2 * dt^2 per sample, so the
  // covariance does not shrink with the sample rate.
  double correlation_time_s = 1.0;
  double history_s = 60.0;                   // Dead-reckoning poses kept for time alignment.
  Status Validate() const;
};

class MotionIntegrator {
 public:
  explicit MotionIntegrator(const MotionIntegratorOptions& options = {});

  // Integrates to s.t with the twist held so far, then takes s into the fused twist.
  void Add(const TwistSample& s);
  // Integrates to t (no-op for t <= current time).
  void AdvanceTo(Timestamp t);

  // Dead-reckoning pose T_odom_vehicle at t: interpolated inside the history, extrapolated with
  // the current twist after it, the oldest kept pose before it.
  SE2 OdomPoseAt(Timestamp t) const;
  // T_a_b between two times: the vehicle at b seen from the vehicle at a.
  SE2 Relative(Timestamp a, Timestamp b) const { return OdomPoseAt(a).Inverse() * OdomPoseAt(b); }

  // Starts a new relative-motion interval at the current time.
  void Mark();
  // Motion since the last Mark() (T_mark_now) and its covariance (x, y, yaw in the mark frame).
  const SE2& MotionSinceMark() const { return T_mark_now_; }
  const Eigen::Matrix3d& CovarianceSinceMark() const { return covariance_since_mark_; }
  // d yaw_since_mark / d k for a radar yaw-rate error k * vx (k in rad/m): the integral of
  // w_radar * vx dt since the last Mark(), with w_radar the radar's share of the fused yaw rate
  // (1 when the radar alone measures it, small beside an IMU). In m.
  double RadarYawLeverSinceMark() const { return radar_yaw_lever_since_mark_m_; }
  // The same for a radar side-velocity error delta * vx (delta in rad: a common mounting rotation):
  // the integral of w_radar,vy * vx dt, with w_radar,vy the radar's share of the fused vy. In m.
  double RadarSideLeverSinceMark() const { return radar_side_lever_since_mark_m_; }

  // Current fused twist (vx, vy, yaw rate) and whether any source measured each component.
  Eigen::Vector3d Twist() const;
  bool HasMotionSource() const { return has_any_sample_; }
  Timestamp time() const { return t_; }
  bool started() const { return started_; }

 private:
  struct Component {
    double value = 0.0;
    double sigma = 0.0;
    Timestamp t;
    bool valid = false;
  };
  static constexpr int kNumSources = 3;  // radar, wheel, imu
  void Integrate(double dt_s);
  Eigen::Vector3d FusedSigma() const;
  // The radar's share of the fused component c (1: vy, 2: yaw rate), [0, 1].
  double RadarWeight(int component) const;
  int SourceIndex(MeasurementSource s) const;

  MotionIntegratorOptions options_;
  bool started_ = false;
  bool has_any_sample_ = false;
  Timestamp t_;
  SE2 T_odom_vehicle_;
  std::array<std::array<Component, 3>, kNumSources> latest_{};
  std::deque<std::pair<Timestamp, SE2>> history_;
  SE2 T_mark_now_;
  Eigen::Matrix3d covariance_since_mark_ = Eigen::Matrix3d::Zero();
  double radar_yaw_lever_since_mark_m_ = 0.0;
  double radar_side_lever_since_mark_m_ = 0.0;
};

}  // namespace rl::slam
