#pragma once

// Step 3b of the paper's Sec. III-B: calibration of every radar's mounting (beta_j, x_j, y_j) and
// scale factors (alpha_vD, alpha_thetaS) from a reference ego-motion, which is either a
// reference system (truth.csv) or the radar odometry itself.
//
// Model, per static detection (theta^S, v^D) of radar j seen while the vehicle moves with the
// reference (omega, vx, vy) at the scan time T_j:
//   -alpha_vD v^D = cos(theta) (vx - omega y_j) + sin(theta) (vy + omega x_j),
//   theta = beta_j + alpha_thetaS theta^S,
// i.e. one row of Eq. (odo_overall) solved for the sensor parameters instead of the motion.
//
// Observability: beta_j and alpha_vD need motion only; alpha_thetaS needs detections spread
// over the field of view; the position (x_j, y_j) enters only through omega x_j and omega y_j,
// so it needs yaw rate (the paper: "only ... in driving situations with a finite yaw rate").
// Parameters without enough excitation are held at their prior value and reported as such.
// With the radar odometry as reference, a rotation of all mountings by one common angle and a
// common Doppler scale only rotate and scale the estimated motion: these two directions are not
// observable and are held by the priors (the nominal mounting's mean is kept).
//
//  Online: every scan gives one small estimate; the per-parameter median of all of them is the
//          calibration ("collected in a median filter").
//  Offline: the inlier detections of the whole drive (minus the cycles Step 4a flagged) go into
//          one Ceres problem over all radars with a robust loss.

#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/ids.h"
#include "common/status.h"
#include "common/time.h"
#include "localizer/radar/ego_motion.h"
#include "localizer/radar/ego_motion_tracker.h"

namespace rl::radar {

// The static detections of one scan with the reference motion at the scan time.
struct CalibrationObservation {
  SensorId sensor;
  Timestamp t;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();  // (omega, vx, vy) at t.
  std::vector<Eigen::Vector2d> azimuth_doppler;      // (theta^S rad, v^D m/s) per detection.
};

struct CalibrationOptions {
  // Excitation needed before a parameter is estimated (else held at its prior).
  double min_yaw_rate_for_position_radps = 0.05;  // rms omega over the data (offline) or
                                                  // |omega| of the scan (online).
  double min_azimuth_spread_rad = 0.2;            // Std of theta^S for alpha_thetaS.
  int min_detections_per_scan = 8;                // Online: smaller scans are skipped.
  int max_detections_per_sensor = 20000;          // Offline: evenly thinned beyond this.
  // Priors (1-sigma) towards the initial value: they fix the gauge of the radar reference and
  // keep parameters without excitation in place; weak against thousands of detections.
  double prior_yaw_rad = 0.05;
  double prior_position_m = 0.3;
  double prior_alpha = 0.1;
  double huber_sigmas = 2.0;     // Robust loss on the normalised residual (offline).
  int online_window = 5000;      // Per-scan estimates kept by the median filter.
  int max_iterations = 50;       // Ceres iterations (offline).
  // Time offset of the radars' stamps against the reference (offline, reference system only):
  // the reference's clock and the radars' may differ by a latency, which turns every
  // acceleration into a Doppler residual and drags the mounting estimate. Searched on a grid of
  // time_offset_step_s within +-max_time_offset_s (then refined by a parabola), common to all
  // radars; 0 disables the search.
  double max_time_offset_s = 0.3;
  double time_offset_step_s = 0.005;
  int time_offset_rounds = 2;    // Alternations of offset search and mounting calibration.
  Status Validate() const;
};

struct SensorCalibration {
  RadarSensor sensor;              // Calibrated mounting and scale factors.
  bool yaw_estimated = false;
  bool position_estimated = false;
  bool alpha_doppler_estimated = false;
  bool alpha_azimuth_estimated = false;
  int num_detections = 0;          // Offline: detections used; online: per-scan estimates.
  double residual_rms_mps = 0.0;   // Of the Doppler residual after calibration.
};

struct Calibration {
  std::string reference;           // "truth" or "radar" (or what the caller names).
  std::vector<SensorCalibration> sensors;
  // The calibrated sensors, in the order of `initial` (sensors without a calibration keep theirs).
  std::vector<RadarSensor> Apply(const std::vector<RadarSensor>& initial) const;
};

// The common time offset s of the radars against a reference motion: the shift of the scan
// stamps (t -> t + s) that minimises the truncated quadratic Doppler cost of all observations
// (their `t` the radars' own stamps, their `motion` ignored) under `sensors`' mountings, with
// the reference evaluated at t + s. The truncation is 3 robust standard deviations of the
// residuals at s = 0. Returns 0 when the reference covers no observation.
struct TimeOffsetEstimate {
  double time_offset_s = 0.0;
  double rms_at_zero_mps = 0.0;   // Rms of the kept residuals at s = 0 and at the estimate.
  double rms_mps = 0.0;
  int num_detections = 0;
  bool estimated = false;
};
TimeOffsetEstimate EstimateTimeOffset(
    const std::vector<CalibrationObservation>& observations,
    const std::vector<RadarSensor>& sensors,
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    const CalibrationOptions& options);

// Offline calibration against a reference system with the time offset: alternately the offset
// (EstimateTimeOffset) and the mountings (CalibrateOffline at the shifted stamps), for
// options.time_offset_rounds rounds. `observations` carry the radars' own stamps. The offset
// is written into every sensor's time_offset_s; `offset` (optional) receives the last search.
Calibration CalibrateOfflineAgainstReference(
    const std::vector<CalibrationObservation>& observations,
    const std::vector<RadarSensor>& initial,
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    const CalibrationOptions& options, TimeOffsetEstimate* offset = nullptr);

// Scales every alpha_doppler of `calibration` by one factor, the median over the radars of
// calibrated / nominal, so that the radars' common Doppler scale stays `nominal`'s and a
// reference's speed scale error (a wheel's) does not enter it.
void RenormaliseDopplerScale(const std::vector<RadarSensor>& nominal, Calibration* calibration);

// Step 3b against a reference system from the raw scans (`localizer calibrate --reference
// truth|wheel`, and `localizer run` with the wheel speed and gyro): `rounds` times, the radar
// odometry (`odometry_options`) with the mountings of the round before (first: `initial`; scan
// stamps as recorded) selects the static detections (its inliers: a band around the motion of
// wrong mountings cuts their residuals asymmetrically, hence the rounds), and
// CalibrateOfflineAgainstReference calibrates them, the time offset searched anew.
// `keep_common_doppler_scale`: RenormaliseDopplerScale after each round. `offset` and
// `observations` (both optional) receive the last round's search and observations, the latter
// with the reference motion at their shifted stamps.
struct ScanCalibrationOptions {
  int rounds = 2;
  bool keep_common_doppler_scale = false;
};
Calibration CalibrateScansAgainstReference(
    const std::vector<RadarScan>& scans, const std::vector<RadarSensor>& initial,
    const RadarOdometryOptions& odometry_options,
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    const CalibrationOptions& options, const ScanCalibrationOptions& scan_options,
    TimeOffsetEstimate* offset = nullptr, std::vector<CalibrationObservation>* observations = nullptr);

// One scan's estimate (the online path's per-cycle step). Returns false when the scan is too
// small or the problem does not converge.
bool CalibrateScan(const CalibrationObservation& observation, const RadarSensor& initial,
                   const CalibrationOptions& options, SensorCalibration* out);

// The online path: per-scan estimates into a median filter.
class OnlineCalibration {
 public:
  OnlineCalibration(std::vector<RadarSensor> initial, CalibrationOptions options);
  void Add(const CalibrationObservation& observation);
  // Per-parameter medians; sensors without estimates keep the initial values.
  Calibration Current() const;
  int num_estimates(SensorId id) const;

 private:
  struct Buffers {
    std::vector<double> yaw, x, y, alpha_doppler, alpha_azimuth;
  };
  std::vector<RadarSensor> initial_;
  CalibrationOptions options_;
  std::vector<Buffers> buffers_;  // Parallel to initial_.
};

// The offline path: all observations together, all radars in one problem.
Calibration CalibrateOffline(const std::vector<CalibrationObservation>& observations,
                             const std::vector<RadarSensor>& initial,
                             const CalibrationOptions& options);

// The inlier detections of an accepted cycle (status ok), one observation per scan of the
// window; a scan already in `out` (windows overlap) is not added twice. Motion is left zero:
// set it with SetReferenceMotion.
void AppendCalibrationObservations(const OdometryCycle& cycle,
                                   std::vector<CalibrationObservation>* out);

// Sets every observation's motion from `reference` at its scan time; observations without a
// reference (outside the reference's time span) are removed.
void SetReferenceMotion(
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    std::vector<CalibrationObservation>* observations);

}  // namespace rl::radar
