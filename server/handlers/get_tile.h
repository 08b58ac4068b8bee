#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"
#include "server/service_options.h"
#include "server/tile_cache.h"

namespace rl::server {

// GET /api/v1/tiles/{id}[?format=protobuf|json]
// {id}: the decimal tile id or "q" + quadkey (mapdb/tiling.h). Answers rl.proto.v1.Tile with a
// strong ETag "<id>-<revision>-<format>" (one per representation), Cache-Control, and 304 when
// If-None-Match holds the current tag. 400 for a malformed id or one of another level, 404 for
// a tile that never held content. `cache` may be null.
Response HandleGetTile(const Request& request, const mapdb::MapReader& store,
                       const MapServiceOptions& options, TileCache* cache);

// The strong entity tag of a tile revision in a format, quotes included.
std::string TileETag(TileId id, Revision revision, const char* format_name);

// True when an If-None-Match header value ("*", or a list of tags, weak or strong) matches
// `etag` under the weak comparison that RFC 9110 section 13.1.2 prescribes for If-None-Match.
bool IfNoneMatchHolds(const std::string& header_value, const std::string& etag);

}  // namespace rl::server
