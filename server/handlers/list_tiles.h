#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"
#include "server/service_options.h"

namespace rl::server {

// GET /api/v1/tiles?bbox=minlon,minlat,maxlon,maxlat[&format=...]
// GET /api/v1/tiles?lat=..&lon=..&radius_m=..[&format=...]
// Answers rl.proto.v1.TileList: the tiles that hold or held content in the area, with their
// revisions, ordered by id. Exactly one of the two area forms; 400 for malformed or NaN
// numbers, a negative radius, or an area of more than options.max_tiles_per_query cells.
// Not cached by HTTP caches (Cache-Control: no-cache): the list changes with every import.
Response HandleListTiles(const Request& request, const mapdb::MapReader& store,
                         const MapServiceOptions& options);

}  // namespace rl::server
