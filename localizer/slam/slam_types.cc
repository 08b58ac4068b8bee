#include "localizer/slam/slam_types.h"

namespace rl::slam {

std::string_view MeasurementSourceName(MeasurementSource s) {
  switch (s) {
    case MeasurementSource::kRadar: return "radar";
    case MeasurementSource::kLidar: return "lidar";
    case MeasurementSource::kCamera: return "camera";
    case MeasurementSource::kWheel: return "wheel";
    case MeasurementSource::kImu: return "imu";
    case MeasurementSource::kGnss: return "gnss";
    case MeasurementSource::kOther: return "other";
  }
  return "other";
}

Eigen::Vector2d LineFromSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d n(d.y(), -d.x());  // Any of the two normals; the residuals do not care.
  return {std::atan2(n.y(), n.x()), n.dot(a)};
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> LineExtentEndpoints(const LandmarkState& line) {
  const Eigen::Vector2d n = LineNormal(line.value.x()), t = LineDirection(line.value.x());
  const Eigen::Vector2d foot = n * line.value.y();
  return {foot + t * line.extent_min_m, foot + t * line.extent_max_m};
}

}  // namespace rl::slam
