#pragma once

// Reads a drive's streams into the inputs of the graph localizer (localizer/slam): wheel and
// IMU twists, radar odometry twists (computed here with localizer/radar, or read from a file),
// GNSS fixes projected into the local frame m, radar features (computed or read) and lidar/camera
// landmark observations grouped by sensor and time. The sensor subset decides what is read.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/geodesy.h"
#include "common/status.h"
#include "localizer/app/registration_calibration.h"
#include "localizer/io/drive_log.h"
#include "localizer/radar/scan_registration.h"
#include "localizer/slam/slam_types.h"

namespace rl::app {

struct SensorSelection {
  bool radar = true, lidar = true, camera = true, wheel = true, imu = true, gnss = true;
  // "radar,lidar,camera,wheel,imu,gnss" (any subset, any order); "all".
  static StatusOr<SensorSelection> Parse(const std::string& list);
  std::string ToString() const;
};

struct RunInputOptions {
  std::string odometry_file;   // Radar odometry to use instead of computing it.
  std::string features_file;   // Radar features to use instead of computing them.
  double feature_window_s = 0.4;   // Paper Sec. III-C Step 1: 400 ms aggregation.
  double feature_stride_s = 0.4;   // Non-overlapping windows: no detection is used twice.
  // Paper Sec. III-B Step 3b offline against the radar odometry itself: the drive's inlier
  // detections calibrate the mountings and scale factors (relative to each other; a common
  // rotation stays at drive.json's), then odometry and features run with the result. Off: the
  // nominal mountings of drive.json.
  bool radar_self_calibration = true;
  // Step 3b's reference where the run uses both the wheel speed and the gyro (wheel, imu in
  // the sensor selection): them (radar/wheel_reference.h), which see the yaw-rate error k vx and
  // the common rotation that the radar odometry as its own reference cannot. Off: always the
  // radar odometry.
  bool radar_calibration_reference_wheel = true;
  // Without the wheel and gyro: the radar odometry corrected by the yaw-rate error k v_x and
  // side velocity delta v_x that the registration of aggregated windows a few metres apart
  // measures (radar/scan_registration.h). Off: the radar odometry as it is.
  bool radar_calibration_reference_registration = true;
  // Its rounds, pairs and estimators (window_s is replaced by feature_window_s).
  RegistrationCalibrationOptions registration;
  // A calibration file (rl-radar-calibration/1, from `localizer calibrate`, e.g. against the
  // vehicle's wheel speed and gyro) for the radar odometry and features instead of the
  // self-calibration; its time offset is applied to the scan stamps. Empty: none.
  std::string radar_calibration_file;
  // Floors on the radar odometry's 1-sigma: its covariance holds the detection noise only, not
  // the mounting and scale errors left after calibration (measured on the simulated city drives
  // after the registration or wheel reference: yaw rate 0.27-0.5 deg/s rms against the truth,
  // nearly white at 20 Hz: 0.1 deg of heading per 2 s; 0.012 rad/s let the landmarks turn the
  // heading 4.6 deg in 16 s).
  double radar_min_sigma_vx_mps = 0.03;
  double radar_min_sigma_vy_mps = 0.05;
  double radar_min_sigma_yaw_rate_radps = 0.004;
  // Threads for the radar feature extraction (paper Sec. III-C, one 400 ms window per task; the
  // windows are independent, so the features and their order do not depend on it). 0: as many
  // as the machine has cores, at most 2.
  int feature_threads = 0;
};

// Wall and CPU time of one phase of reading the inputs (run_summary.json "phases"). CPU is the
// process's (all threads), so a phase run on two threads shows CPU above wall.
struct PhaseTime {
  std::string name;
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

struct RunInputs {
  std::vector<slam::TwistSample> twists;            // Time-ordered, all sources.
  std::vector<slam::GnssMeasurement> gnss;
  std::vector<slam::ObservationBatch> batches;      // Time-ordered.
  std::vector<OdometrySample> radar_odometry;       // What the radar odometry produced.
  bool radar_odometry_computed = false;
  bool radar_features_computed = false;
  bool radar_calibrated = false;                    // Step 3b ran, or radar_calibration_file was read.
  // The registration reference's estimate of the self-calibrated odometry's errors, when used.
  std::vector<radar::OdometryDriftEstimate> radar_drift;  // One per round.
  int radar_features = 0;
  int landmark_observations = 0;
  std::vector<std::string> notes;                   // What was used, what was absent.
  double t_begin_s = 0.0, t_end_s = 0.0;
  std::vector<PhaseTime> phases;                    // In the order they ran.
};

StatusOr<RunInputs> LoadRunInputs(const io::DriveLog& log, const SensorSelection& sensors,
                                  const Projection& projection, const RunInputOptions& options,
                                  std::ostream& progress);

}  // namespace rl::app
