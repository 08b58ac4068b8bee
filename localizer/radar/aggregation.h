#pragma once

// Step 1 of the paper's radar feature detection (Sec. III-C): the untracked detections of all
// radars over a sliding window (400 ms), motion-compensated into the vehicle frame at the
// window's end, with the detections of moving objects removed by a Doppler test against the
// ego-motion.
//
// The ego-motion is a plain stream of twists (t, vx, vy, yaw_rate) of the vehicle frame in the
// vehicle frame: the radar odometry (odometry.csv) or the reference (truth.csv). Frames: a
// detection (range, azimuth) is in its sensor frame, the mounting T_vehicle_sensor (drive.json)
// takes it to the vehicle frame at its scan time, and the integrated twist between the scan time
// and the window end takes it to the vehicle frame at the window end.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/se2.h"
#include "common/status.h"
#include "common/time.h"

namespace rl::radar {

// The twist of the vehicle frame, expressed in the vehicle frame.
struct Twist {
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double yaw_rate_radps = 0.0;
};

// A time-ordered twist stream with interpolation and integration.
class MotionStream {
 public:
  MotionStream() = default;
  // Samples with status kFailed are dropped; the rest are sorted by time.
  explicit MotionStream(std::vector<OdometrySample> samples);
  // From truth.csv: its vx, vy, yaw_rate where given; where a row lacks them, the twist is the
  // finite difference of the poses to the next row.
  static MotionStream FromTruth(const std::vector<TruthSample>& truth);

  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  Timestamp begin_time() const { return samples_.front().t; }
  Timestamp end_time() const { return samples_.back().t; }
  // Whether t lies within the stream, extended by `tolerance_s` at both ends.
  bool Covers(Timestamp t, double tolerance_s) const;
  // Linear interpolation; held constant beyond the ends.
  Twist At(Timestamp t) const;
  // T_from_to: the vehicle pose at `to` in the vehicle frame at `from`, integrating the twist
  // (exact arcs between consecutive sample times, the twist at each piece's midpoint).
  SE2 Motion(Timestamp from, Timestamp to) const;

 private:
  std::vector<OdometrySample> samples_;
};

// Per-radar terms of a calibration (paper Sec. III-B, Step 3b) beyond the mounting: the
// vehicle-frame azimuth is yaw + alpha_azimuth * azimuth, the Doppler is alpha_doppler * doppler,
// and a scan stamped t (the radar's clock) was taken at t + time_offset_s on the vehicle clock
// of the motion stream.
struct RadarCorrections {
  SensorId sensor;
  double alpha_doppler = 1.0;
  double alpha_azimuth = 1.0;
  double time_offset_s = 0.0;
};

struct AggregationOptions {
  // Aggregation window length (s). The paper uses 400 ms: long enough for 5-8 scans per radar,
  // short enough that odometry drift over the window stays at centimetres.
  double window_s = 0.4;
  // Time between consecutive window ends (s). Equal to window_s: every detection is used in one
  // window, so features of consecutive windows are independent measurements; smaller values
  // give more (correlated) features.
  double stride_s = 0.4;
  // Doppler test (Step 1, moving objects): a detection is static when
  // |doppler - predicted| <= doppler_k_sigma * sigma, with predicted = -(v_s . (cos az, sin az))
  // for the sensor velocity v_s at the scan time and
  // sigma^2 = sigma_doppler^2 + (sigma_azimuth * |v_s x (cos az, sin az)|)^2 + sigma_ego^2:
  // the sensor's Doppler noise, the azimuth noise mapped through the Doppler profile's slope,
  // and the error of the ego-motion and of the mounting.
  double doppler_k_sigma = 3.0;
  // 1-sigma error of the ego-motion's predicted Doppler (m/s): odometry error plus sensor-model
  // error. The RadarScenes residuals of static targets under the reference motion have a robust
  // std of 0.07-0.17 m/s (drive README), far above the nominal 0.03 m/s Doppler sigma.
  double ego_doppler_sigma_mps = 0.1;
  // 1-sigma yaw-rate error of the ego-motion (rad/s); with ego_doppler_sigma_mps as velocity
  // error it sets the compensation part of AggregatedPoint::position_sigma_m.
  double ego_yaw_rate_sigma_radps = 0.01;
  // Detections closer than this (m) are dropped (bumper reflections, ground clutter).
  double min_range_m = 1.0;
  // Scans outside the motion stream by more than this (s) are not used.
  double motion_tolerance_s = 0.1;
  // Scale factors and time offsets of calibrated radars (the mountings come with DriveInfo);
  // others use 1 and 0.
  std::vector<RadarCorrections> corrections;
  // Sensor sigmas used when drive.json does not give them.
  double default_sigma_range_m = 0.15;
  double default_sigma_azimuth_rad = 0.01;
  double default_sigma_doppler_mps = 0.1;

  Status Validate() const;
};

// One detection of a window, in the vehicle frame at the window end.
struct AggregatedPoint {
  Eigen::Vector2d p_in_vehicle = Eigen::Vector2d::Zero();
  // Where the radar stood at the scan time, in the same frame (vehicle at the window end): the
  // detection's line of sight runs from here to p_in_vehicle (occlusion test of Step 2).
  Eigen::Vector2d sensor_in_vehicle = Eigen::Vector2d::Zero();
  SensorId sensor;
  Timestamp t;                      // Scan time.
  double range_m = 0.0;
  double rcs_dbsm = std::numeric_limits<double>::quiet_NaN();  // NaN when radar.csv has none.
  double doppler_residual_mps = 0.0;   // doppler - predicted for a static target.
  double doppler_threshold_mps = 0.0;  // The test's bound for this detection.
  // Expected 1-sigma position scatter (m) of a static point target: range and azimuth noise at
  // this range and the compensation error over the time to the window end.
  double position_sigma_m = 0.0;
  bool is_static = false;
};

struct AggregatedWindow {
  Timestamp t_end;
  std::vector<AggregatedPoint> points;  // Static and moving (see is_static).
  int num_scans = 0;
  int num_static = 0;
  int num_moving = 0;
  int num_too_close = 0;
  int num_without_motion = 0;  // Detections of scans the motion stream does not cover.

  // The static points' positions, and their index in `points`.
  std::vector<Eigen::Vector2d> StaticPositions(std::vector<int>* index_in_points = nullptr) const;
};

// Window ends from the first scan time + window_s to the last scan time, every stride_s.
std::vector<Timestamp> WindowEnds(Timestamp first_scan, Timestamp last_scan,
                                  const AggregationOptions& options);

// The corrections of `sensor` in `options` (identity terms when it has none).
RadarCorrections CorrectionsOf(SensorId sensor, const AggregationOptions& options);

// The scans of the window ending at t_end out of time-ordered `scans` (radar stamps): those whose
// vehicle-clock time t + time_offset_s lies in (t_end - window_s, t_end].
std::vector<RadarScan> ScansOfWindow(const std::vector<RadarScan>& scans, Timestamp t_end,
                                     const AggregationOptions& options);

// Aggregates the scans whose vehicle-clock time (stamp + the radar's time_offset_s) lies in
// (t_end - window_s, t_end]. `scans` may hold any scans (others are ignored); sensors missing
// from `info` or not radars are ignored. AggregatedPoint::t is the vehicle-clock time.
AggregatedWindow AggregateWindow(const std::vector<RadarScan>& scans, const DriveInfo& info,
                                 const MotionStream& motion, Timestamp t_end,
                                 const AggregationOptions& options);

}  // namespace rl::radar
