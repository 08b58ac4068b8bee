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

// Tile-frame projections, created on first use and kept (bounded). The frame of a tile is the
// transverse Mercator centred on it (Tiling::FrameDefinition). Its latitude of origin only
// shifts northings by a constant, so one PROJ object per tile column (lat_0 = 0, lon_0 = the
// column's centre) serves every tile of the column: frame = Forward(p) - Forward(tile centre).
// Creating a PROJ object costs ~1 ms here; columns are few (a 100 km wide map has ~270 at
// level 16), tiles are many. The result equals the tile frame's own PROJ definition to a few
// micrometres (tested). Not thread-safe: one per connection.
class TileFrameCache {
 public:
  explicit TileFrameCache(size_t max_columns = 1024) : max_columns_(max_columns) {}
  // Sets landmark->geometry_in_tile_m from its WGS84 geometry in its master tile's frame.
  Status FillTileFrame(const Tiling& tiling, Landmark* landmark);

 private:
  struct Column {
    std::unique_ptr<Projection> projection;
    std::unordered_map<uint32_t, Eigen::Vector2d> origin_by_row;  // Forward(tile centre).
  };
  size_t max_columns_;
  std::unordered_map<uint64_t, Column> columns_;  // Key: (level << 32) | x.
};

}  // namespace rl::mapdb::sqlite
