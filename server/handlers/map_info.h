#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"

namespace rl::server {

// GET /api/v1/map[?format=protobuf|json]
// Answers rl.proto.v1.MapInfo: global revision, bounds, active landmarks per class, tile count
// and level, schema version, database size.
Response HandleMapInfo(const Request& request, const mapdb::MapReader& store);

}  // namespace rl::server
