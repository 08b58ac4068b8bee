#pragma once

// The city world from OpenStreetMap GeoJSON (the Hamburg extract of shared/data/osm_hamburg, or
// the compact excerpt that `drivesim make-world` derives from it and that ships in
// localizer/sim/data/). OSM tags -> landmarks:
//   natural=tree -> tree; highway=street_lamp, barrier=bollard, highway=traffic_signals,
//   highway=traffic_sign / traffic_sign=*, advertising=column -> pole;
//   building=* (Polygon/MultiPolygon) -> corners (vertices turning > 30 deg) and walls (edges);
//   barrier=wall|retaining_wall -> wall; barrier=fence -> fence;
//   highway=primary|secondary|tertiary(_link)|residential|unclassified|living_street -> roads.
// Added by rule (OSM does not map them here): lane markings on primary/secondary/tertiary
// roads (dashed centre line, solid lines between the lanes and the parking strips), parked cars
// along the kerbs of roads with parking strips, roadside scatterers along every kerb.

#include <cstdint>
#include <string>

#include "common/geodesy.h"
#include "common/json.h"
#include "common/status.h"
#include "localizer/sim/world.h"

namespace rl::sim {

struct CityWorldOptions {
  double parked_car_occupancy = 0.55;  // Share of kerb slots with a parked car.
  double scatterer_spacing_m = 3.0;    // Roadside scatterers (kerb, bushes, bicycles).
  uint64_t seed = 1;                   // Parked cars and scatterers are drawn per seed.
};

// Builds the world in the local frame of `origin` (use OsmBoundingBoxCentre for the default).
StatusOr<World> BuildCityWorld(const json::Value& feature_collection, const LatLon& origin,
                               const CityWorldOptions& options);

// Centre of the bounding box of all coordinates of a FeatureCollection.
StatusOr<LatLon> OsmBoundingBoxCentre(const json::Value& feature_collection);

// The compact excerpt: the features BuildCityWorld uses, with only the tags it reads, the
// coordinates rounded to 1e-7 degrees (1 cm), and the ODbL attribution as a foreign member.
// Returns the number of features kept in *kept.
json::Value MakeCityWorldExcerpt(const json::Value& feature_collection, const std::string& source,
                                 size_t* kept);

}  // namespace rl::sim
