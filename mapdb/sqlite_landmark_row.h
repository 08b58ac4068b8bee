#pragma once

// The landmarks-table row codec and the tile-frame projections, shared by the read and write
// paths of SqliteMapStore.

#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "common/geodesy.h"
#include "common/status.h"
#include "mapdb/landmark.h"
#include "mapdb/sqlite_db.h"
#include "mapdb/tiling.h"

namespace rl::mapdb::sqlite {

// The columns ReadLandmarkRow expects, in order, for "SELECT <kLandmarkColumns> FROM landmarks".
extern const char* const kLandmarkColumns;
// The same with the table alias "l." in front of every column.
extern const char* const kLandmarkColumnsAliased;

// Packs vertices as little-endian float64 pairs (lat_deg, lon_deg).
std::string EncodeGeometry(const std::vector<LatLon>& geometry);
StatusOr<std::vector<LatLon>> DecodeGeometry(std::string_view blob);

// Reads one row selected with kLandmarkColumns starting at column `first`. DataLoss for a row
// that does not decode (a damaged file); the message names the row id.
StatusOr<Landmark> ReadLandmarkRow(const Statement& s, int first = 0);

// Tile-frame projections, created on first use and kept (bounded). Not thread-safe: one per
// connection.
class TileFrameCache {
 public:
  explicit TileFrameCache(size_t max_entries = 512) : max_entries_(max_entries) {}
  StatusOr<const Projection*> For(const Tiling& tiling, TileId tile);
  // Sets landmark->geometry_in_tile_m from its WGS84 geometry in its master tile's frame.
  Status FillTileFrame(const Tiling& tiling, Landmark* landmark);

 private:
  size_t max_entries_;
  std::unordered_map<TileId, std::unique_ptr<Projection>> frames_;
};

}  // namespace rl::mapdb::sqlite
