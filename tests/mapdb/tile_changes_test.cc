// Property: for every tile and every earlier revision, the tile as it was then plus the changes
// since then equals the tile now.

#include <map>

#include <gtest/gtest.h>

#include "mapdb/map_store.h"
#include "tests/helpers/mapdb_fixtures.h"

namespace rl::mapdb {
namespace {

using ::rl::testing::kHamburgLat;
using ::rl::testing::kHamburgLon;

// The comparable content of a tile: ids with content hashes and revisions, and border refs.
std::string Fingerprint(const Tile& t) {
  std::string s = "rev " + std::to_string(t.revision.value()) + ":";
  for (const Landmark& l : t.landmarks) {
    s += " " + std::to_string(l.id.value()) + "/" + std::to_string(ContentHash(l)) + "/" +
         std::to_string(l.revision.value());
  }
  s += " |";
  for (const BorderRef& r : t.border_refs) {
    s += " " + std::to_string(r.landmark_id.value()) + "@" + std::to_string(r.master_tile.value());
  }
  return s;
}

Tile EmptyTile(TileId id) {
  Tile t;
  t.id = id;
  return t;
}

class TileChangesProperty : public ::testing::TestWithParam<uint32_t> {};

TEST_P(TileChangesProperty, OldTilePlusChangesEqualsNewTile) {
  auto store = testing::MakeTempStore();
  // A few tiles around Hamburg; walls of ~400 m cross borders.
  testing::RandomEditor editor(GetParam(), LatLon{kHamburgLat, kHamburgLon}, 0.006);
  std::vector<LandmarkId> ids;
  // Snapshots of every tile that exists, at every revision.
  std::map<int64_t, std::map<TileId, Tile>> snapshots;
  for (int step = 0; step < 40; ++step) {
    const EditBatch batch = editor.NextBatch(ids, 6);
    StatusOr<EditResult> r = store->Apply(batch);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (LandmarkId id : r->upsert_ids) ids.push_back(id);
    const GeoBox area{kHamburgLon - 0.02, kHamburgLat - 0.02, kHamburgLon + 0.02, kHamburgLat + 0.02};
    const std::vector<TileRef> refs = store->TilesInBox(area, 1000).value();
    auto& snap = snapshots[r->revision.value()];
    for (const TileRef& ref : refs) snap[ref.id] = store->GetTile(ref.id).value();
  }
  const Revision now = store->GetRevision().value();
  ASSERT_GT(now.value(), 20);
  const std::map<TileId, Tile>& current = snapshots[now.value()];
  int checks = 0, nonempty_diffs = 0;
  for (const auto& [tile_id, tile_now] : current) {
    for (int64_t since = 0; since <= now.value(); ++since) {
      Tile old = EmptyTile(tile_id);
      auto it = snapshots.find(since);
      if (it != snapshots.end()) {
        auto t = it->second.find(tile_id);
        if (t != it->second.end()) old = t->second;
      } else if (since != 0) {
        continue;  // A no-op batch made no revision.
      }
      const TileChanges changes = store->GetTileChanges(tile_id, Revision(since)).value();
      EXPECT_EQ(changes.since_revision, Revision(since));
      // A tile untouched since `since` reports nothing.
      if (old.revision == tile_now.revision && since >= tile_now.revision.value()) {
        EXPECT_TRUE(changes.added.empty() && changes.changed.empty() && changes.removed_ids.empty());
      }
      nonempty_diffs += !(changes.added.empty() && changes.changed.empty() && changes.removed_ids.empty());
      ApplyTileChanges(changes, &old);
      ASSERT_EQ(Fingerprint(old), Fingerprint(tile_now))
          << "tile " << tile_id << " since " << since << " (seed " << GetParam() << ")";
      ++checks;
    }
  }
  EXPECT_GT(checks, 100);
  EXPECT_GT(nonempty_diffs, 20);
}

INSTANTIATE_TEST_SUITE_P(Seeds, TileChangesProperty, ::testing::Values(1u, 2u, 3u, 42u));

}  // namespace
}  // namespace rl::mapdb
