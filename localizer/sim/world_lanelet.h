#pragma once

// The Karlsruhe world from a Lanelet2 map (OSM XML 0.6 with the Lanelet2 tagging scheme, e.g.
// Lanelet2's lanelet2_maps/res/mapping_example.osm). Way types -> landmarks:
//   curbstone, road_border -> curb; line_thin, line_thick -> lane_marking; wall -> wall;
//   fence -> fence; guard_rail -> guardrail (its posts become radar scatterers every 2 m);
//   traffic_sign, traffic_light -> pole (at the way's midpoint); virtual and the rest: ignored.
// Lanelets (relations type=lanelet, subtype road/highway) give the driving lanes: the centre
// line between the left and right bound; a route walks the undirected graph of these centre
// lines (lanelets meet at shared end points), on the lane centre.

#include <cstdint>
#include <string>
#include <string_view>

#include "common/status.h"
#include "localizer/sim/world.h"

namespace rl::sim {

struct LaneletWorldOptions {
  double scatterer_spacing_m = 3.0;  // Along curbs (kerb stones, vegetation).
  double parked_car_rate = 0.0;      // No parking information is used from the map.
  uint64_t seed = 1;
};

StatusOr<World> BuildLaneletWorld(std::string_view osm_xml, const LaneletWorldOptions& options);

// The compact excerpt that ships with the simulator: the nodes, ways and lanelet relations
// BuildLaneletWorld uses, with only the tags it reads. Returns the OSM XML text.
StatusOr<std::string> MakeLaneletExcerpt(std::string_view osm_xml, const std::string& source);

}  // namespace rl::sim
