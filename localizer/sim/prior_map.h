#pragma once

// The prior map of a drive: the world's landmarks with map errors, as a surveyor's map that is
// a little out of date would have them:
//   - position noise: every landmark shifted by N(0, sigma) per axis; sigma written as
//     properties.sigma;
//   - missing: a share of the world's landmarks is not in the map (new since the survey);
//   - gone: a share of the map's landmarks is no longer in the world (removed from the world);
//   - moved: a share was moved in the world by 1-3 m after the survey.
// Gone and moved apply to poles, trees, fences and guard rails only (buildings, curbs and
// lane markings stay where they were surveyed; they can still be missing).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/landmark_class.h"
#include "common/status.h"
#include "localizer/sim/world.h"

namespace rl::sim {

struct MapErrorOptions {
  double sigma_m = 0.15;           // Position noise (1 sigma per axis); properties.sigma.
  double missing_rate = 0.03;      // In the world, not in the map.
  double gone_rate = 0.02;         // In the map, no longer in the world.
  double moved_rate = 0.02;        // Moved in the world by moved_min_m..moved_max_m.
  double moved_min_m = 1.0, moved_max_m = 3.0;
  bool include_lane_markings = true;
  Status Validate() const;
};

// One landmark of the prior map in frame m.
struct PriorLandmark {
  std::string id;
  LandmarkClass landmark_class = LandmarkClass::kPole;
  std::vector<Eigen::Vector2d> points_m;
  double sigma_m = 0.15;
  bool gone_from_world = false;    // For evaluation (world.geojson), not written to map.geojson.
};

// Where each world landmark stands with respect to the map (written to world.geojson).
struct LandmarkMapStatus {
  std::string id;
  bool in_map = true;
  bool moved = false;
};

struct PriorMapResult {
  std::vector<PriorLandmark> map;          // map.geojson (gone ones included: they are in the map).
  std::vector<LandmarkMapStatus> status;   // Per remaining world landmark, same order as
                                           // world points then lines.
  std::vector<PriorLandmark> gone;         // Removed from the world; in the map.
};

// Applies the errors: removes the "gone" landmarks from *world and moves the "moved" ones in
// *world (the map keeps their surveyed place). Deterministic per seed.
PriorMapResult ApplyMapErrors(World* world, const MapErrorOptions& options, uint64_t seed);

}  // namespace rl::sim
