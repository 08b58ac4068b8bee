#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"

namespace rl::server {

// GET /api/v1/tiles/{id}/changes?since=REV[&format=...]
// Answers rl.proto.v1.TileChanges: what changed in the tile after revision REV (the revision of
// the copy a client holds). Applying it to that copy gives the current tile (proto/tile.proto).
// since=0 lists every landmark as added. 400 for a malformed id or since, or since above the
// tile's current revision; 404 for a tile that never held content.
Response HandleTileChanges(const Request& request, const mapdb::MapReader& store);

}  // namespace rl::server
