#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/geodesy.h"
#include "common/ids.h"
#include "common/status.h"

namespace rl::mapdb {

// A WGS84 box in degrees (min <= max; no antimeridian wrap).
struct GeoBox {
  double min_lon_deg = 0.0;
  double min_lat_deg = 0.0;
  double max_lon_deg = 0.0;
  double max_lat_deg = 0.0;

  // Finite, in range, min <= max. `what` names the box in the message ("bbox").
  Status Validate(const std::string& what = "bbox") const;
  bool Contains(const LatLon& p) const;
  bool Intersects(const GeoBox& other) const;
  void Extend(const LatLon& p);
  static GeoBox Empty();  // Inverted box that any Extend() fixes.
  bool IsEmpty() const { return min_lon_deg > max_lon_deg || min_lat_deg > max_lat_deg; }
};

// Parses "minlon,minlat,maxlon,maxlat" and validates it.
StatusOr<GeoBox> ParseGeoBox(const std::string& text);

struct TileCoord {
  int level = 0;
  uint32_t x = 0;  // Column from the west, 0 .. 2^level - 1.
  uint32_t y = 0;  // Row from the north, 0 .. 2^level - 1.
};

// Interleaves x (even bits) and y (odd bits).
uint64_t MortonEncode(uint32_t x, uint32_t y);
void MortonDecode(uint64_t code, uint32_t* x, uint32_t* y);

// The tiling scheme: a quadtree over Web Mercator (EPSG:3857) at one fixed level, with the
// cells and numbering of the XYZ/slippy-map tiles (and Bing quadkeys), so any web map can
// draw them. Web Mercator is conformal: a tile is a square on the ground, of edge
//   size_m = 40075016.7 m * cos(lat) / 2^level
// Level 16 (the default): 611 m at the equator, 401 m at 49 N (Karlsruhe), 364 m at 53.6 N
// (Hamburg), 306 m at 60 N. Valid latitudes are |lat| < 85.0511 (the Mercator limit).
//
// Tile id (HERE-style): id = (1 << 2*level) | Morton(x, y). The leading 1 bit encodes the
// level, so ids of all levels are distinct and a tile's parent is id >> 2. Along the Z-order
// curve neighbouring tiles mostly have neighbouring keys, and the four children of a tile are
// consecutive, so a range of ids is a compact area (cache- and B-tree-friendly).
//
// Master tile: every landmark is owned by exactly one tile, the tile that holds its anchor:
// the point itself, or for a polyline the point at half its length. A polyline that crosses a
// tile border is served whole (not clipped) in its master tile, and every other tile that it
// passes through lists a BorderRef (landmark id, master tile) to it; a change to the polyline
// bumps the revision of all those tiles. A client that loads a tile and its neighbours thus
// has every landmark that reaches into the tile, exactly once.
//
// Tile frame: the metric frame of a tile is the local transverse Mercator of the drive-log
// spec with the tile centre as origin (FrameDefinition), east/north in metres.
class Tiling {
 public:
  static constexpr int kDefaultLevel = 16;
  static constexpr int kMinLevel = 4;
  static constexpr int kMaxLevel = 24;       // 2.4 m tiles at the equator.
  static constexpr double kMaxLatDeg = 85.05112878;

  explicit Tiling(int level = kDefaultLevel);  // RL_CHECKs the range; see Create().
  static StatusOr<Tiling> Create(int level);

  int level() const { return level_; }

  // The tile that holds a position. OutOfRange for |lat| >= kMaxLatDeg, invalid input.
  StatusOr<TileId> TileFor(const LatLon& p) const;
  TileId Encode(uint32_t x, uint32_t y) const;
  // Decodes any well-formed id (any level); InvalidArgument for a malformed one.
  static StatusOr<TileCoord> Decode(TileId id);
  // Checks that an id is well-formed and of this tiling's level.
  Status CheckTileId(TileId id) const;

  GeoBox Bounds(TileId id) const;
  LatLon Center(TileId id) const;
  double TileSizeMetersAt(double lat_deg) const;
  // The PROJ definition of the tile's metric frame.
  std::string FrameDefinition(TileId id) const;

  // The up to 8 tiles around `id` (fewer at the Mercator edges; x wraps around the globe).
  std::vector<TileId> Neighbours(TileId id) const;

  // Tiles whose cells intersect the box, in id order. ResourceExhausted when more than
  // `max_tiles` would be needed (the area is too large).
  StatusOr<std::vector<TileId>> TilesCovering(const GeoBox& box, size_t max_tiles) const;
  // Tiles whose cells come within radius_m of the centre (spherical distance).
  StatusOr<std::vector<TileId>> TilesCoveringCircle(const LatLon& centre, double radius_m,
                                                    size_t max_tiles) const;

  // The anchor point and master tile of a geometry (see the class comment).
  static LatLon Anchor(const std::vector<LatLon>& geometry);
  StatusOr<TileId> MasterTile(const std::vector<LatLon>& geometry) const;
  // Every tile a geometry passes through (the master tile included), in id order.
  StatusOr<std::vector<TileId>> TilesTouched(const std::vector<LatLon>& geometry) const;

  // Bing-style quadkey ("120310...", one digit per level) and back.
  static std::string Quadkey(TileId id);
  // Parses a tile id given as a decimal number or as a quadkey prefixed with "q" ("q1203").
  static StatusOr<TileId> ParseTileId(std::string_view text);

 private:
  // Fractional tile coordinates (x east, y south) of a position at this level.
  void ToTileXY(const LatLon& p, double* tx, double* ty) const;

  int level_ = kDefaultLevel;
};

}  // namespace rl::mapdb
