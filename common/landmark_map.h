#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/geodesy.h"
#include "common/json.h"
#include "common/landmark_class.h"
#include "common/status.h"

namespace rl {

// One landmark of the drive-log map GeoJSON (drive-log spec, "Landmark map"), in WGS84.
struct MapFeature {
  std::string id;                  // properties.id: stable string id.
  LandmarkClass landmark_class = LandmarkClass::kPole;
  std::vector<LatLon> geometry;    // One position for a Point, two or more for a LineString.
  std::optional<double> sigma_m;   // properties.sigma: 1-sigma position uncertainty.
  json::Value properties = json::Value::MakeObject();  // All properties, kept and passed on.

  bool is_point() const { return geometry.size() == 1; }
};

struct LandmarkMap {
  std::vector<MapFeature> features;
};

// A feature that was not read, and why (the caller decides whether that is fatal).
struct SkippedFeature {
  size_t index = 0;                // Position in the FeatureCollection.
  std::string id;                  // properties.id when present.
  std::string reason;
};

// Parses a drive-log map GeoJSON FeatureCollection. Malformed JSON or a document that is not
// a FeatureCollection is an error; single features that cannot be used (unknown class, missing
// id, bad coordinates, unsupported geometry) are skipped and reported in `skipped`.
// MultiPoint / MultiLineString features are split into parts with ids "<id>#<k>".
StatusOr<LandmarkMap> ParseLandmarkMapGeoJson(std::string_view text,
                                              std::vector<SkippedFeature>* skipped);

// The per-feature step of ParseLandmarkMapGeoJson, for readers that stream a FeatureCollection:
// reads element `index` of its features into `map`, or records in `skipped` why not.
void AppendLandmarkMapFeature(size_t index, const json::Value& feature, LandmarkMap* map,
                              std::vector<SkippedFeature>* skipped);

// Writes a GeoJSON FeatureCollection (RFC 7946: lon, lat order) that GIS tools open.
std::string LandmarkMapToGeoJson(const LandmarkMap& map, int indent = -1);

// A map landmark in the metric local frame m of a drive.
struct LocalMapLandmark {
  std::string id;  // The map's id (the map service's landmark id for served tiles).
  LandmarkClass landmark_class = LandmarkClass::kPole;
  std::vector<Eigen::Vector2d> points_m;  // In frame m (east, north).
  std::optional<double> sigma_m;
  std::string sensor_id = {};  // The identity a sensor reads (a barcode, a tag); empty: `id` itself.
};

StatusOr<std::vector<LocalMapLandmark>> ToLocalFrame(const LandmarkMap& map,
                                                     const Projection& projection);

}  // namespace rl
