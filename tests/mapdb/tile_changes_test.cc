// Property: for every tile and every earlier revision, the tile as it was then plus the changes
// since then equals the tile now.

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapdb/map_store.h"
#include "mapdb/sqlite_map_store.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::mapdb {
namespace {

using ::rl::testing::CommandOutput;
using ::rl::testing::kHamburgLat;
using ::rl::testing::kHamburgLon;
using ::rl::testing::MakeLine;
using ::rl::testing::MakePoint;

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


// Snapshots of every tile that exists, at every revision.
using Snapshots = std::map<int64_t, std::map<TileId, Tile>>;

void TakeSnapshot(const MapStore& store, Revision revision, Snapshots* snapshots) {
  const GeoBox area{kHamburgLon - 0.02, kHamburgLat - 0.02, kHamburgLon + 0.02, kHamburgLat + 0.02};
  const std::vector<TileRef> refs = store.TilesInBox(area, 1000).value();
  auto& snap = (*snapshots)[revision.value()];
  for (const TileRef& ref : refs) snap[ref.id] = store.GetTile(ref.id).value();
}

// For every tile and every earlier revision: old tile + changes == tile now.
void CheckChangesSinceEveryRevision(const MapStore& store, const Snapshots& snapshots,
                                    uint32_t seed) {
  const Revision now = store.GetRevision().value();
  ASSERT_GT(now.value(), 20);
  const std::map<TileId, Tile>& current = snapshots.at(now.value());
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
      const TileChanges changes = store.GetTileChanges(tile_id, Revision(since)).value();
      EXPECT_EQ(changes.since_revision, Revision(since));
      // A tile untouched since `since` reports nothing.
      if (old.revision == tile_now.revision && since >= tile_now.revision.value()) {
        EXPECT_TRUE(changes.added.empty() && changes.changed.empty() && changes.removed_ids.empty());
      }
      nonempty_diffs += !(changes.added.empty() && changes.changed.empty() && changes.removed_ids.empty());
      ApplyTileChanges(changes, &old);
      ASSERT_EQ(Fingerprint(old), Fingerprint(tile_now))
          << "tile " << tile_id << " since " << since << " (seed " << seed << ")";
      ++checks;
    }
  }
  EXPECT_GT(checks, 100);
  EXPECT_GT(nonempty_diffs, 20);
}

class TileChangesProperty : public ::testing::TestWithParam<uint32_t> {};

TEST_P(TileChangesProperty, OldTilePlusChangesEqualsNewTile) {
  auto store = testing::MakeTempStore();
  // A few tiles around Hamburg; walls of ~400 m cross borders.
  testing::RandomEditor editor(GetParam(), LatLon{kHamburgLat, kHamburgLon}, 0.006);
  std::vector<LandmarkId> ids;
  Snapshots snapshots;
  for (int step = 0; step < 40; ++step) {
    const EditBatch batch = editor.NextBatch(ids, 6);
    StatusOr<EditResult> r = store->Apply(batch);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (LandmarkId id : r->upsert_ids) ids.push_back(id);
    TakeSnapshot(*store, r->revision, &snapshots);
  }
  CheckChangesSinceEveryRevision(*store, snapshots, GetParam());
}

// The same when the first batch is a bulk load into the empty store (its adds are logged as
// per-tile id ranges, schema version 5), and later batches move, retire and re-activate
// bulk-loaded landmarks and activate proposed ones.
TEST_P(TileChangesProperty, HoldsAfterABulkLoad) {
  std::string path;
  auto store = testing::MakeTempStore(&path);
  std::mt19937 rng(GetParam());
  std::uniform_real_distribution<double> offset(-0.006, 0.006);
  auto random_geometry = [&](bool line) {
    const LatLon p{kHamburgLat + offset(rng), kHamburgLon + offset(rng)};
    std::vector<LatLon> g = {p};
    if (line) g.push_back(LatLon{p.lat_deg + 0.2 * offset(rng), p.lon_deg + 0.5 * offset(rng)});
    return g;
  };
  EditBatch bulk;
  const size_t n = SqliteMapStore::kBulkLoadMinLandmarks + 300;
  int proposed = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool line = i % 5 == 0;  // Walls up to ~200 m: some cross tile borders.
    const std::vector<LatLon> g = random_geometry(line);
    Landmark l = line ? MakeLine("bulk:" + std::to_string(i), LandmarkClass::kWall, g)
                      : MakePoint("bulk:" + std::to_string(i), LandmarkClass::kPole,
                                  g[0].lat_deg, g[0].lon_deg);
    if (i % 37 == 5) {
      l.state = LandmarkState::kProposed;  // In no tile: splits the id ranges.
      ++proposed;
    }
    bulk.upserts.push_back(l);
  }
  const EditResult first = store->Apply(bulk).value();
  ASSERT_EQ(first.added, static_cast<int64_t>(n));
  // Logged per tile, not per landmark: only the proposed ones have their own rows.
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT count(*) FROM landmark_changes'"),
            std::to_string(proposed) + "\n");
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT count(*) FROM change_log WHERE revision = 1'"),
            std::to_string(n) + "\n");
  std::vector<LandmarkId> ids = first.upsert_ids;
  Snapshots snapshots;
  TakeSnapshot(*store, first.revision, &snapshots);
  testing::RandomEditor editor(GetParam(), LatLon{kHamburgLat, kHamburgLon}, 0.006);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  for (int step = 0; step < 30; ++step) {
    EditBatch batch = editor.NextBatch(ids, 6);  // Its retirements reach bulk ids too.
    for (int k = 0; k < 4; ++k) {
      const size_t j = pick(rng);
      Landmark l = bulk.upserts[j];
      if (k == 0) l.geometry_wgs84 = random_geometry(l.geometry_wgs84.size() > 1);  // Move.
      if (k == 1) l.state = LandmarkState::kActive;     // Activate or re-activate.
      if (k == 2) l.properties_json = R"({"step":")" + std::to_string(step) + R"("})";
      if (k == 3) l.state = LandmarkState::kRetired;
      batch.upserts.push_back(l);
    }
    StatusOr<EditResult> r = store->Apply(batch);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (LandmarkId id : r->upsert_ids) ids.push_back(id);
    TakeSnapshot(*store, r->revision, &snapshots);
  }
  CheckChangesSinceEveryRevision(*store, snapshots, GetParam());
  // A bulk-loaded landmark's history starts with its add in revision 1.
  const std::vector<ChangeRecord> history = store->GetLandmarkHistory(first.upsert_ids[1]).value();
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history[0].revision, Revision(1));
  EXPECT_EQ(history[0].op, ChangeOp::kAdd);
  EXPECT_EQ(history[0].old_master_tile, TileId(0));
  EXPECT_EQ(history[0].new_master_tile,
            store->tiling().MasterTile(bulk.upserts[1].geometry_wgs84).value());
}

INSTANTIATE_TEST_SUITE_P(Seeds, TileChangesProperty, ::testing::Values(1u, 2u, 3u, 42u));

}  // namespace
}  // namespace rl::mapdb
