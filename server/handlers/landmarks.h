#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"
#include "server/service_options.h"

namespace rl::server {

// GET /api/v1/landmarks?bbox=minlon,minlat,maxlon,maxlat[&class=pole,tree][&limit=N]
//     [&format=protobuf|json|geojson]
// The active landmarks whose geometry meets the box: rl.proto.v1.LandmarkList (Protobuf or its
// JSON mapping), or a GeoJSON FeatureCollection in the drive-log map form
// (mapdb/export_geojson.h). When more match than the limit the answer is cut and
// `truncated` / the X-Result-Truncated header say so. 400 for a malformed or too large box, an
// unknown class, or a limit outside 1..options.max_landmarks_per_query.
Response HandleLandmarks(const Request& request, const mapdb::MapReader& store,
                         const MapServiceOptions& options);

}  // namespace rl::server
