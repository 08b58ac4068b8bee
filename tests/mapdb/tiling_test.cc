#include "mapdb/tiling.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace rl::mapdb {
namespace {

TEST(Tiling, MortonRoundTripsAndInterleavesXOnEvenBits) {
  EXPECT_EQ(MortonEncode(1, 0), 1u);
  EXPECT_EQ(MortonEncode(0, 1), 2u);
  EXPECT_EQ(MortonEncode(3, 3), 15u);
  for (uint32_t x : {0u, 1u, 12345u, 65535u, 16777215u}) {
    for (uint32_t y : {0u, 7u, 54321u, 16777215u}) {
      uint32_t dx = 0, dy = 0;
      MortonDecode(MortonEncode(x, y), &dx, &dy);
      EXPECT_EQ(dx, x);
      EXPECT_EQ(dy, y);
    }
  }
}

TEST(Tiling, DefaultTileIsAFewHundredMetresInEurope) {
  const Tiling t;
  EXPECT_EQ(t.level(), 16);
  EXPECT_NEAR(t.TileSizeMetersAt(53.576), 364.0, 2.0);  // Hamburg.
  EXPECT_NEAR(t.TileSizeMetersAt(49.0), 401.0, 2.0);    // Karlsruhe.
  EXPECT_NEAR(t.TileSizeMetersAt(0.0), 611.5, 1.0);
}

TEST(Tiling, MatchesTheSlippyMapTileNumbers) {
  // Hamburg Rathaus (53.5503 N, 9.9920 E) is in XYZ tile z=16 x=34586 y=21180 (the OSM wiki formula,
  // x = 34586.99, y = 21180.94).
  const Tiling t(16);
  const TileId id = t.TileFor(LatLon{53.5503, 9.9920}).value();
  const TileCoord c = Tiling::Decode(id).value();
  EXPECT_EQ(c.level, 16);
  EXPECT_EQ(c.x, 34586u);
  EXPECT_EQ(c.y, 21180u);
  EXPECT_TRUE(t.Bounds(id).Contains(LatLon{53.5503, 9.9920}));
}

TEST(Tiling, IdEncodesLevelAndParentIsShiftedByTwo) {
  const Tiling t16(16), t15(15);
  const LatLon p{53.5760, 9.9558};
  const TileId child = t16.TileFor(p).value();
  const TileId parent = t15.TileFor(p).value();
  EXPECT_EQ(child.value() >> 2, parent.value());
  EXPECT_TRUE(t16.CheckTileId(child).ok());
  EXPECT_FALSE(t16.CheckTileId(parent).ok());
  EXPECT_FALSE(Tiling::Decode(TileId(0)).ok());
  EXPECT_FALSE(Tiling::Decode(TileId(uint64_t{1} << 33)).ok());  // Odd leading bit.
}

TEST(Tiling, QuadkeyMatchesBingDefinitionAndParsesBack) {
  // Bing's example: tile x=3, y=5 at level 3 has quadkey "213".
  const Tiling t(4);
  const TileId id(uint64_t{1} << 6 | MortonEncode(3, 5));
  EXPECT_EQ(Tiling::Quadkey(id), "213");
  EXPECT_EQ(Tiling::ParseTileId("q213").value(), id);
  EXPECT_EQ(Tiling::ParseTileId(std::to_string(id.value())).value(), id);
  EXPECT_FALSE(Tiling::ParseTileId("q214").ok());
  EXPECT_FALSE(Tiling::ParseTileId("12a").ok());
  EXPECT_FALSE(Tiling::ParseTileId("").ok());
  EXPECT_FALSE(Tiling::ParseTileId("99999999999999999999999").ok());
}

TEST(Tiling, NeighboursAreAdjacentCellsWithNearbyKeys) {
  const Tiling t;
  const TileId id = t.TileFor(LatLon{53.5760, 9.9558}).value();
  const TileCoord c = Tiling::Decode(id).value();
  const std::vector<TileId> n = t.Neighbours(id);
  ASSERT_EQ(n.size(), 8u);
  for (TileId m : n) {
    const TileCoord d = Tiling::Decode(m).value();
    EXPECT_LE(std::abs(int64_t{d.x} - int64_t{c.x}), 1);
    EXPECT_LE(std::abs(int64_t{d.y} - int64_t{c.y}), 1);
    EXPECT_TRUE(t.Bounds(m).Intersects(t.Bounds(id)));  // They share an edge or a corner.
  }
  // The east and west neighbours' Morton codes are within a small distance for most cells:
  // at least the 4 siblings of the parent are consecutive ids.
  const uint64_t first_sibling = id.value() & ~uint64_t{3};
  for (uint64_t s = first_sibling; s < first_sibling + 4; ++s) {
    EXPECT_EQ(s >> 2, id.value() >> 2);
    EXPECT_TRUE(t.Bounds(TileId(s)).Intersects(t.Bounds(id)));
  }
}

TEST(Tiling, EveryPointHasExactlyOneMasterTile) {
  const Tiling t;
  const TileId id = t.TileFor(LatLon{53.5760, 9.9558}).value();
  const GeoBox b = t.Bounds(id);
  // A point exactly on a border belongs to one tile only (half-open cells).
  const LatLon on_border{53.5760, b.max_lon_deg};
  const TileId owner = t.TileFor(on_border).value();
  int owners = 0;
  for (TileId m : t.Neighbours(id)) owners += (m == owner);
  owners += (id == owner);
  EXPECT_EQ(owners, 1);
}

TEST(Tiling, WallAcrossABorderHasOneMasterAndIsReferencedByTheOtherTiles) {
  const Tiling t;
  const TileId id = t.TileFor(LatLon{53.5760, 9.9558}).value();
  const GeoBox b = t.Bounds(id);
  const double lat = 0.5 * (b.min_lat_deg + b.max_lat_deg);
  // From inside the tile to 3 tiles east: the wall passes through 4 tiles.
  const double w = b.max_lon_deg - b.min_lon_deg;
  const std::vector<LatLon> wall = {LatLon{lat, b.max_lon_deg - 0.3 * w},
                                    LatLon{lat, b.max_lon_deg + 2.5 * w}};
  const std::vector<TileId> touched = t.TilesTouched(wall).value();
  EXPECT_EQ(touched.size(), 4u);
  const TileId master = t.MasterTile(wall).value();
  EXPECT_EQ(std::count(touched.begin(), touched.end(), master), 1);
  EXPECT_TRUE(t.Bounds(master).Contains(Tiling::Anchor(wall)));
  // A diagonal segment that crosses a tile corner region without a vertex in it.
  const std::vector<LatLon> diagonal = {LatLon{b.min_lat_deg + 0.1 * (b.max_lat_deg - b.min_lat_deg), b.min_lon_deg + 0.1 * w},
                                        LatLon{b.max_lat_deg + 0.9 * (b.max_lat_deg - b.min_lat_deg), b.max_lon_deg + 0.9 * w}};
  const std::vector<TileId> d = t.TilesTouched(diagonal).value();
  EXPECT_GE(d.size(), 2u);
  EXPECT_LE(d.size(), 4u);
}

TEST(Tiling, CoveringRejectsTooLargeAreasAndFindsCircleTiles) {
  const Tiling t;
  const GeoBox hamburg{9.9482, 53.5715, 9.9634, 53.5805};
  const std::vector<TileId> tiles = t.TilesCovering(hamburg, 100).value();
  EXPECT_GE(tiles.size(), 9u);
  EXPECT_LE(tiles.size(), 20u);
  EXPECT_EQ(t.TilesCovering(GeoBox{0, 0, 10, 10}, 1000).status().code(),
            Status::Code::kResourceExhausted);
  const std::vector<TileId> circle = t.TilesCoveringCircle(LatLon{53.5760, 9.9558}, 50.0, 100).value();
  EXPECT_GE(circle.size(), 1u);
  EXPECT_LE(circle.size(), 4u);
  EXPECT_FALSE(t.TilesCoveringCircle(LatLon{53.5760, 9.9558}, std::nan(""), 100).ok());
  EXPECT_FALSE(t.TileFor(LatLon{89.0, 0.0}).ok());  // Beyond Web Mercator.
}

TEST(Tiling, ParseGeoBoxNamesWhatIsWrong) {
  EXPECT_TRUE(ParseGeoBox("9.9,53.5,10.0,53.6").ok());
  EXPECT_NE(ParseGeoBox("9.9,53.5,10.0").status().message().find("4 numbers"), std::string::npos);
  EXPECT_NE(ParseGeoBox("9.9,abc,10.0,53.6").status().message().find("'abc'"), std::string::npos);
  EXPECT_FALSE(ParseGeoBox("9.9,53.5,10.0,53.6,1").ok());
  EXPECT_FALSE(ParseGeoBox("nan,53.5,10.0,53.6").ok());
  EXPECT_FALSE(ParseGeoBox("9.9,95,10.0,96").ok());
  EXPECT_FALSE(ParseGeoBox("10.0,53.5,9.9,53.6").ok());
}

}  // namespace
}  // namespace rl::mapdb
