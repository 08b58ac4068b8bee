#pragma once

// Route planning on the world's roads: a road graph from the centrelines and a deterministic
// random walk along it (per seed) that is long enough for the requested drive.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/status.h"
#include "localizer/sim/world.h"

namespace rl::sim {

// One vertex of the planned route (on the road centreline, before the lane offset).
struct RoutePoint {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double speed_limit_mps = 13.9;
  double lane_offset_m = 0.0;      // Drive this far right of the centreline.
  double road_width_m = 7.0;
  bool junction = false;           // Three or more roads meet here.
  bool lane_markings = false;
  int road = -1;                   // Index into World::roads.
};

struct RouteOptions {
  double min_length_m = 1000.0;    // Walk until the route is at least this long.
  uint64_t seed = 1;
  // Preference for going straight at junctions: weight exp(-straightness * |turn| / pi).
  double straightness = 1.5;
  // Keep the walk inside a disc of this radius (m, world frame) around area_center_m: only road
  // segments with both ends inside are driven (and, as everywhere, only those from which the walk
  // can go on). 0: the whole network. A fleet that serves one district drives its streets again
  // and again; drives of one world with different seeds then overlap (the fleet experiment).
  double area_radius_m = 0.0;
  // Unset: the middle of the bounding box of the roads.
  std::optional<Eigen::Vector2d> area_center_m;
  Status Validate() const;
};

// Undirected worlds: a random walk over directed road-graph edges, pruned to those from which
// the walk can go on for ever with turns of at most 100 degrees (dead ends, e.g. roads cut at the
// extract's edge, and lanes meeting in a V are left out, so the walk never needs a U-turn).
// Directed worlds: a walk along successor lanelets. Fails when the world (or the area of
// RouteOptions::area_radius_m) has no drivable cycle.
StatusOr<std::vector<RoutePoint>> PlanRoute(const World& world, const RouteOptions& options);

}  // namespace rl::sim
