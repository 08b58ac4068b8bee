#pragma once

// Spatial index of the prior landmark map (in the local frame m) for map association, on CGAL
// kd-trees, one per landmark class. Point landmarks are indexed by position; linear landmarks
// (walls, curbs, lane markings, ...) by samples along each polyline segment, so that a query
// near the middle of a long wall finds it.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/landmark_class.h"
#include "common/landmark_map.h"
#include "common/segment.h"

namespace rl::slam {

struct MapIndexOptions {
  double line_sample_spacing_m = 2.0;  // Denser finds long walls with smaller search radii; more memory.
  double default_sigma_m = 0.1;        // Map uncertainty where the map gives none.
};

// A hit: a map landmark (and for a polyline, which segment) near the query.
struct MapCandidate {
  int landmark_index = -1;             // Into landmarks().
  int segment_index = -1;              // Linear landmarks: segment k = points[k]-points[k+1].
  double distance_m = 0.0;             // Point: to the point; line: to the segment.
};

class MapIndex {
 public:
  explicit MapIndex(std::vector<LocalMapLandmark> landmarks, const MapIndexOptions& options = {});
  ~MapIndex();
  MapIndex(const MapIndex&) = delete;
  MapIndex& operator=(const MapIndex&) = delete;

  // Map landmarks of one of `classes` within radius_m of p (each landmark/segment once),
  // nearest first.
  std::vector<MapCandidate> Query(const Eigen::Vector2d& p_in_map, double radius_m,
                                  const std::vector<LandmarkClass>& classes) const;

  const std::vector<LocalMapLandmark>& landmarks() const { return landmarks_; }
  double SigmaOf(int landmark_index) const;
  Segment2 SegmentOf(const MapCandidate& c) const;
  // Index of the landmark whose sensor-read identity (its `sensor_id`, else its `id`) is `id`, or
  // -1: how an identified observation (an MRCLAM barcode) finds its map landmark.
  int FindById(const std::string& id) const;

 private:
  struct Tree;
  std::vector<LocalMapLandmark> landmarks_;
  MapIndexOptions options_;
  std::array<std::unique_ptr<Tree>, kNumLandmarkClasses> trees_;
};

}  // namespace rl::slam
