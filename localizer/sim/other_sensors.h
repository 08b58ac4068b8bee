#pragma once

// Lidar landmarks, camera lane markings, wheel odometry, gyro and GNSS.
//   lidar:  poles, trees and corners as points (class known, no id), visible parts of walls,
//           fences, curbs and guard rails as segments, from a 360 degree ray fan with occlusion;
//   camera: lane-marking segments clipped to the camera's field of view ahead;
//   wheel:  rear-axle speed with a scale error and noise;
//   imu:    yaw rate with a slowly varying bias, accelerations;
//   gnss:   fixes with a slowly varying (Gauss-Markov) error and urban multipath jumps during
//           which the claimed sigma_h stays too small.

#include <vector>

#include "common/drive_data.h"
#include "localizer/sim/rng.h"
#include "localizer/sim/scene.h"
#include "localizer/sim/trajectory.h"
#include "localizer/sim/vehicle.h"

namespace rl::sim {

struct LidarOptions {
  double rate_hz = 10.0;
  double fan_step_rad = 0.0175;    // 1 degree between rays for line extraction.
  double point_detection_p = 0.9;
  double sigma_point_m = 0.05;
  double sigma_line_m = 0.05;
  int min_line_rays = 3;           // A visible wall part needs this many consecutive hits.
};

struct CameraOptions {
  double rate_hz = 10.0;
  double sigma_m = 0.10;
  double min_segment_m = 1.0;
};

struct OdometryOptions {
  double wheel_rate_hz = 50.0;
  double wheel_scale_error = 0.012;     // speed_measured = (1 + e) * speed (e drawn +-).
  double wheel_sigma_mps = 0.02;
  double imu_rate_hz = 100.0;
  double gyro_bias_radps = 0.003;       // Constant part, random sign.
  double gyro_bias_walk_sigma_radps = 0.001, gyro_bias_tau_s = 300.0;
  double gyro_sigma_radps = 0.002;
  double accel_sigma_mps2 = 0.05;
};

struct GnssOptions {
  double rate_hz = 5.0;            // 1-10 Hz.
  double error_sigma_m = 1.0;      // Slowly varying error per axis...
  double error_tau_s = 60.0;       // ...with this correlation time.
  double white_sigma_m = 0.3;
  double claimed_sigma_m = 1.2;    // What the receiver writes as sigma_h.
  double multipath_per_min = 1.0;  // Urban multipath episodes...
  double multipath_min_m = 4.0, multipath_max_m = 15.0;  // ...of this offset...
  double multipath_min_s = 3.0, multipath_max_s = 20.0;  // ...lasting this long.
};

void SimulateLidarFrame(const Scene& scene, const VehicleState& state, const SensorInfo& lidar,
                        double max_range_m, const LidarOptions& options, Rng* rng,
                        std::vector<LandmarkObservation>* out);

void SimulateCameraFrame(const World& world, const VehicleState& state, const SensorInfo& camera,
                         double max_range_m, double fov_rad, const CameraOptions& options, Rng* rng,
                         std::vector<LandmarkObservation>* out);

void SimulateOdometry(const Trajectory& trajectory, double duration_s, const OdometryOptions& options,
                      uint64_t seed, std::vector<WheelSample>* wheel, std::vector<ImuSample>* imu);

// GNSS fixes as positions in frame m (the app converts them to WGS84) with the claimed sigma.
struct GnssFixLocal {
  double t_s = 0.0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double sigma_h_m = 1.0;
};
std::vector<GnssFixLocal> SimulateGnss(const Trajectory& trajectory, double duration_s,
                                       const SensorInfo& antenna, const GnssOptions& options,
                                       uint64_t seed);

}  // namespace rl::sim
