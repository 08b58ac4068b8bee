#pragma once

// Output files of `localizer run` besides the CSV streams: landmarks.geojson (the landmark
// states: map-associated and new ones) and the run summary.

#include <string>
#include <vector>

#include "common/geodesy.h"
#include "common/json.h"
#include "common/status.h"
#include "localizer/slam/graph_localizer.h"

namespace rl::app {

// A GeoJSON FeatureCollection (WGS84) of the landmark states. properties: id ("slam-N"), kind,
// class (or "unknown"), map_id (the map landmark it was associated to, or null), new (true when
// it matched no map landmark: a SLAM-enriched landmark), observations, sigma (m), source.
StatusOr<std::string> LandmarksToGeoJson(const std::vector<slam::LandmarkState>& landmarks,
                                         const Projection& projection);

// map_associations.csv: one row per map association decision (GraphLocalizer::map_events()),
// geometry in the local frame m: t, event, state, kind, map_id, chi2, observations, the state's
// point or extent (ax, ay, bx, by), the map point or segment (max, may, mbx, mby), and the node
// pose estimate (east, north, yaw_rad).
std::string MapEventsToCsv(const std::vector<slam::MapAssociationEvent>& events);

// Median / p90 / p99 / max of a list of times (ms).
json::Value TimeDistribution(std::vector<double> ms);

json::Value SummaryToJson(const slam::GraphLocalizerSummary& s);

Status WriteTextFile(const std::string& path, const std::string& text);

}  // namespace rl::app
