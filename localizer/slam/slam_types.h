#pragma once

// Inputs and states of the graph-based localizer (paper Sec. III-A). Plain data only.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/landmark_class.h"
#include "common/se2.h"
#include "common/time.h"

namespace rl::slam {

// Where a measurement came from. Decides the default noise and the map classes it may match.
enum class MeasurementSource { kRadar, kLidar, kCamera, kWheel, kImu, kGnss, kOther };
std::string_view MeasurementSourceName(MeasurementSource s);

// A motion measurement of the vehicle frame, expressed in the vehicle frame. Any component may
// be absent (a wheel sensor measures vx, an IMU the yaw rate, the radar odometry all three).
struct TwistSample {
  Timestamp t;
  MeasurementSource source = MeasurementSource::kWheel;
  std::optional<double> vx_mps;
  std::optional<double> vy_mps;
  std::optional<double> yaw_rate_radps;
  // 1-sigma of each component; <= 0 means "use the localizer's default for this source".
  double sigma_vx_mps = 0.0;
  double sigma_vy_mps = 0.0;
  double sigma_yaw_rate_radps = 0.0;
};

// A GNSS fix already projected into the local map frame m.
struct GnssMeasurement {
  Timestamp t;
  Eigen::Vector2d position_in_map = Eigen::Vector2d::Zero();  // Antenna position (m).
  double sigma_m = 0.0;                 // As the receiver claims it; <= 0: localizer default.
  Eigen::Vector2d antenna_in_vehicle = Eigen::Vector2d::Zero();
};

// One landmark observation in the vehicle frame at its time (landmarks.csv row or a radar
// feature). Points use p0; lines are the segment p0-p1.
struct Observation {
  ObservationKind kind = ObservationKind::kPoint;
  Eigen::Vector2d p0_in_vehicle = Eigen::Vector2d::Zero();
  Eigen::Vector2d p1_in_vehicle = Eigen::Vector2d::Zero();
  double sigma_m = 0.0;                 // <= 0: localizer default for the source.
  std::optional<LandmarkClass> landmark_class;  // When the sensor knows it.
  std::optional<std::string> id;        // Identity read by the sensor (barcode), = map id.
};

// All observations of one sensor at one time.
struct ObservationBatch {
  Timestamp t;
  MeasurementSource source = MeasurementSource::kRadar;
  std::vector<Observation> observations;
};

// Index of a landmark state; stable for the life of the localizer.
using LandmarkStateId = int64_t;

// A landmark state x^l: a point (east, north) or an infinite line n(theta) . p = d with
// theta the normal angle in m, plus the extent observed along it (s = t(theta) . p, t the
// direction, t = n rotated by +90 degrees).
struct LandmarkState {
  LandmarkStateId id = 0;
  ObservationKind kind = ObservationKind::kPoint;
  std::optional<LandmarkClass> landmark_class;   // Known class, or nullopt (radar).
  MeasurementSource first_source = MeasurementSource::kRadar;
  std::optional<std::string> sensor_id;          // Identity read by a sensor.
  Eigen::Vector2d value = Eigen::Vector2d::Zero();  // Point: (e, n). Line: (theta_rad, d_m).
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // Approximate, for gating.
  double extent_min_m = 0.0, extent_max_m = 0.0;            // Lines only: along-line extent.
  int num_observations = 0;
  Timestamp first_seen, last_seen;
  std::optional<std::string> map_id;             // The map landmark it is associated to.
  bool in_graph = false;                         // Has a parameter block in the window.
};

// A pose estimate of the vehicle frame in m with its covariance (east, north, yaw).
struct PoseWithCovariance {
  Timestamp t;
  SE2 T_map_vehicle;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// Line helpers for the (theta, d) parameterisation.
inline Eigen::Vector2d LineNormal(double theta_rad) { return {std::cos(theta_rad), std::sin(theta_rad)}; }
inline Eigen::Vector2d LineDirection(double theta_rad) { return {-std::sin(theta_rad), std::cos(theta_rad)}; }
// (theta, d) of the infinite line through a and b (a != b).
Eigen::Vector2d LineFromSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b);
// End points of the extent of a line landmark.
std::pair<Eigen::Vector2d, Eigen::Vector2d> LineExtentEndpoints(const LandmarkState& line);

}  // namespace rl::slam
