#pragma once

// Synthetic drives for the graph tests and benchmarks: a stadium-shaped loop through a street
// of poles and walls, with wheel/IMU twist, GNSS fixes and radar-like point and line
// observations generated from the truth with fixed seeds.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/landmark_map.h"
#include "localizer/slam/graph_localizer.h"
#include "localizer/slam/slam_types.h"

namespace rl::testing {

struct SlamSceneOptions {
  uint32_t seed = 1;
  double duration_s = 60.0;
  double speed_mps = 8.0;
  double straight_m = 120.0;         // Length of each straight of the stadium loop.
  double turn_radius_m = 25.0;
  double pole_spacing_m = 12.0;
  double pole_offset_m = 6.0;        // Lateral offset of the pole rows from the path.
  double pole_jitter_m = 0.0;        // Uniform +- jitter of each pole (along and across): breaks the
                                     // regular spacing that makes a global alignment ambiguous.
  double wall_offset_m = 11.0;       // Walls along the straights.
  double sensor_range_m = 40.0;
  double detection_probability = 0.85;
  double point_sigma_m = 0.15;
  double line_sigma_m = 0.10;
  double observation_rate_hz = 10.0;
  double wheel_rate_hz = 50.0;
  double wheel_scale_error = 0.01;   // Speed reads 1 % high.
  double wheel_sigma_mps = 0.03;
  double imu_bias_radps = 0.003;
  double imu_sigma_radps = 0.004;
  double gnss_rate_hz = 1.0;
  double gnss_sigma_m = 1.0;
  bool with_lines = true;
  // A position jump of the truth (kidnap) that the odometry does not see.
  std::optional<double> jump_at_s;
  Eigen::Vector2d jump_m = Eigen::Vector2d(15.0, 0.0);
};

struct SlamScene {
  std::vector<TruthSample> truth;                  // 100 Hz.
  std::vector<LocalMapLandmark> map;               // Poles (Points) and walls (LineStrings).
  std::vector<slam::TwistSample> twists;           // Wheel speed and IMU yaw rate.
  std::vector<slam::GnssMeasurement> gnss;
  std::vector<slam::ObservationBatch> observations;  // Radar-like, no classes, no ids.
};

SlamScene MakeStadiumScene(const SlamSceneOptions& options);

// A wheel sample of a vehicle standing still (zero speed and yaw rate) at t.
slam::TwistSample StandingStillTwist(Timestamp t);

// The truth interpolated at t.
SE2 TruthAt(const SlamScene& scene, Timestamp t);

// Feeds a scene into a localizer in time order, updating at every observation batch and at
// `update_rate_hz`; returns the graph poses with their absolute errors against the truth.
struct SceneRunResult {
  std::vector<slam::PoseWithCovariance> poses;
  std::vector<double> position_errors_m;
  double max_error_m = 0.0;
  double median_error_m = 0.0;
  double p68_error_m = 0.0;
};
SceneRunResult RunScene(const SlamScene& scene, slam::GraphLocalizer* localizer, bool use_gnss,
                        bool use_observations, bool use_twists, double update_rate_hz = 10.0);

}  // namespace rl::testing
