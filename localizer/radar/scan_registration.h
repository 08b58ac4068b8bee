#pragma once

// A reference for Step 3b (paper Sec. III-B) from the radars' own geometry: what Doppler
// self-calibration cannot see, seen in the detections' positions.
//
// Calibrated against the radar odometry itself, the mountings are free along two directions
// that explain straight driving equally well (calibration.h): a common rotation (a side velocity
// delta v_x) and yaw corrections k x_j with Doppler scale corrections -k y_j of every radar (a
// yaw rate k v_x). The odometry then drives a circle of radius 1 / k where the car drives
// straight; city car drives show k up to 0.005 rad/m, 2.3 deg/s at 8 m/s. A Doppler does not
// show it, the positions of the static detections do: two 400 ms aggregated windows (Sec. III-C
// Step 1) a few metres apart overlap, and their registration gives the true relative pose.
//
// RegisterPoints: 2-D point-to-point ICP of window b onto window a from the odometry's relative
// pose, with nearest neighbours on a hash grid and shrinking gates (radar points are sparse and
// noisy: range 0.15 m, azimuth 0.5 deg, i.e. 0.3 m across at 35 m).
// EstimateOdometryDrift: the robust regression of the odometry's heading errors of many
// registered pairs on the distance d travelled and the heading change dpsi,
// yaw_odometry - yaw_registered = k d + s dpsi; with delta
// from the vehicle model (EstimateSideVelocityRatio) the odometry corrected by omega -= k v_x,
// v_y -= delta v_x (and omega /= 1 + s) is a reference for
// CalibrateScansAgainstReference (localizer run with radar alone, localizer calibrate
// --reference registration).

#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/se2.h"
#include "common/status.h"
#include "common/time.h"
#include "localizer/radar/aggregation.h"

namespace rl::radar {

struct ScanRegistrationOptions {
  double max_range_m = 50.0;           // Static points farther from the vehicle are not used.
  double max_position_sigma_m = 0.6;   // Nor points with a larger expected scatter.
  // Correspondence gates (m), one stage each, `iterations_per_gate` ICP steps per stage.
  std::vector<double> gates_m = {2.0, 1.0, 0.6};
  int iterations_per_gate = 8;
  int min_correspondences = 40;        // Fewer in the last stage: the registration failed.
  int max_source_points = 1500;        // The source is thinned to about this many points.
  double min_inlier_fraction = 0.3;    // Of the source points within the last gate.
  // A registration that moves the odometry's pose by more than this is taken as a failure
  // (a wrong local minimum, e.g. a shift by one pole spacing).
  double max_correction_m = 1.5;
  double max_correction_rad = 0.1;

  Status Validate() const;
};

struct PointRegistration {
  SE2 T_a_b;                 // Pose of frame b in frame a (the vehicle frames at the window ends).
  int correspondences = 0;   // In the last stage.
  double inlier_fraction = 0.0;
  double rms_m = 0.0;
  bool ok = false;
};

// Registers `source` (points in frame b) onto `target` (points in frame a), starting from
// `initial` (T_a_b).
PointRegistration RegisterPoints(const std::vector<Eigen::Vector2d>& target,
                                 const std::vector<Eigen::Vector2d>& source, const SE2& initial,
                                 const ScanRegistrationOptions& options);

// The static points of a window that the registration uses (range and scatter limits).
std::vector<Eigen::Vector2d> RegistrationPoints(const AggregatedWindow& window,
                                                const ScanRegistrationOptions& options);

// One pair of windows: the odometry's relative pose and the registered one.
struct WindowPair {
  Timestamp t_a, t_b;
  SE2 T_a_b_odometry;
  PointRegistration registration;
};

// Aggregates the windows of `aggregation` (window ends every stride over the scans) with the
// motion stream and registers each window onto the one `lag_windows` before it, starting from
// the stream's relative pose. Windows without enough points give pairs with registration.ok
// false.
std::vector<WindowPair> RegisterWindowPairs(const std::vector<RadarScan>& scans, const DriveInfo& info,
                                            const MotionStream& motion, const AggregationOptions& aggregation,
                                            int lag_windows, const ScanRegistrationOptions& options);

struct OdometryDriftOptions {
  double min_travel_m = 2.0;          // Pairs closer than this are not used (no lever on k).
  double max_travel_m = 30.0;
  double sigma_yaw_rad = 0.003;       // Initial scale of the robust fit (re-estimated, MAD).
  double huber_k = 1.5;
  double outlier_k = 4.0;             // Pairs beyond this many scales are dropped.
  int min_pairs = 20;
  // The yaw-rate scale error is estimated only when the used pairs turn this much in all (rad).
  double min_total_turn_rad = 1.0;
  Status Validate() const;
};

struct OdometryDriftEstimate {
  double yaw_rate_per_speed_rad_per_m = 0.0;  // k: the odometry's yaw rate is omega + k v_x.
  double side_velocity_per_speed_rad = 0.0;   // delta: its v_y is v_y + delta v_x.
  double yaw_rate_scale_error = 0.0;          // s: its yaw rate is (1 + s) omega + k v_x.
  double sigma_k_rad_per_m = 0.0;             // 1-sigma of k and of s.
  double sigma_scale = 0.0;
  bool scale_estimated = false;               // The pairs turned enough (else s = 0).
  double yaw_scale_rad = 0.0;                 // Robust residual scale of the fit.
  int pairs_registered = 0;                   // With registration.ok.
  int pairs_used = 0;                         // Within the travel limits, not outliers.
  bool estimated = false;                     // At least min_pairs used.
};

// k and s from the registered pairs, r_yaw = k d + s dpsi for the odometry's distance d and
// the registered heading change dpsi of each pair (side_velocity_per_speed_rad left 0). s: self-calibration
// cannot see a common scaling of the radars' positions either (omega r_j stays the same with
// r_j (1 + s) and omega / (1 + s)).
OdometryDriftEstimate EstimateOdometryDrift(const std::vector<WindowPair>& pairs,
                                            const OdometryDriftOptions& options);

// delta cannot come from the registration: a common rotation of all radars rotates their
// detections with the odometry's direction of travel, so both agree. It comes from the vehicle
// model instead (paper Step 2's single-track model): the rear axle, the vehicle frame's origin,
// does not slide sideways when the car drives straight, so delta is the median of v_y / v_x
// over the cycles with v_x >= min_speed_mps and |omega| <= max_yaw_rate_radps. Returns 0 with
// fewer than min_samples such cycles.
struct SideVelocityOptions {
  double min_speed_mps = 3.0;
  double max_yaw_rate_radps = 0.02;
  int min_samples = 100;
};
double EstimateSideVelocityRatio(const std::vector<OdometrySample>& odometry, const SideVelocityOptions& options,
                                 int* samples_used = nullptr);

// The odometry twist (omega, v_x, v_y) corrected by a drift estimate: (omega - k v_x) / (1 + s),
// v_y - delta v_x.
Eigen::Vector3d CorrectTwist(const Eigen::Vector3d& omega_vx_vy, const OdometryDriftEstimate& drift);

}  // namespace rl::radar
