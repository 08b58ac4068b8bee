#pragma once

// The reference ego-motion of Step 3b (paper Sec. III-B) from the vehicle's own odometry: the
// rear-axle wheel speed (wheel.csv) as v_x, v_y = 0 (a rear axle does not slide sideways, to a
// few cm/s), and the gyro yaw rate (imu.csv; else the wheel's yaw rate column) as omega.
// Unlike the radar odometry itself as reference it sees the directions that self-calibration
// cannot (calibration.h): a yaw-rate error k v_x and a common mounting rotation.
//
// A car slides sideways in a turn (side slip grows with the lateral acceleration: the
// simulator's v_y = -0.05 s * a_lat at the rear axle), so the reference is given only where
// |v_x omega| <= max_lateral_acceleration_mps2; positions (which need yaw rate) are then
// estimated from the gentler turns or held.
//
// The gyro's constant bias is removed: the median of its yaw rate while the wheels stand still
// (speed below standstill_speed_mps). Its slow drift stays (the simulator: a Gauss-Markov
// 0.001 rad/s over 300 s, i.e. k ~ 1e-4 rad/m at 10 m/s). The wheel's scale error (1 % in the
// simulator) would become the radars' Doppler scale; the calibration keeps the radars' common
// Doppler scale at drive.json's instead (RenormaliseDopplerScale).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/status.h"
#include "common/time.h"
#include "localizer/radar/calibration.h"

namespace rl::radar {

struct WheelReferenceOptions {
  double standstill_speed_mps = 0.01;
  int min_standstill_samples = 50;  // Fewer: the bias is not removed (reported).
  double max_gap_s = 0.2;           // Samples farther apart than this leave a hole.
  double max_lateral_acceleration_mps2 = 0.5;
  Status Validate() const;
};

class WheelReference {
 public:
  // Fails when there is no wheel speed, or no yaw rate (neither imu.csv nor wheel yaw_rate).
  static StatusOr<WheelReference> Make(const std::vector<WheelSample>& wheel, const std::vector<ImuSample>& imu,
                                       const WheelReferenceOptions& options = {});
  // (omega rad/s, vx m/s, vy = 0) at t, linearly interpolated; nullopt outside the samples, in a
  // hole, or beyond the lateral acceleration limit.
  std::optional<Eigen::Vector3d> At(Timestamp t) const;
  double gyro_bias_radps() const { return gyro_bias_radps_; }
  int standstill_samples() const { return standstill_samples_; }
  bool bias_removed() const { return bias_removed_; }
  bool yaw_rate_from_gyro() const { return from_gyro_; }

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> motion_;
  double max_gap_s_ = 0.2;
  double max_lateral_acceleration_mps2_ = 0.5;
  double gyro_bias_radps_ = 0.0;
  int standstill_samples_ = 0;
  bool bias_removed_ = false;
  bool from_gyro_ = false;
};

}  // namespace rl::radar
