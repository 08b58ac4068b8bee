#pragma once

// Which OSM objects become which landmarks: one table shared by the OSM GeoJSON and OSM XML
// readers. The drive-log spec's classes ("Landmark map") are the targets.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "common/geodesy.h"
#include "common/landmark_class.h"
#include "mapdb/landmark.h"

namespace rl::mapdb {

enum class OsmGeometryKind { kPoint, kLine, kArea };

struct OsmRule {
  std::string name;              // "highway=street_lamp", "building", ...
  LandmarkClass landmark_class = LandmarkClass::kPole;
  bool building = false;         // A footprint: corners and walls.
};

// Looks up a tag value (nullptr when absent).
using OsmTagLookup = std::function<const std::string*(std::string_view key)>;

// The rule for an object, or false with the reason it is skipped.
//   point: highway=street_lamp | traffic_signals | stop | give_way | bus_stop, barrier=bollard,
//          traffic_sign=*, man_made=mast, power=pole, advertising=column -> pole;
//          natural=tree -> tree
//   line:  barrier=wall | retaining_wall | city_wall -> wall; barrier=fence -> fence;
//          barrier=kerb or kerb=* -> curb; barrier=guard_rail -> guardrail
//   area:  building=* (not "no") -> corners and walls; a barrier area -> its outline as a line
bool ClassifyOsm(const OsmTagLookup& tag, OsmGeometryKind kind, OsmRule* rule,
                 std::string* reason);

struct BuildingOptions {
  double min_corner_turn_deg = 20.0;
  double min_wall_length_m = 1.0;  // Shorter walls (digitising stubs) are dropped.
};

// A building outline ring (normalised: see NormaliseRing) split into corner points and wall
// polylines. Edges flagged in `no_wall_edge` (edge i runs from vertex i to i+1) get no wall and
// their end vertices are not corners here: artificial cuts of a clipped extract, and party walls
// shared with a neighbouring building (hidden inside a terrace; the importer decides the
// corners at their ends from the outline of the whole block).
struct BuildingParts {
  struct Corner {
    size_t vertex = 0;
    LatLon position;
  };
  struct Wall {
    size_t first_vertex = 0;
    std::vector<LatLon> polyline;
  };
  std::vector<Corner> corners;
  std::vector<Wall> walls;
  int dropped_short_walls = 0;
};

// Removes the closing vertex and consecutive duplicates.
std::vector<LatLon> NormaliseRing(const std::vector<LatLon>& ring);
BuildingParts SplitBuildingRing(const std::vector<LatLon>& ring_normalised,
                                const std::vector<bool>& no_wall_edge,
                                const BuildingOptions& options);

// The turn of an outline at `v` between the edges from `a` to `v` and from `v` to `b`, degrees
// (0 = straight on).
double TurnDeg(const LatLon& a, const LatLon& v, const LatLon& b);

// Approximate planar distance in metres (equirectangular; for lengths below a few km).
double ApproxDistanceM(const LatLon& a, const LatLon& b);

}  // namespace rl::mapdb
