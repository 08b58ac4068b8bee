#include "common/drive_data.h"

namespace rl {

std::string_view SensorTypeName(SensorType t) {
  switch (t) {
    case SensorType::kRadar: return "radar";
    case SensorType::kLidar: return "lidar";
    case SensorType::kCamera: return "camera";
    case SensorType::kGnss: return "gnss";
    case SensorType::kWheel: return "wheel";
    case SensorType::kImu: return "imu";
    case SensorType::kOther: return "other";
  }
  return "other";
}

std::optional<SensorType> ParseSensorType(std::string_view name) {
  for (SensorType t : {SensorType::kRadar, SensorType::kLidar, SensorType::kCamera,
                       SensorType::kGnss, SensorType::kWheel, SensorType::kImu}) {
    if (SensorTypeName(t) == name) return t;
  }
  return std::nullopt;
}

std::string_view OdometryStatusName(OdometryStatus s) {
  switch (s) {
    case OdometryStatus::kOk: return "ok";
    case OdometryStatus::kPredicted: return "predicted";
    case OdometryStatus::kFailed: return "failed";
  }
  return "failed";
}

std::optional<OdometryStatus> ParseOdometryStatus(std::string_view name) {
  for (OdometryStatus s : {OdometryStatus::kOk, OdometryStatus::kPredicted, OdometryStatus::kFailed}) {
    if (OdometryStatusName(s) == name) return s;
  }
  return std::nullopt;
}

}  // namespace rl
