#pragma once

// The radar odometry as a stream: scans in, one ego-motion per output cycle out (20 Hz by
// default), with Step 4a of the paper's Sec. III-B: every result is checked against a regression
// over the previous results; an implausible result (or none) is replaced by the regression's
// prediction and flagged `predicted`. Steps 1-3a are EstimateEgoMotion (ego_motion.h).
//
// Cycle k ends at t_k; its window is (t_k - window_s, t_k], holding the latest scan of every
// radar, and its result is stamped T_odo, where the time sync of Step 1 moves all scans to: the
// middle of the window, t_k - window_s / 2, or with stamp_at_detection_mean the middle of the
// window's detections in time (their mean scan time).

#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/radar/ego_motion.h"

namespace rl::radar {

struct RadarOdometryOptions {
  enum class Method { kKellner, kNaive };
  Method method = Method::kKellner;  // kNaive: the baseline (no sync, gate, ODR, prediction).
  double output_rate_hz = 20.0;      // The radars' rate in the paper and its output rate.
  double window_s = 0.1;             // Must exceed the longest scan period (13.5 Hz radars:
                                     // 74 ms), or a radar drops out of some cycles.
  // T_odo at the mean scan time of the window's detections instead of the window's middle. The
  // latest scan of a 13-20 Hz radar lies on average half a scan period before t_k, so the
  // detections' mean is 20 ms after the window's middle; the time sync moves each scan to T_odo
  // with rates extrapolated from the last cycles, which lag a changing yaw rate, so a result
  // stamped at the window's middle led the truth by about that much (city 104: 10-20 ms, std of
  // the yaw rate 0.50 deg/s at the stamp, 0.41 read 20 ms later). At the detections' mean the
  // sync moves the scans both ways by less. The stamps are then no longer on the 20 Hz grid
  // (within the window, increasing). Off by default: with it the all-sensor localization of city
  // 102 was lost (radar README), although the odometry itself was better on every drive.
  bool stamp_at_detection_mean = false;
  EgoMotionOptions ego_motion;
  NaiveEgoMotionOptions naive;
  // Step 4a. The regression over the previous accepted results is a constant-acceleration
  // line; a result is an outlier when it departs from that line by more than a vehicle can
  // depart from constant acceleration in the elapsed time dt (jerk limits: 0.5 jerk dt^2), plus
  // a floor, plus this many standard deviations of prediction and result. Jerk rather than
  // acceleration: with acceleration limits a mover that takes over the scene passes within a
  // few cycles; a braking car's jerk reaches about 10 m/s^3.
  int regression_cycles = 10;        // Accepted results in the regression (0.5 s at 20 Hz);
                                     // also the time sync's rates (Step 1).
  int min_cycles_for_rate = 5;       // Fewer accepted results: no slope (constant motion).
  double max_longitudinal_jerk_mps3 = 10.0;
  double max_lateral_jerk_mps3 = 5.0;
  double max_yaw_jerk_radps3 = 3.0;
  double outlier_sigmas = 5.0;
  double outlier_margin_mps = 0.15;     // Floor of the velocity bound (noise of one cycle).
  double outlier_margin_radps = 0.02;   // Floor of the yaw-rate bound (1.1 deg/s).
  double max_prediction_s = 3.0;     // After this long on predictions alone, the next result is
                                     // accepted as it is (re-initialisation), or the cycle fails.
  // Addition to the paper's Step 4a: a rejected (or failed) window is solved once more on the
  // detections around the prediction (EstimateEgoMotionAround); when at least
  // min_reselected_inliers of them from two radars agree and the result passes the same
  // outlier test, it is the cycle's result (status ok, `reselected`), else the prediction is.
  // Without it a mover that fills the scene for longer than max_prediction_s (a crossing
  // tractor-trailer) becomes the re-initialised motion.
  bool reselect_around_prediction = true;
  int min_reselected_inliers = 15;
  double max_rate_extrapolation_s = 0.5;  // Predictions extrapolate the regression line this far
                                          // past the last accepted result, then hold it: a
                                          // slope from 0.5 s of data is too noisy for longer.
  Status Validate() const;
};

struct OdometryCycle {
  Timestamp t;                       // T_odo.
  OdometryStatus status = OdometryStatus::kFailed;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();  // Output (omega, vx, vy).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  EgoMotion raw;                     // Steps 1-3a as computed, before Step 4a.
  bool raw_rejected = false;         // Step 4a rejected a converged raw result.
  bool reselected = false;           // The result is Step 4a's re-selection around the
                                     // prediction (raw: the rejected window solution).
  int num_scans = 0;                 // Scans in the window.
  std::vector<ScanInput> window;     // The window's scans (valid until the next AddScan).
  std::vector<InlierRef> inliers;    // Detections of the window used by the ODR.
};

// The cycle as a row of odometry.csv (motion of v expressed in v).
inline OdometrySample ToOdometrySample(const OdometryCycle& c) {
  OdometrySample s;
  s.t = c.t;
  s.yaw_rate_radps = c.motion[0];
  s.vx_mps = c.motion[1];
  s.vy_mps = c.motion[2];
  s.status = c.status;
  return s;
}

// Statistics of the input checks.
struct ScanCheckCounts {
  int scans_accepted = 0;
  int unknown_sensor = 0;
  int empty = 0;
  int time_backwards = 0;
  int non_finite_detections = 0;
};

class RadarOdometry {
 public:
  RadarOdometry(std::vector<RadarSensor> sensors, RadarOdometryOptions options);

  // Adds one scan. Bad input is reported and skipped, never fatal: a sensor id that is not a
  // radar of drive.json, an empty scan, a scan time not after the sensor's previous one (the
  // scan is skipped) and non-finite values (those detections are dropped, the rest is kept)
  // return a non-OK Status that says which.
  Status AddScan(const RadarScan& scan);

  // Computes the cycle that ends at t_end (call with increasing t_end, after adding every scan
  // up to t_end). The first cycle time is FirstCycleEnd() and then every 1/output_rate_hz.
  OdometryCycle ComputeCycle(Timestamp t_end);

  const std::vector<RadarSensor>& sensors() const { return sensors_; }
  // Replaces the mounting and scale factors (Step 3b); ids must match.
  void SetSensors(std::vector<RadarSensor> sensors);
  const ScanCheckCounts& check_counts() const { return counts_; }

 private:
  struct Accepted {
    Timestamp t;
    Eigen::Vector3d motion;
  };
  std::optional<MotionPrior> Prior(Timestamp t) const;
  // Regression (linear in time) over the accepted results, evaluated at t; also returns the
  // rates and the rms residual of the fit.
  // `sd` is the standard deviation of the regression's value at t (residual scatter and the
  // uncertainty of the line's level and slope).
  bool Regress(Timestamp t, Eigen::Vector3d* value, Eigen::Vector3d* rate,
               Eigen::Vector3d* sd) const;

  std::vector<RadarSensor> sensors_;
  std::vector<RadarSensor> nominal_sensors_;  // For the naive baseline: no calibration.
  RadarOdometryOptions options_;
  std::map<int, std::deque<RadarScan>> scans_;  // Per sensor id, the latest few.
  std::deque<Accepted> accepted_;
  std::deque<double> noise_scales_;  // Of the last accepted cycles whose scale was not limited.
  double predicting_since_s_ = -1.0;  // T_odo of the first predicted cycle in a row, or -1.
  std::optional<Timestamp> last_t_odo_;  // Stamp of the last cycle (stamp_at_detection_mean).
  ScanCheckCounts counts_;
  EgoMotionWorkspace workspace_;  // Buffers of Steps 1-3a, reused from cycle to cycle.
};

// Runs `odometry` over time-sorted scans at its output rate, from the first full window to
// the last scan, and hands every cycle to `on_cycle` (its window is valid during the call).
// Scans that AddScan rejects are reported through `on_issue` (may be empty) and skipped.
void RunOverScans(RadarOdometry* odometry, const std::vector<RadarScan>& scans,
                  const RadarOdometryOptions& options,
                  const std::function<void(const OdometryCycle&)>& on_cycle,
                  const std::function<void(const Status&)>& on_issue);

}  // namespace rl::radar
