#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapdb/sqlite_map_store.h"
#include "tests/helpers/mapdb_fixtures.h"

namespace rl::mapdb {
namespace {

using ::rl::testing::kHamburgLat;
using ::rl::testing::kHamburgLon;
using ::rl::testing::MakeLine;
using ::rl::testing::MakeTempStore;

// For each tile: the source ids it serves and, per border reference, the referenced source id
// and its master tile. Ids differ between stores (a bulk load numbers in tile order).
using TileContent = std::map<uint64_t, std::pair<std::set<std::string>, std::set<std::pair<std::string, uint64_t>>>>;

TileContent ContentOf(const MapStore& store, const GeoBox& area) {
  TileContent out;
  const std::vector<TileRef> tiles = store.TilesInBox(area, 10000).value();
  for (const TileRef& ref : tiles) {
    const Tile tile = store.GetTile(ref.id).value();
    auto& [served, refs] = out[ref.id.value()];
    for (const Landmark& l : tile.landmarks) served.insert(l.provenance.source_id);
    for (const BorderRef& b : tile.border_refs) {
      refs.insert({store.GetLandmark(b.landmark_id).value().provenance.source_id, b.master_tile.value()});
    }
  }
  return out;
}

// The bulk load skips the tile walk of a polyline whose vertices all lie in its master tile.
// Polylines of 2-5 vertices, 1-400 m, some with vertices exactly on tile borders and corners,
// must get the master tiles, border references and box-query hits of the ordinary write path.
TEST(BulkLoad, PolylinesGetTheTilesAndBorderRefsOfTheOrdinaryWritePath) {
  auto bulk = MakeTempStore();
  auto small = MakeTempStore();
  const Tiling& tiling = bulk->tiling();
  const TileId home = tiling.TileFor(LatLon{kHamburgLat, kHamburgLon}).value();
  const GeoBox b = tiling.Bounds(home);
  const double tile_lat = b.max_lat_deg - b.min_lat_deg, tile_lon = b.max_lon_deg - b.min_lon_deg;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.5, 1.5), step(-1.0, 1.0);
  std::uniform_int_distribution<int> vertices(2, 5), snap(0, 3);
  EditBatch batch;
  const size_t n = SqliteMapStore::kBulkLoadMinLandmarks + 200;
  for (size_t i = 0; i < n; ++i) {
    std::vector<LatLon> line;
    LatLon p{b.min_lat_deg + u(rng) * tile_lat, b.min_lon_deg + u(rng) * tile_lon};
    const double scale = i % 3 == 0 ? 0.5 : 0.02;  // Of a tile per step: long and short lines.
    const int nv = vertices(rng);
    for (int v = 0; v < nv; ++v) {
      LatLon q = p;
      // A quarter of the vertices sit on a tile border line (or a corner) of the grid.
      if (snap(rng) == 0) q.lon_deg = b.min_lon_deg + std::round((q.lon_deg - b.min_lon_deg) / tile_lon) * tile_lon;
      if (snap(rng) == 0) q.lat_deg = b.min_lat_deg + std::round((q.lat_deg - b.min_lat_deg) / tile_lat) * tile_lat;
      if (line.empty() || line.back().lat_deg != q.lat_deg || line.back().lon_deg != q.lon_deg) line.push_back(q);
      p.lat_deg += step(rng) * scale * tile_lat;
      p.lon_deg += step(rng) * scale * tile_lon;
    }
    if (line.size() < 2) line.push_back(LatLon{line[0].lat_deg + 1e-6, line[0].lon_deg});
    batch.upserts.push_back(MakeLine("osm:way/" + std::to_string(i), LandmarkClass::kWall, line));
  }
  const EditResult r = bulk->Apply(batch).value();
  EXPECT_EQ(r.added, static_cast<int64_t>(n));
  for (size_t start = 0; start < n; start += 100) {
    EditBatch part;
    part.upserts.assign(batch.upserts.begin() + static_cast<std::ptrdiff_t>(start),
                        batch.upserts.begin() + static_cast<std::ptrdiff_t>(std::min(n, start + 100)));
    ASSERT_TRUE(small->Apply(part).ok());
  }
  const GeoBox area{b.min_lon_deg - 3 * tile_lon, b.min_lat_deg - 3 * tile_lat,
                    b.max_lon_deg + 3 * tile_lon, b.max_lat_deg + 3 * tile_lat};
  const TileContent a = ContentOf(*bulk, area), c = ContentOf(*small, area);
  EXPECT_GT(a.size(), 9u);
  size_t refs = 0;
  for (const auto& [tile, content] : a) refs += content.second.size();
  EXPECT_GT(refs, n / 4);  // Many lines cross borders.
  EXPECT_EQ(a, c);
  // Box queries over each tile find the same landmarks in both stores.
  for (const auto& [tile, content] : a) {
    const GeoBox box = tiling.Bounds(TileId(tile));
    LandmarkQuery q;
    q.bbox = box;
    std::set<std::string> x, y;
    const LandmarkList in_bulk = bulk->QueryLandmarks(q).value();
    const LandmarkList in_small = small->QueryLandmarks(q).value();
    for (const Landmark& l : in_bulk.landmarks) x.insert(l.provenance.source_id);
    for (const Landmark& l : in_small.landmarks) y.insert(l.provenance.source_id);
    EXPECT_EQ(x, y) << tile;
  }
}

}  // namespace
}  // namespace rl::mapdb
