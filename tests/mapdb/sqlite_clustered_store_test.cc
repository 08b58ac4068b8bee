// Schema version 4 (mapdb/sqlite_schema.cc): landmark rows clustered by tile, the R*Tree for
// polylines only, box queries for points through the tiles. Checked against a brute-force scan,
// the sqlite3 tool, and a version-3 file upgraded in place.

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapdb/landmark_proto.h"
#include "mapdb/map_store.h"
#include "mapdb/sqlite_db.h"
#include "mapdb/sqlite_map_store.h"
#include "mapdb/sqlite_landmark_row.h"
#include "mapdb/sqlite_schema.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::mapdb {
namespace {

using ::rl::testing::CommandOutput;
using ::rl::testing::kHamburgLat;
using ::rl::testing::kHamburgLon;
using ::rl::testing::MakeLine;
using ::rl::testing::MakePoint;
using ::rl::testing::MakeTempStore;


// Every landmark of the store (ids 1..max), all states.
std::vector<Landmark> AllLandmarks(const MapStore& store) {
  std::vector<Landmark> out;
  for (int64_t id = 1;; ++id) {
    StatusOr<Landmark> l = store.GetLandmark(LandmarkId(id));
    if (!l.ok()) break;
    out.push_back(std::move(l).value());
  }
  return out;
}

// The ids a box query must return: geometry bbox intersects, class and state filters.
std::vector<int64_t> BruteForce(const std::vector<Landmark>& all, const LandmarkQuery& q) {
  std::vector<int64_t> ids;
  for (const Landmark& l : all) {
    GeoBox b = GeoBox::Empty();
    for (const LatLon& p : l.geometry_wgs84) b.Extend(p);
    if (!b.Intersects(q.bbox)) continue;
    if (!q.include_inactive && l.state != LandmarkState::kActive) continue;
    if (!q.classes.empty() &&
        std::find(q.classes.begin(), q.classes.end(), l.landmark_class) == q.classes.end()) {
      continue;
    }
    ids.push_back(l.id.value());
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<int64_t> Ids(const LandmarkList& list) {
  std::vector<int64_t> ids;
  for (const Landmark& l : list.landmarks) ids.push_back(l.id.value());
  return ids;
}

// A store edited by random batches over ~16 tiles: points, walls crossing borders, moves,
// retirements, proposals (tests/helpers/mapdb_fixtures.h).
std::vector<LandmarkId> FillRandomly(MapStore* store, uint32_t seed, int batches) {
  testing::RandomEditor editor(seed, LatLon{kHamburgLat, kHamburgLon}, 0.01);
  std::vector<LandmarkId> known;
  for (int i = 0; i < batches; ++i) {
    const EditBatch batch = editor.NextBatch(known, 40);
    const StatusOr<EditResult> r = store->Apply(batch);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok()) break;
    for (LandmarkId id : r->upsert_ids) known.push_back(id);
  }
  return known;
}

GeoBox AreaBox() {
  return GeoBox{kHamburgLon - 0.02, kHamburgLat - 0.02, kHamburgLon + 0.02, kHamburgLat + 0.02};
}

TEST(ClusteredStore, BoxQueriesAgreeWithABruteForceScan) {
  auto store = MakeTempStore();
  FillRandomly(store.get(), 5, 60);
  const std::vector<Landmark> all = AllLandmarks(*store);
  ASSERT_GT(all.size(), 300u);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> centre(-0.012, 0.012);
  std::uniform_real_distribution<double> half(0.00005, 0.006);  // 10 m .. 1.3 km boxes.
  for (int i = 0; i < 200; ++i) {
    const double lat = kHamburgLat + centre(rng), lon = kHamburgLon + centre(rng);
    const double h = half(rng);
    LandmarkQuery q;
    q.bbox = GeoBox{lon - h, lat - 0.6 * h, lon + h, lat + 0.6 * h};
    q.include_inactive = i % 3 == 0;
    if (i % 4 == 1) q.classes = {LandmarkClass::kWall};
    if (i % 4 == 2) q.classes = {LandmarkClass::kPole, LandmarkClass::kTree};
    const LandmarkList list = store->QueryLandmarks(q).value();
    EXPECT_EQ(Ids(list), BruteForce(all, q)) << "query " << i;
    EXPECT_FALSE(list.truncated);
  }
  // A box of more tiles than the query reads one by one (the whole world): one table scan.
  LandmarkQuery world;
  world.bbox = GeoBox{-180.0, -85.0, 180.0, 85.0};
  world.include_inactive = true;
  const LandmarkList everything = store->QueryLandmarks(world).value();
  EXPECT_EQ(everything.landmarks.size(), all.size());
  EXPECT_EQ(Ids(everything), BruteForce(all, world));
  // Truncation keeps the lowest ids, as the answer is ordered by id.
  world.max_results = 7;
  const LandmarkList first = store->QueryLandmarks(world).value();
  EXPECT_TRUE(first.truncated);
  const std::vector<int64_t> expected = BruteForce(all, world);
  EXPECT_EQ(Ids(first), std::vector<int64_t>(expected.begin(), expected.begin() + 7));
  // Tile-frame geometry is filled on every answer.
  for (const Landmark& l : first.landmarks) {
    EXPECT_EQ(l.geometry_in_tile_m.size(), l.geometry_wgs84.size());
  }
}

TEST(ClusteredStore, RowsAreKeyedByTileAndTheRtreeHoldsPolylinesLeavingTheirTile) {
  std::string path;
  auto store = MakeTempStore(&path);
  // "w" crosses the east border of the tile of (kHamburgLat, kHamburgLon); "s" stays inside.
  const GeoBox tile_box =
      store->tiling().Bounds(store->tiling().TileFor(LatLon{kHamburgLat, kHamburgLon}).value());
  const double mid_lat = 0.5 * (tile_box.min_lat_deg + tile_box.max_lat_deg);
  const double mid_lon = 0.5 * (tile_box.min_lon_deg + tile_box.max_lon_deg);
  EditBatch batch;
  batch.upserts.push_back(MakePoint("p", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
  batch.upserts.push_back(MakeLine("w", LandmarkClass::kWall,
                                   {LatLon{mid_lat, tile_box.max_lon_deg - 0.0001},
                                    LatLon{mid_lat, tile_box.max_lon_deg + 0.00005}}));
  batch.upserts.push_back(MakeLine("s", LandmarkClass::kFence,
                                   {LatLon{mid_lat, mid_lon}, LatLon{mid_lat + 0.0001, mid_lon}}));
  const EditResult r = store->Apply(batch).value();
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT id FROM landmark_rtree'"),
            std::to_string(r.upsert_ids[1].value()) + "\n");
  // Both are found by box queries: "s" through its tile, "w" through the R*Tree from the
  // neighbouring tile's side too.
  LandmarkQuery near_s;
  near_s.bbox = GeoBox{mid_lon - 0.00002, mid_lat + 0.00004, mid_lon + 0.00002, mid_lat + 0.00006};
  EXPECT_EQ(Ids(store->QueryLandmarks(near_s).value()),
            std::vector<int64_t>{r.upsert_ids[2].value()});
  LandmarkQuery east;
  east.bbox = GeoBox{tile_box.max_lon_deg + 0.00001, mid_lat - 0.00001,
                     tile_box.max_lon_deg + 0.00003, mid_lat + 0.00001};
  EXPECT_EQ(Ids(store->QueryLandmarks(east).value()),
            std::vector<int64_t>{r.upsert_ids[1].value()});
  EditBatch drop_s;  // Only "w" below.
  drop_s.retirements.push_back(r.upsert_ids[2]);
  ASSERT_TRUE(store->Apply(drop_s).ok());
  EditBatch w_inside;  // "w" moved inside the tile: its R*Tree entry goes.
  w_inside.upserts.push_back(MakeLine("w", LandmarkClass::kWall,
                                      {LatLon{kHamburgLat, kHamburgLon},
                                       LatLon{kHamburgLat, kHamburgLon}}));
  w_inside.upserts[0].geometry_wgs84[1].lat_deg += 1e-6;
  ASSERT_TRUE(store->Apply(w_inside).ok());
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT count(*) FROM landmark_rtree'"), "0\n");
  const std::string schema = CommandOutput("sqlite3 " + path + " '.schema landmarks'");
  EXPECT_NE(schema.find("PRIMARY KEY (master_tile, id)"), std::string::npos) << schema;
  EXPECT_NE(schema.find("WITHOUT ROWID"), std::string::npos) << schema;
  // The tile read is one range of the primary key, no index and no sort.
  const std::string plan = CommandOutput(
      "sqlite3 " + path + " 'EXPLAIN QUERY PLAN SELECT id FROM landmarks WHERE master_tile = 5 "
      "AND state = 0 ORDER BY id'");
  EXPECT_NE(plan.find("USING PRIMARY KEY (master_tile=?)"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("TEMP B-TREE"), std::string::npos) << plan;

  // The wall becomes a point, then a wall again in another tile (the row moves to that tile's
  // key range).
  EditBatch to_point;
  to_point.upserts.push_back(MakePoint("w", LandmarkClass::kWall, kHamburgLat, kHamburgLon));
  to_point.upserts[0].geometry_wgs84 = {LatLon{kHamburgLat, kHamburgLon}};
  to_point.upserts[0].landmark_class = LandmarkClass::kTree;
  ASSERT_TRUE(store->Apply(to_point).ok());
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT count(*) FROM landmark_rtree'"), "0\n");
  LandmarkQuery q;
  q.bbox = GeoBox{kHamburgLon - 0.0001, kHamburgLat - 0.0001, kHamburgLon + 0.0001,
                  kHamburgLat + 0.0001};
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 2u);
  const LatLon far{kHamburgLat + 0.05, kHamburgLon + 0.05};
  EditBatch move;
  move.upserts.push_back(MakeLine("w", LandmarkClass::kWall,
                                  {far, LatLon{far.lat_deg + 0.0001, far.lon_deg}}));
  ASSERT_TRUE(store->Apply(move).ok());
  const Landmark moved = store->GetLandmark(r.upsert_ids[1]).value();
  EXPECT_EQ(moved.master_tile, store->tiling().TileFor(far).value());
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT master_tile FROM landmarks WHERE id = " +
                       std::to_string(moved.id.value()) + "'"),
            std::to_string(moved.master_tile.value()) + "\n");
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 1u);
  q.bbox = GeoBox{far.lon_deg - 0.001, far.lat_deg - 0.001, far.lon_deg + 0.001, far.lat_deg + 0.001};
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 1u);
  EXPECT_EQ(store->GetTile(moved.master_tile).value().landmarks.size(), 1u);
}

TEST(ClusteredStore, IdsStayUniqueAndIncreasingAcrossRolledBackBatches) {
  auto store = MakeTempStore();
  EditBatch a;
  a.upserts.push_back(MakePoint("a", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
  EXPECT_EQ(store->Apply(a).value().upsert_ids[0], LandmarkId(1));
  EditBatch bad;  // Rolled back whole: the id it would have taken is free again.
  bad.upserts.push_back(MakePoint("b", LandmarkClass::kPole, kHamburgLat, kHamburgLon + 0.1));
  bad.upserts.push_back(MakePoint("c", LandmarkClass::kPole, 91.0, kHamburgLon));
  EXPECT_FALSE(store->Apply(bad).ok());
  EditBatch b;
  b.upserts.push_back(MakePoint("b", LandmarkClass::kPole, kHamburgLat, kHamburgLon + 0.1));
  b.upserts.push_back(MakePoint("d", LandmarkClass::kTree, kHamburgLat, kHamburgLon - 0.1));
  const EditResult r = store->Apply(b).value();
  // Ids are given in tile order ("d" lies west of "b"), and come back in input order.
  EXPECT_EQ(r.upsert_ids, (std::vector<LandmarkId>{LandmarkId(3), LandmarkId(2)}));
  EXPECT_EQ(store->GetLandmarkBySourceId("d").value().id, LandmarkId(2));
  EXPECT_EQ(store->GetLandmarkBySourceId("b").value().id, LandmarkId(3));
}

TEST(ClusteredStore, NewFilesTakeThePageSizeAndBadMemoryOptionsAreRefused) {
  std::string path;
  MapStoreOptions options;
  options.page_size_bytes = 16384;
  MakeTempStore(&path, options).reset();
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'PRAGMA page_size'"), "16384\n");
  options.page_size_bytes = 4096;  // An existing file keeps its page size.
  EXPECT_TRUE(OpenMapStore(path, options).ok());
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'PRAGMA page_size'"), "16384\n");
  MapStoreOptions bad;
  bad.page_size_bytes = 5000;
  EXPECT_EQ(OpenMapStore(path, bad).status().code(), Status::Code::kInvalidArgument);
  bad = MapStoreOptions{};
  bad.read_cache_total_mib = 0;
  EXPECT_EQ(OpenMapStore(path, bad).status().code(), Status::Code::kInvalidArgument);
  bad = MapStoreOptions{};
  bad.read_mmap_total_mib = -1;
  EXPECT_EQ(OpenMapStore(path, bad).status().code(), Status::Code::kInvalidArgument);
  // Many small readers still read (at least 256 KiB of page cache each).
  MapStoreOptions many;
  many.read_only = true;
  many.max_read_connections = 64;
  EXPECT_EQ(OpenMapStore(path, many).value()->GetRevision().value(), Revision(0));
}

// The comparable content of a tile and of its changes since a revision.
std::string TileText(const Tile& t) {
  proto::v1::Tile pb;
  ToProto(t, &pb);
  return pb.SerializeAsString();
}

std::string ChangesText(const TileChanges& c) {
  proto::v1::TileChanges pb;
  ToProto(c, &pb);
  return pb.SerializeAsString();
}

// Writes `from` (a version-4 file) as the version-3 program stored it: rowid landmarks table
// with an index by tile, every landmark (points too) in the R*Tree.
void WriteVersion3Copy(const std::string& from, const std::string& to) {
  auto c = sqlite::Connection::Open(to, /*read_only=*/false, /*create=*/true).value();
  ASSERT_TRUE(c->Exec("CREATE TABLE schema_version (version INTEGER PRIMARY KEY, "
                      "applied_unix_s REAL NOT NULL, summary TEXT NOT NULL)").ok());
  for (int v = 1; v <= 3; ++v) {
    ASSERT_TRUE(c->Exec(sqlite::Migrations()[v - 1].sql).ok()) << v;
    ASSERT_TRUE(c->Exec("INSERT INTO schema_version VALUES (" + std::to_string(v) + ", 0, 'v')").ok());
  }
  ASSERT_TRUE(c->Exec("ATTACH '" + from + "' AS v4").ok());
  const char* kColumns =
      "id, source_id, class, state, master_tile, revision, content_hash, geometry, cov_ee_m2, "
      "cov_en_m2, cov_nn_m2, source, dataset, drive_ids, observation_count, first_seen_unix_s, "
      "last_seen_unix_s, properties";
  ASSERT_TRUE(c->Exec(std::string("INSERT INTO landmarks (") + kColumns + ") SELECT " + kColumns +
                      " FROM v4.landmarks ORDER BY id").ok());
  for (const char* table : {"meta", "revisions", "tiles", "border_refs", "class_counts",
                            "change_log", "landmark_rtree"}) {
    ASSERT_TRUE(c->Exec(std::string("INSERT INTO ") + table + " SELECT * FROM v4." + table).ok())
        << table;
  }
  // Version 3 indexed every landmark in the R*Tree (the latest writer: the polylines that leave
  // their tile).
  sqlite::Statement* rest = c->Prepare("SELECT id, geometry FROM landmarks WHERE id NOT IN"
                                       " (SELECT id FROM landmark_rtree)").value();
  std::vector<std::pair<int64_t, GeoBox>> boxes;
  while (rest->Step().value()) {
    GeoBox b = GeoBox::Empty();
    const std::vector<LatLon> g = sqlite::DecodeGeometry(rest->Blob(1)).value();
    for (const LatLon& p : g) b.Extend(p);
    boxes.emplace_back(rest->Int(0), b);
  }
  rest->Reset();
  sqlite::Statement* insert =
      c->Prepare("INSERT INTO landmark_rtree VALUES (?1, ?2, ?3, ?4, ?5)").value();
  for (const auto& [id, b] : boxes) {
    insert->Reset().Bind(1, id).Bind(2, b.min_lon_deg).Bind(3, b.max_lon_deg);
    insert->Bind(4, b.min_lat_deg).Bind(5, b.max_lat_deg);
    ASSERT_TRUE(insert->Run().ok());
  }
  ASSERT_TRUE(c->Exec("DETACH v4").ok());
}

TEST(ClusteredStore, MigratesAVersion3FileKeepingTilesChangesAndQueries) {
  std::string path4;
  auto store = MakeTempStore(&path4);
  FillRandomly(store.get(), 9, 30);
  const Revision head = store->GetRevision().value();
  ASSERT_GT(head.value(), 20);
  const std::vector<TileRef> tiles = store->TilesInBox(AreaBox(), 1000).value();
  ASSERT_GT(tiles.size(), 8u);
  std::vector<std::string> tile_texts, change_texts;
  for (const TileRef& t : tiles) {
    tile_texts.push_back(TileText(store->GetTile(t.id).value()));
    for (int64_t since = 0; since <= head.value(); since += 3) {
      change_texts.push_back(ChangesText(store->GetTileChanges(t.id, Revision(since)).value()));
    }
  }
  LandmarkQuery everything;
  everything.bbox = AreaBox();
  everything.include_inactive = true;
  const std::vector<int64_t> all_ids = Ids(store->QueryLandmarks(everything).value());
  const std::vector<Landmark> all = AllLandmarks(*store);
  ASSERT_EQ(all_ids.size(), all.size());
  const size_t num_lines = static_cast<size_t>(std::count_if(
      all.begin(), all.end(), [](const Landmark& l) { return l.geometry_wgs84.size() > 1; }));
  store.reset();

  const std::string path3 = testing::MakeTempDir("rl_mapdb_v3") + "/v3.sqlite";
  WriteVersion3Copy(path4, path3);
  ASSERT_EQ(CommandOutput("sqlite3 " + path3 + " 'SELECT count(*) FROM landmark_rtree'"),
            std::to_string(all_ids.size()) + "\n");
  ASSERT_EQ(CommandOutput("sqlite3 " + path3 + " 'SELECT max(version) FROM schema_version'"), "3\n");

  auto upgraded = OpenMapStore(path3).value();
  EXPECT_EQ(upgraded->SchemaVersion(), sqlite::LatestSchemaVersion());
  EXPECT_EQ(upgraded->GetRevision().value(), head);
  size_t k = 0;
  for (size_t i = 0; i < tiles.size(); ++i) {
    EXPECT_EQ(TileText(upgraded->GetTile(tiles[i].id).value()), tile_texts[i]) << "tile " << i;
    for (int64_t since = 0; since <= head.value(); since += 3) {
      EXPECT_EQ(ChangesText(upgraded->GetTileChanges(tiles[i].id, Revision(since)).value()),
                change_texts[k++])
          << "tile " << i << " since " << since;
    }
  }
  EXPECT_EQ(Ids(upgraded->QueryLandmarks(everything).value()), all_ids);
  // Migration 4 keeps the polylines in the R*Tree, migration 5 leaves them there.
  EXPECT_EQ(CommandOutput("sqlite3 " + path3 + " 'SELECT count(*) FROM landmark_rtree'"),
            std::to_string(num_lines) + "\n");
  // Writing goes on: new ids after the highest, an edit of an old landmark is a modify.
  EditBatch more;
  more.upserts.push_back(MakePoint("after-upgrade", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
  const EditResult r = upgraded->Apply(more).value();
  EXPECT_EQ(r.upsert_ids[0].value(), all.back().id.value() + 1);
  EXPECT_EQ(r.revision.value(), head.value() + 1);
  upgraded.reset();
  EXPECT_EQ(CommandOutput("sqlite3 " + path3 + " 'PRAGMA integrity_check'"), "ok\n");
  EXPECT_EQ(CommandOutput("sqlite3 " + path3 + " 'SELECT group_concat(version) FROM schema_version'"),
            "1,2,3,4,5\n");
}

// Writes `from` (a file of the latest version) as the version-4 program stored it: one
// change_log row per landmark and revision (no tile_bulk_adds), every polyline in the R*Tree.
void WriteVersion4Copy(const std::string& from, const std::string& to) {
  auto c = sqlite::Connection::Open(to, /*read_only=*/false, /*create=*/true).value();
  ASSERT_TRUE(c->Exec("CREATE TABLE schema_version (version INTEGER PRIMARY KEY, "
                      "applied_unix_s REAL NOT NULL, summary TEXT NOT NULL)").ok());
  for (int v = 1; v <= 4; ++v) {
    ASSERT_TRUE(c->Exec(sqlite::Migrations()[v - 1].sql).ok()) << v;
    ASSERT_TRUE(c->Exec("INSERT INTO schema_version VALUES (" + std::to_string(v) + ", 0, 'v')").ok());
  }
  ASSERT_TRUE(c->Exec("ATTACH '" + from + "' AS v5").ok());
  for (const char* table : {"landmarks", "meta", "revisions", "tiles", "border_refs",
                            "class_counts", "change_log", "landmark_rtree"}) {
    ASSERT_TRUE(c->Exec(std::string("INSERT INTO ") + table + " SELECT * FROM v5." + table).ok())
        << table;
  }
  sqlite::Statement* lines = c->Prepare("SELECT id, geometry FROM landmarks WHERE"
                                        " length(geometry) > 16 AND id NOT IN"
                                        " (SELECT id FROM landmark_rtree)").value();
  std::vector<std::pair<int64_t, GeoBox>> boxes;
  while (lines->Step().value()) {
    GeoBox b = GeoBox::Empty();
    const std::vector<LatLon> g = sqlite::DecodeGeometry(lines->Blob(1)).value();
    for (const LatLon& p : g) b.Extend(p);
    boxes.emplace_back(lines->Int(0), b);
  }
  lines->Reset();
  sqlite::Statement* insert =
      c->Prepare("INSERT INTO landmark_rtree VALUES (?1, ?2, ?3, ?4, ?5)").value();
  for (const auto& [id, b] : boxes) {
    insert->Reset().Bind(1, id).Bind(2, b.min_lon_deg).Bind(3, b.max_lon_deg);
    insert->Bind(4, b.min_lat_deg).Bind(5, b.max_lat_deg);
    ASSERT_TRUE(insert->Run().ok());
  }
  ASSERT_TRUE(c->Exec("DETACH v5").ok());
}

TEST(ClusteredStore, MigratesAVersion4FileKeepingTilesChangesHistoryAndQueries) {
  std::string path5;
  auto store = MakeTempStore(&path5);
  // A bulk load first (its adds are per-tile id ranges in version 5), then random edits.
  EditBatch bulk;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> offset(-0.01, 0.01);
  for (size_t i = 0; i < SqliteMapStore::kBulkLoadMinLandmarks + 100; ++i) {
    const double lat = kHamburgLat + offset(rng), lon = kHamburgLon + offset(rng);
    const std::string id = "bulk:" + std::to_string(i);
    bulk.upserts.push_back(
        i % 4 == 0 ? MakeLine(id, LandmarkClass::kWall, {LatLon{lat, lon}, LatLon{lat + 0.0003, lon}})
                   : MakePoint(id, LandmarkClass::kTree, lat, lon));
  }
  ASSERT_TRUE(store->Apply(bulk).ok());
  FillRandomly(store.get(), 13, 25);
  const Revision head = store->GetRevision().value();
  const std::vector<TileRef> tiles = store->TilesInBox(AreaBox(), 1000).value();
  ASSERT_GT(tiles.size(), 8u);
  std::vector<std::string> tile_texts, change_texts;
  for (const TileRef& t : tiles) {
    tile_texts.push_back(TileText(store->GetTile(t.id).value()));
    for (int64_t since = 0; since <= head.value(); since += 2) {
      change_texts.push_back(ChangesText(store->GetTileChanges(t.id, Revision(since)).value()));
    }
  }
  LandmarkQuery everything;
  everything.bbox = AreaBox();
  everything.include_inactive = true;
  const std::vector<int64_t> all_ids = Ids(store->QueryLandmarks(everything).value());
  auto history_text = [](const MapStore& s, int64_t id) {
    std::string text;
    const std::vector<ChangeRecord> records = s.GetLandmarkHistory(LandmarkId(id)).value();
    for (const ChangeRecord& r : records) {
      text += std::to_string(r.revision.value()) + "/" + std::to_string(static_cast<int>(r.op)) +
              "/" + std::to_string(r.old_master_tile.value()) + "/" +
              std::to_string(r.new_master_tile.value()) + " ";
    }
    return text;
  };
  std::vector<std::string> histories;
  for (size_t i = 0; i < all_ids.size(); i += 7) histories.push_back(history_text(*store, all_ids[i]));
  const std::string change_log = CommandOutput(
      "sqlite3 " + path5 + " 'SELECT * FROM change_log ORDER BY landmark_id, revision' | md5sum");
  ASSERT_NE(CommandOutput("sqlite3 " + path5 + " 'SELECT count(*) FROM tile_bulk_adds'"), "0\n");
  store.reset();

  const std::string path4 = testing::MakeTempDir("rl_mapdb_v4") + "/v4.sqlite";
  WriteVersion4Copy(path5, path4);
  ASSERT_EQ(CommandOutput("sqlite3 " + path4 + " 'SELECT max(version) FROM schema_version'"), "4\n");
  auto upgraded = OpenMapStore(path4).value();
  EXPECT_EQ(upgraded->SchemaVersion(), 5);
  EXPECT_EQ(upgraded->GetRevision().value(), head);
  size_t k = 0;
  for (size_t i = 0; i < tiles.size(); ++i) {
    EXPECT_EQ(TileText(upgraded->GetTile(tiles[i].id).value()), tile_texts[i]) << "tile " << i;
    for (int64_t since = 0; since <= head.value(); since += 2) {
      EXPECT_EQ(ChangesText(upgraded->GetTileChanges(tiles[i].id, Revision(since)).value()),
                change_texts[k++])
          << "tile " << i << " since " << since;
    }
  }
  EXPECT_EQ(Ids(upgraded->QueryLandmarks(everything).value()), all_ids);
  for (size_t i = 0, j = 0; i < all_ids.size(); i += 7, ++j) {
    EXPECT_EQ(history_text(*upgraded, all_ids[i]), histories[j]) << "landmark " << all_ids[i];
  }
  // The change_log view of the migrated file has the rows of the bulk-logged one.
  EXPECT_EQ(CommandOutput("sqlite3 " + path4 +
                       " 'SELECT * FROM change_log ORDER BY landmark_id, revision' | md5sum"),
            change_log);
  // Writing goes on, and a box query still finds every polyline (the R*Tree of version 4 holds
  // them all, the new writer only those leaving their tile).
  EditBatch more;
  more.upserts.push_back(MakeLine("after-upgrade", LandmarkClass::kFence,
                                  {LatLon{kHamburgLat, kHamburgLon},
                                   LatLon{kHamburgLat + 0.0001, kHamburgLon}}));
  ASSERT_TRUE(upgraded->Apply(more).ok());
  EXPECT_EQ(Ids(upgraded->QueryLandmarks(everything).value()).size(), all_ids.size() + 1);
  upgraded.reset();
  EXPECT_EQ(CommandOutput("sqlite3 " + path4 + " 'PRAGMA integrity_check'"), "ok\n");
  EXPECT_EQ(CommandOutput("sqlite3 " + path4 + " 'SELECT group_concat(version) FROM schema_version'"),
            "1,2,3,4,5\n");
}

}  // namespace
}  // namespace rl::mapdb
