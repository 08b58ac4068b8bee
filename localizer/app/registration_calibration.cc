#include "localizer/app/registration_calibration.h"

#include <cmath>
#include <cstdio>

#include "localizer/eval/odometry_eval.h"

namespace rl::app {

void ApplyRadarMountings(const std::vector<radar::RadarSensor>& calibrated, DriveInfo* info,
                         radar::AggregationOptions* aggregation) {
  for (const radar::RadarSensor& r : calibrated) {
    for (SensorInfo& sensor : info->sensors) {
      if (sensor.id == r.id) sensor.T_vehicle_sensor = SE2(r.x_m, r.y_m, r.yaw_rad);
    }
    aggregation->corrections.push_back({r.id, r.alpha_doppler, r.alpha_azimuth, r.time_offset_s});
  }
}

Status RegistrationCalibrationOptions::Validate() const {
  if (rounds < 1 || lag_windows < 1 || !(window_s > 0.0)) {
    return InvalidArgumentError("registration calibration: rounds and lag_windows must be >= 1, window_s > 0");
  }
  RL_RETURN_IF_ERROR(registration.Validate());
  RL_RETURN_IF_ERROR(drift.Validate());
  if (!(min_side_velocity_rad >= 0.0)) {
    return InvalidArgumentError("registration calibration: min_side_velocity_rad must be >= 0");
  }
  if (!(side_velocity.min_speed_mps > 0.0) || !(side_velocity.max_yaw_rate_radps >= 0.0) ||
      side_velocity.min_samples < 1) {
    return InvalidArgumentError(
        "registration calibration: side velocity min_speed_mps must be > 0, max_yaw_rate_radps >= 0, "
        "min_samples >= 1");
  }
  return Status::Ok();
}

RegistrationCalibration CalibrateAgainstRegistration(const DriveInfo& info, const std::vector<RadarScan>& scans,
                                                     const std::vector<radar::RadarSensor>& sensors,
                                                     const std::vector<OdometrySample>& odometry,
                                                     const OdometryRunner& run_odometry,
                                                     const RegistrationCalibrationOptions& options) {
  RL_CHECK(options.Validate().ok());
  const radar::ScanRegistrationOptions& registration_options = options.registration;
  const radar::OdometryDriftOptions& drift_options = options.drift;
  RegistrationCalibration out;
  out.sensors = sensors;
  std::vector<OdometrySample> samples = odometry;
  for (int round = 0; round < options.rounds; ++round) {
    radar::AggregationOptions aggregation;
    aggregation.window_s = options.window_s;
    aggregation.stride_s = options.window_s;
    DriveInfo mounted = info;
    ApplyRadarMountings(out.sensors, &mounted, &aggregation);
    const std::vector<radar::WindowPair> pairs = radar::RegisterWindowPairs(
        scans, mounted, radar::MotionStream(samples), aggregation, options.lag_windows, registration_options);
    radar::OdometryDriftEstimate drift = radar::EstimateOdometryDrift(pairs, drift_options);
    int straight = 0;
    drift.side_velocity_per_speed_rad = radar::EstimateSideVelocityRatio(samples, options.side_velocity, &straight);
    char note[640];
    if (!drift.estimated) {
      std::snprintf(note, sizeof(note),
                    "radar: registration reference round %d not used: %d of %zu window pairs registered, %d "
                    "within the travel limits (at least %d needed)",
                    round + 1, drift.pairs_registered, pairs.size(), drift.pairs_used, drift_options.min_pairs);
      out.notes.push_back(note);
      return out;
    }
    char estimate[300];
    std::snprintf(estimate, sizeof(estimate),
                  "yaw-rate error k %+.5f +- %.5f rad/m, scale %+.4f +- %.4f%s (%d of %zu pairs), side velocity "
                  "delta %+.5f rad (%d straight cycles)",
                  drift.yaw_rate_per_speed_rad_per_m, drift.sigma_k_rad_per_m, drift.yaw_rate_scale_error,
                  drift.sigma_scale, drift.scale_estimated ? "" : " (too few turns)", drift.pairs_used, pairs.size(),
                  drift.side_velocity_per_speed_rad, straight);
    // Errors within 2 sigma of zero (delta: below min_side_velocity_rad) are not corrected; none
    // left: done.
    if (std::abs(drift.yaw_rate_per_speed_rad_per_m) < 2.0 * drift.sigma_k_rad_per_m) {
      drift.yaw_rate_per_speed_rad_per_m = 0.0;
    }
    if (std::abs(drift.yaw_rate_scale_error) < 2.0 * drift.sigma_scale) drift.yaw_rate_scale_error = 0.0;
    if (std::abs(drift.side_velocity_per_speed_rad) < options.min_side_velocity_rad) {
      drift.side_velocity_per_speed_rad = 0.0;
    }
    if (drift.yaw_rate_per_speed_rad_per_m == 0.0 && drift.yaw_rate_scale_error == 0.0 &&
        drift.side_velocity_per_speed_rad == 0.0) {
      std::snprintf(note, sizeof(note), "radar: registration reference round %d: no error beyond 2 sigma: %s",
                    round + 1, estimate);
      out.notes.push_back(note);
      return out;
    }
    radar::RadarOdometryOptions selection_options;
    selection_options.ego_motion.refine_threshold_sigmas = 0.0;
    radar::ScanCalibrationOptions scan_options;
    scan_options.rounds = 1;  // The inliers of the mountings of the round before.
    scan_options.keep_common_doppler_scale = true;
    radar::CalibrationOptions calibration_options;
    calibration_options.max_time_offset_s = 0.0;  // The reference runs on the radars' own clock.
    const radar::Calibration calibration = radar::CalibrateScansAgainstReference(
        scans, out.sensors, selection_options,
        [&](Timestamp t) -> std::optional<Eigen::Vector3d> {
          const std::optional<Eigen::Vector3d> m = eval::InterpolateOdometry(samples, t);
          if (!m) return std::nullopt;
          return radar::CorrectTwist(*m, drift);
        },
        calibration_options, scan_options);
    out.sensors = calibration.Apply(out.sensors);
    out.calibration = calibration;
    samples = run_odometry(out.sensors);
    out.applied.push_back(drift);
    std::snprintf(note, sizeof(note),
                  "radar: mountings calibrated against the registered windows (Step 3b), round %d: %s; corrected: "
                  "k %+.5f rad/m, scale %+.4f, delta %+.5f rad",
                  round + 1, estimate, drift.yaw_rate_per_speed_rad_per_m, drift.yaw_rate_scale_error,
                  drift.side_velocity_per_speed_rad);
    out.notes.push_back(note);
  }
  return out;
}

}  // namespace rl::app
