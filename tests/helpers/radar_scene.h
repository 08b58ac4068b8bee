#pragma once

// Synthetic radar scenes with known ego-motion for the odometry and calibration tests and the
// benchmark: radars at known (true) mountings, static detections whose Doppler follows the
// drive-log model exactly, Gaussian noise on azimuth and Doppler, and movers as outliers.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "localizer/radar/ego_motion.h"
#include "localizer/radar/ego_motion_tracker.h"

namespace rl::testing {

// Ego-motion (omega_radps, vx_mps, vy_mps) with constant rates of change from t0.
struct SceneMotion {
  double t0_s = 0.0;
  Eigen::Vector3d motion0 = Eigen::Vector3d(0.1, 10.0, 0.0);
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();  // rad/s^2, m/s^2, m/s^2.
  Eigen::Vector3d MotionAt(double t_s) const { return motion0 + rate * (t_s - t0_s); }
};

// The car of the paper's Fig. 3: six short range radars, at the four corners and the two sides
// (radar 1 front right corner, 2 front left, 3 left side, 4 rear left, 5 rear right, 6 right
// side); `count` < 6 takes the first `count` of the order 1, 4, 2, 5, 3, 6 (diagonal pairs first).
std::vector<radar::RadarSensor> StandardCarRadars(int count);

struct RadarSceneOptions {
  int detections_per_scan = 150;
  double fov_rad = 2.6;                 // +-75 deg around the boresight.
  double doppler_noise_mps = 0.03;      // Noise the scene adds (1-sigma).
  double azimuth_noise_rad = 0.0087;
  double outlier_ratio = 0.0;           // Share of detections on movers.
  int movers_per_scan = 2;              // Outliers come from this many rigid movers.
  double scan_period_s = 1.0 / 13.5;
  bool synchronised = false;            // false: each radar has its own time offset.
  uint64_t seed = 1;
};

struct SyntheticDrive {
  std::vector<radar::RadarSensor> nominal;  // What drive.json would say.
  std::vector<radar::RadarSensor> truth;    // The mountings the scans were made with.
  std::vector<RadarScan> scans;             // Time-sorted.
  SceneMotion motion;
};

// Scans of every true radar over [t_start, t_end).
SyntheticDrive MakeSyntheticDrive(const std::vector<radar::RadarSensor>& nominal,
                                  const std::vector<radar::RadarSensor>& truth,
                                  const SceneMotion& motion, const RadarSceneOptions& options,
                                  double t_start_s, double t_end_s);

// One scan of `sensor` at t (true mounting), deterministic for (options.seed, sensor, t).
RadarScan MakeScan(const radar::RadarSensor& sensor, double t_s, const SceneMotion& motion,
                   const RadarSceneOptions& options, uint64_t stream);

// The odometry over a synthetic drive: every cycle from the first full window to the end.
struct CycleOutcome {
  double t_s = 0.0;
  OdometryStatus status = OdometryStatus::kFailed;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  radar::EgoMotion raw;
  int num_scans = 0;
};
std::vector<CycleOutcome> RunOdometry(const SyntheticDrive& drive,
                                      const radar::RadarOdometryOptions& options,
                                      const std::vector<radar::RadarSensor>& sensors);

}  // namespace rl::testing
