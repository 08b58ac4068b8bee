#pragma once

// Evaluation of radar landmark features (features.csv) against the true world of a simulated
// drive (world.geojson, else map.geojson): precision and recall of point features against poles,
// trees and corners, and of line features against walls, fences, curbs and guard rails, with
// the position errors of the matches, and how many features parked cars produce.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/json.h"
#include "common/landmark_class.h"
#include "common/se2.h"
#include "common/segment.h"
#include "common/status.h"

namespace rl::eval {

// The reference pose at t, linearly interpolated (yaw on the short arc); nullopt outside.
std::optional<SE2> InterpolateTruth(const std::vector<TruthSample>& truth, Timestamp t);

// The true world in the local map frame m.
struct TrueWorld {
  struct Point {
    std::string id;
    LandmarkClass landmark_class = LandmarkClass::kPole;
    Eigen::Vector2d p_m = Eigen::Vector2d::Zero();
  };
  struct Line {
    std::string id;
    LandmarkClass landmark_class = LandmarkClass::kWall;
    Segment2 segment_m;  // One edge of the landmark's polyline.
  };
  struct Object {         // A static non-landmark object (parked car, container, trailer).
    std::string id;
    std::string kind;
    std::vector<Eigen::Vector2d> outline_m;  // Closed ring (first point not repeated).
  };
  std::vector<Point> points;
  std::vector<Line> lines;
  std::vector<Object> objects;
  int num_skipped = 0;    // Features that are neither (lane markings count as skipped).
};

// Parses world.geojson / map.geojson (drive-log map GeoJSON plus Polygon objects with
// properties.object) into frame m with the drive's origin.
StatusOr<TrueWorld> ParseTrueWorld(const std::string& geojson_text, const LatLon& origin);

struct FeatureEvalOptions {
  double point_match_radius_m = 0.5;      // A point feature matches a pole/tree/corner this close.
  double line_max_angle_rad = 5.0 * M_PI / 180.0;
  double line_max_distance_m = 0.3;       // Both end points of the feature this close to the line.
  // The feature's midpoint must project onto the world edge, extended by this much (m).
  double line_overlap_margin_m = 1.0;
  double recall_range_m = 30.0;           // Landmarks counted for recall within this range ...
  // ... when some radar's field of view holds them and no wall, fence or static object blocks
  // the line of sight from that radar.
  bool recall_requires_line_of_sight = true;
  double parked_object_margin_m = 0.5;    // A feature within this of an object's outline is its.

  Status Validate() const;
};

struct MatchStats {
  int num_features = 0;
  int num_matched_features = 0;           // Precision = matched / features.
  int num_on_objects = 0;                 // Unmatched features on parked cars/objects.
  int num_landmark_visits = 0;            // (window, landmark) pairs counted for recall.
  int num_landmark_visits_found = 0;      // ... with a matching feature in that window.
  std::vector<double> position_errors_m;  // Of the matched features (nearest landmark).
  double precision() const { return num_features ? double(num_matched_features) / num_features : 0.0; }
  double recall() const {
    return num_landmark_visits ? double(num_landmark_visits_found) / num_landmark_visits : 0.0;
  }
};

struct FeatureEvalReport {
  int num_windows = 0;
  int num_windows_without_truth = 0;
  MatchStats points;
  MatchStats lines;
  // Per landmark class: (features matched to it, recall visits, found visits).
  struct ClassCounts {
    int matched_features = 0;
    int visits = 0;
    int found = 0;
  };
  std::vector<std::pair<LandmarkClass, ClassCounts>> by_class;
  int num_features_on_parked_cars = 0;    // Point + line features explained by parked cars.
  int num_parked_cars_in_world = 0;

  json::Value ToJson() const;
  std::string ToText() const;
};

// Evaluates features.csv records (vehicle frame at t) against the world, with the truth poses.
FeatureEvalReport EvaluateFeatures(const std::vector<FeatureRecord>& features,
                                   const std::vector<TruthSample>& truth, const TrueWorld& world,
                                   const std::vector<SensorInfo>& sensors,
                                   const FeatureEvalOptions& options);

}  // namespace rl::eval
