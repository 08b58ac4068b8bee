#pragma once

// Queries shared by the read and write paths of SqliteMapStore (one connection, the caller's
// transaction).

#include <optional>
#include <vector>

#include "mapdb/landmark.h"
#include "mapdb/map_store.h"
#include "mapdb/sqlite_db.h"
#include "mapdb/sqlite_landmark_row.h"

namespace rl::mapdb::internal {

StatusOr<Revision> ReadRevision(sqlite::Connection* c);
// The stored bounds of the active landmarks (meta 'bounds'); nullopt for an empty map.
StatusOr<std::optional<GeoBox>> ReadBounds(sqlite::Connection* c);
// NotFound for a tile that never held content.
StatusOr<Revision> ReadTileRevision(sqlite::Connection* c, TileId id);
// Active master landmarks of a tile, ordered by id, with tile-frame geometry.
StatusOr<std::vector<Landmark>> ReadTileLandmarks(sqlite::Connection* c, const Tiling& tiling,
                                                  sqlite::TileFrameCache* frames, TileId id);
StatusOr<std::vector<BorderRef>> ReadBorderRefs(sqlite::Connection* c, TileId id);

}  // namespace rl::mapdb::internal
