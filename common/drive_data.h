#pragma once

// Plain data of a drive, as the drive-log format (rl-drive/1) defines it. No I/O here:
// localizer/io reads and writes these; the pure modules (radar, slam, sim) compute on them.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/geodesy.h"
#include "common/ids.h"
#include "common/landmark_class.h"
#include "common/se2.h"
#include "common/time.h"

namespace rl {

enum class SensorType { kRadar, kLidar, kCamera, kGnss, kWheel, kImu, kOther };
std::string_view SensorTypeName(SensorType t);
std::optional<SensorType> ParseSensorType(std::string_view name);

// One sensor of drive.json. The mounting is the nominal calibration, in the vehicle frame.
struct SensorInfo {
  SensorId id;
  SensorType type = SensorType::kOther;
  std::string type_name;           // As written in drive.json (kept for unknown types).
  SE2 T_vehicle_sensor;            // x, y (m), yaw (rad) of the sensor in the vehicle frame.
  // Radar/lidar fields; absent in drive.json -> nullopt.
  std::optional<double> fov_rad;
  std::optional<double> max_range_m;
  std::optional<double> sigma_range_m;
  std::optional<double> sigma_azimuth_rad;
  std::optional<double> sigma_doppler_mps;
};

struct VehicleInfo {
  std::string kind = "car";        // "car", "truck", "robot", ...
  std::optional<double> wheelbase_m;
};

// drive.json.
struct DriveInfo {
  std::string format = "rl-drive/1";
  std::string name;
  LatLon origin;                   // Origin of the local map frame m.
  VehicleInfo vehicle;
  std::vector<SensorInfo> sensors;
  std::optional<std::string> map;  // Path of the prior map, relative to the drive folder.

  const SensorInfo* FindSensor(SensorId id) const {
    for (const auto& s : sensors) {
      if (s.id == id) return &s;
    }
    return nullptr;
  }
};

// One radar detection in the sensor frame (radar.csv row).
struct RadarDetection {
  double range_m = 0.0;
  double azimuth_rad = 0.0;        // CCW from the boresight.
  double doppler_mps = 0.0;        // Negative when the target approaches.
  std::optional<double> rcs_dbsm;
  // Ground truth for evaluation only (label column); the localizer never reads it.
  enum class Label { kUnknown, kStatic, kMoving };
  Label label = Label::kUnknown;
};

// All detections of one radar with one scan time (rows sharing t and sensor).
struct RadarScan {
  Timestamp t;
  SensorId sensor;
  std::vector<RadarDetection> detections;
};

struct WheelSample {               // wheel.csv
  Timestamp t;
  double speed_mps = 0.0;          // At the rear axle.
  std::optional<double> yaw_rate_radps;
};

struct ImuSample {                 // imu.csv
  Timestamp t;
  double yaw_rate_radps = 0.0;
  std::optional<double> ax_mps2;
  std::optional<double> ay_mps2;
};

struct GnssFix {                   // gnss.csv
  Timestamp t;
  LatLon position;
  std::optional<double> sigma_h_m; // As the receiver claims it.
};

enum class ObservationKind { kPoint, kLine };

struct LandmarkObservation {       // landmarks.csv, in the vehicle frame.
  Timestamp t;
  SensorId sensor;
  ObservationKind kind = ObservationKind::kPoint;
  Eigen::Vector2d p0_in_vehicle = Eigen::Vector2d::Zero();
  Eigen::Vector2d p1_in_vehicle = Eigen::Vector2d::Zero();  // kLine only.
  std::optional<double> sigma_m;
  std::optional<LandmarkClass> landmark_class;
  std::optional<std::string> id;   // The map feature's properties.id, when the sensor reads it.
};

struct TruthSample {               // truth.csv
  Timestamp t;
  SE2 T_map_vehicle;
  std::optional<double> vx_mps;
  std::optional<double> vy_mps;
  std::optional<double> yaw_rate_radps;
};

// Outputs of the localizer.
struct PoseEstimate {              // poses.csv
  Timestamp t;
  SE2 T_map_vehicle;
  std::optional<Eigen::Matrix3d> covariance;  // (east, north, yaw); cov_ee, cov_en, cov_nn, cov_yy.
  std::string source;              // e.g. "graph", "odometry", "predicted".
};

enum class OdometryStatus { kOk, kPredicted, kFailed };
std::string_view OdometryStatusName(OdometryStatus s);
std::optional<OdometryStatus> ParseOdometryStatus(std::string_view name);

struct OdometrySample {            // odometry.csv: motion of v expressed in v.
  Timestamp t;
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double yaw_rate_radps = 0.0;
  std::optional<OdometryStatus> status;
};

struct FeatureRecord {             // features.csv, in the vehicle frame at t.
  Timestamp t;
  ObservationKind kind = ObservationKind::kPoint;
  Eigen::Vector2d p0_in_vehicle = Eigen::Vector2d::Zero();
  Eigen::Vector2d p1_in_vehicle = Eigen::Vector2d::Zero();
  std::optional<double> sigma_m;
  std::optional<int> n_points;
};

}  // namespace rl
