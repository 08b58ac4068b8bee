#pragma once

// Step 3b (paper Sec. III-B) against the registered windows (localizer/radar/scan_registration.h):
// the rounds of `localizer run` with radar but without the wheel and gyro, and of `localizer
// calibrate --reference registration`. Each round registers the aggregated windows with the
// current odometry, estimates its yaw-rate error k v_x and scale error s (registration) and side
// velocity delta v_x (vehicle model), and calibrates the mountings against the odometry
// corrected by them; errors within 2 sigma of zero (delta: below a floor) are not corrected, and
// a round with none left (or with too few registered pairs) ends the rounds.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/radar/aggregation.h"
#include "localizer/radar/calibration.h"
#include "localizer/radar/ego_motion.h"
#include "localizer/radar/scan_registration.h"

namespace rl::app {

// The drive's radars with calibrated mountings (DriveInfo) and scale factors (aggregation).
void ApplyRadarMountings(const std::vector<radar::RadarSensor>& calibrated, DriveInfo* info,
                         radar::AggregationOptions* aggregation);

struct RegistrationCalibrationOptions {
  int rounds = 3;
  int lag_windows = 2;     // Pairs: each window and the one this many strides before.
  double window_s = 0.4;   // Aggregation window and stride (paper Sec. III-C Step 1).
  radar::ScanRegistrationOptions registration;
  radar::OdometryDriftOptions drift;
  radar::SideVelocityOptions side_velocity;
  // A side velocity ratio delta below this is not corrected (2e-4 rad: 2 cm across per 100 m);
  // the median of thousands of cycles has no useful 2-sigma test (its sigma is far smaller).
  double min_side_velocity_rad = 2e-4;

  Status Validate() const;
};

struct RegistrationCalibration {
  std::vector<radar::RadarSensor> sensors;                 // After the last round.
  std::optional<radar::Calibration> calibration;           // Of the last round that calibrated.
  std::vector<radar::OdometryDriftEstimate> applied;       // Corrections of the rounds that calibrated.
  std::vector<std::string> notes;                          // One a round, with the raw estimates.
};

// `odometry` is the radar odometry with `sensors`; `run_odometry` computes it for other
// mountings (called after every calibrating round, so that its last result belongs to the
// returned sensors).
using OdometryRunner = std::function<std::vector<OdometrySample>(const std::vector<radar::RadarSensor>&)>;
RegistrationCalibration CalibrateAgainstRegistration(const DriveInfo& info, const std::vector<RadarScan>& scans,
                                                     const std::vector<radar::RadarSensor>& sensors,
                                                     const std::vector<OdometrySample>& odometry,
                                                     const OdometryRunner& run_odometry,
                                                     const RegistrationCalibrationOptions& options);

}  // namespace rl::app
