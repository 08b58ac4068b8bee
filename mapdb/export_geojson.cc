#include "mapdb/export_geojson.h"

#include <cmath>

#include "common/json.h"

namespace rl::mapdb {
namespace {

// Root of the larger eigenvalue of a symmetric 2x2 covariance (exact for isotropic ones).
double SigmaOf(const Eigen::Matrix2d& c) {
  const double a = c(0, 0), b = 0.5 * (c(0, 1) + c(1, 0)), d = c(1, 1);
  const double half_diff = 0.5 * (a - d);
  const double lambda = 0.5 * (a + d) + std::sqrt(half_diff * half_diff + b * b);
  return std::sqrt(std::max(lambda, 0.0));
}

}  // namespace

LandmarkMap ToLandmarkMap(const std::vector<Landmark>& landmarks) {
  LandmarkMap map;
  map.features.reserve(landmarks.size());
  for (const Landmark& l : landmarks) {
    MapFeature f;
    f.id = l.provenance.source_id;
    f.landmark_class = l.landmark_class;
    f.geometry = l.geometry_wgs84;
    const double sigma = SigmaOf(l.covariance_en_m2);
    if (sigma > 0.0) f.sigma_m = sigma;
    StatusOr<json::Value> props = json::Parse(l.properties_json);
    f.properties = props.ok() && props->is_object() ? std::move(props).value() : json::Value::MakeObject();
    f.properties["landmark_id"] = json::Value(l.id.value());
    f.properties["revision"] = json::Value(l.revision.value());
    f.properties["state"] = json::Value(LandmarkStateName(l.state));
    f.properties["tile"] = json::Value(std::to_string(l.master_tile.value()));
    map.features.push_back(std::move(f));
  }
  return map;
}

std::string LandmarksToGeoJson(const std::vector<Landmark>& landmarks, int indent) {
  return LandmarkMapToGeoJson(ToLandmarkMap(landmarks), indent);
}

}  // namespace rl::mapdb
