#include "mapdb/sqlite_map_store.h"

#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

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

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}


TEST(SqliteMapStore, MigratesAnEmptyFileToTheLatestSchema) {
  std::string path;
  auto store = MakeTempStore(&path);
  EXPECT_EQ(store->SchemaVersion(), sqlite::LatestSchemaVersion());
  EXPECT_EQ(store->GetRevision().value(), Revision(0));
  const MapInfo info = store->GetMapInfo().value();
  EXPECT_EQ(info.landmark_count, 0);
  EXPECT_FALSE(info.bounds.has_value());
  EXPECT_EQ(info.tile_level, Tiling::kDefaultLevel);
  store.reset();
  // The sqlite3 tool sees every migration, WAL mode and the R*Tree.
  std::string all_versions;
  for (const sqlite::Migration& m : sqlite::Migrations()) {
    all_versions += (all_versions.empty() ? "" : ",") + std::to_string(m.version);
  }
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT group_concat(version) FROM schema_version'"),
            all_versions + "\n");
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'PRAGMA journal_mode'"), "wal\n");
  EXPECT_NE(CommandOutput("sqlite3 " + path + " .schema").find("USING rtree"), std::string::npos);
  // Reopening migrates nothing and keeps the level even when another one is asked for.
  MapStoreOptions other;
  other.tile_level = 14;
  auto again = OpenMapStore(path, other).value();
  EXPECT_EQ(again->tiling().level(), Tiling::kDefaultLevel);
}

TEST(SqliteMapStore, RefusesANewerSchemaAndAMissingFileWhenReadOnly) {
  std::string path;
  MakeTempStore(&path).reset();
  ASSERT_EQ(CommandOutput("sqlite3 " + path +
                       " \"INSERT INTO schema_version VALUES (99, 0, 'future')\" && echo ok"),
            "ok\n");
  const auto newer = OpenMapStore(path);
  ASSERT_FALSE(newer.ok());
  EXPECT_EQ(newer.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(newer.status().message().find("99"), std::string::npos);
  MapStoreOptions ro;
  ro.read_only = true;
  EXPECT_EQ(OpenMapStore(path + ".missing", ro).status().code(), Status::Code::kNotFound);
  EXPECT_FALSE(OpenMapStore("postgresql://host/db").ok());
}

TEST(SqliteMapStore, UpsertGetAndTileContent) {
  auto store = MakeTempStore();
  EditBatch batch;
  batch.author = "test";
  batch.upserts.push_back(MakePoint("osm:node/1", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
  batch.upserts.push_back(MakePoint("osm:node/2", LandmarkClass::kTree, kHamburgLat + 0.0001, kHamburgLon));
  const EditResult r = store->Apply(batch).value();
  EXPECT_EQ(r.revision, Revision(1));
  EXPECT_EQ(r.added, 2);
  ASSERT_EQ(r.upsert_ids.size(), 2u);

  const Landmark pole = store->GetLandmark(r.upsert_ids[0]).value();
  EXPECT_EQ(pole.provenance.source_id, "osm:node/1");
  EXPECT_EQ(pole.revision, Revision(1));
  EXPECT_EQ(pole.master_tile, store->tiling().TileFor(LatLon{kHamburgLat, kHamburgLon}).value());
  ASSERT_EQ(pole.geometry_in_tile_m.size(), 1u);
  // The tile frame is centred on the tile: coordinates within half a tile (~182 m).
  EXPECT_LT(pole.geometry_in_tile_m[0].cwiseAbs().maxCoeff(), 190.0);
  EXPECT_EQ(store->GetLandmarkBySourceId("osm:node/2").value().id, r.upsert_ids[1]);
  EXPECT_EQ(store->GetLandmark(LandmarkId(999)).status().code(), Status::Code::kNotFound);

  const Tile tile = store->GetTile(pole.master_tile).value();
  EXPECT_EQ(tile.revision, Revision(1));
  ASSERT_EQ(tile.landmarks.size(), 2u);
  EXPECT_EQ(tile.landmarks[0].id, r.upsert_ids[0]);
  EXPECT_TRUE(tile.bounds.Contains(tile.landmarks[0].geometry_wgs84[0]));

  const MapInfo info = store->GetMapInfo().value();
  EXPECT_EQ(info.revision, Revision(1));
  EXPECT_EQ(info.landmark_count, 2);
  EXPECT_EQ(info.active_per_class[static_cast<int>(LandmarkClass::kPole)], 1);
  EXPECT_EQ(info.active_per_class[static_cast<int>(LandmarkClass::kTree)], 1);
  EXPECT_EQ(info.tile_count, 1);
  ASSERT_TRUE(info.bounds.has_value());
  EXPECT_TRUE(info.bounds->Contains(LatLon{kHamburgLat, kHamburgLon}));
}

TEST(SqliteMapStore, ReUpsertingTheSameContentChangesNothing) {
  auto store = MakeTempStore();
  EditBatch batch;
  batch.upserts.push_back(MakePoint("osm:node/1", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
  const EditResult first = store->Apply(batch).value();
  const EditResult second = store->Apply(batch).value();
  EXPECT_EQ(second.revision, first.revision);
  EXPECT_EQ(second.unchanged, 1);
  EXPECT_EQ(second.added + second.modified, 0);
  EXPECT_EQ(second.upsert_ids, first.upsert_ids);
  EXPECT_EQ(store->GetRevisionsSince(Revision(0), 10).value().size(), 1u);
  batch.upserts[0].properties_json = R"({"highway":"street_lamp"})";
  const EditResult third = store->Apply(batch).value();
  EXPECT_EQ(third.revision, Revision(2));
  EXPECT_EQ(third.modified, 1);
  const std::vector<ChangeRecord> history = store->GetLandmarkHistory(first.upsert_ids[0]).value();
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[0].op, ChangeOp::kAdd);
  EXPECT_EQ(history[1].op, ChangeOp::kModify);
}

// A large first batch into an empty store is a bulk load (its secondary indexes are built after
// the rows): the store must end up exactly as with the ordinary write path.
EditBatch BulkBatch(size_t n) {
  EditBatch batch;
  batch.author = "test";
  for (size_t i = 0; i < n; ++i) {
    // Spread over a few tiles (~0.02 deg); every tenth landmark a wall, some across borders.
    const double lat = kHamburgLat + 0.00002 * static_cast<double>((i * 7919) % 1000);
    const double lon = kHamburgLon + 0.00002 * static_cast<double>((i * 104729) % 1000);
    const std::string id = "osm:node/" + std::to_string(1000000 - i);
    if (i % 10 == 0) {
      batch.upserts.push_back(MakeLine(id, LandmarkClass::kWall, {{lat, lon}, {lat + 0.0005, lon + 0.0005}}));
    } else {
      batch.upserts.push_back(MakePoint(id, LandmarkClass::kPole, lat, lon));
    }
    Landmark& l = batch.upserts.back();  // Content that differs from row to row.
    l.covariance_en_m2 = IsotropicCovariance(0.2 + 0.001 * static_cast<double>(i % 100));
    l.evidence.observation_count = static_cast<int64_t>(i % 5);
    l.properties_json = R"({"n":")" + std::to_string(i) + R"("})";
  }
  return batch;
}

TEST(SqliteMapStore, BulkLoadIntoAnEmptyStoreMatchesTheOrdinaryWritePath) {
  const size_t n = SqliteMapStore::kBulkLoadMinLandmarks + 500;
  const EditBatch batch = BulkBatch(n);
  std::string bulk_path, small_path;
  auto bulk = MakeTempStore(&bulk_path);
  auto small = MakeTempStore(&small_path);
  auto indexes = [&](const std::string& path) {
    return CommandOutput("sqlite3 " + path + " \"SELECT name, sql FROM sqlite_master WHERE"
                      " type = 'index' ORDER BY name\"");
  };
  const std::string fresh_indexes = indexes(bulk_path);
  ASSERT_NE(fresh_indexes.find("landmarks_by_source_id"), std::string::npos);

  // A bulk batch that fails rolls back whole, dropped indexes included.
  EditBatch bad = batch;
  bad.upserts.back().geometry_wgs84[0].lat_deg = std::nan("");
  ASSERT_FALSE(bulk->Apply(bad).ok());
  EXPECT_EQ(indexes(bulk_path), fresh_indexes);
  EXPECT_EQ(bulk->GetRevision().value(), Revision(0));

  const EditResult r = bulk->Apply(batch).value();
  EXPECT_EQ(r.revision, Revision(1));
  EXPECT_EQ(r.added, static_cast<int64_t>(n));
  EXPECT_EQ(indexes(bulk_path), fresh_indexes);
  for (size_t start = 0; start < n; start += 100) {
    EditBatch part;
    part.upserts.assign(batch.upserts.begin() + static_cast<std::ptrdiff_t>(start),
                        batch.upserts.begin() + static_cast<std::ptrdiff_t>(std::min(n, start + 100)));
    ASSERT_TRUE(small->Apply(part).ok());
  }
  EXPECT_EQ(bulk->GetMapInfo().value().landmark_count, small->GetMapInfo().value().landmark_count);
  EXPECT_EQ(bulk->GetMapInfo().value().tile_count, small->GetMapInfo().value().tile_count);
  EXPECT_EQ(indexes(small_path), fresh_indexes);
  EXPECT_EQ(CommandOutput("sqlite3 " + bulk_path + " 'PRAGMA integrity_check'"), "ok\n");

  // Every landmark reads back as written (its content hash covers class, geometry, covariance,
  // provenance, evidence, state and properties), like the ordinary path's.
  for (size_t i = 0; i < n; ++i) {
    const Landmark got = bulk->GetLandmark(r.upsert_ids[i]).value();
    ASSERT_EQ(ContentHash(got), ContentHash(batch.upserts[i])) << "upsert " << i;
    ASSERT_EQ(ContentHash(got),
              ContentHash(small->GetLandmarkBySourceId(got.provenance.source_id).value()));
  }
  // Ids and source ids found through the rebuilt indexes; every tile's changes since revision 0
  // are its content, and its source ids are those of the other store's tile.
  for (size_t i = 0; i < n; i += 97) {
    EXPECT_EQ(bulk->GetLandmark(r.upsert_ids[i]).value().provenance.source_id,
              batch.upserts[i].provenance.source_id);
    EXPECT_EQ(bulk->GetLandmarkBySourceId(batch.upserts[i].provenance.source_id).value().id,
              r.upsert_ids[i]);
  }
  const GeoBox all{kHamburgLon - 0.01, kHamburgLat - 0.01, kHamburgLon + 0.03, kHamburgLat + 0.03};
  const std::vector<TileRef> tiles = bulk->TilesInBox(all, 1000).value();
  ASSERT_GT(tiles.size(), 1u);
  for (const TileRef& ref : tiles) {
    const Tile tile = bulk->GetTile(ref.id).value();
    Tile rebuilt;
    rebuilt.id = tile.id;
    const TileChanges changes = bulk->GetTileChanges(ref.id, Revision(0)).value();
    ApplyTileChanges(changes, &rebuilt);
    ASSERT_EQ(rebuilt.landmarks.size(), tile.landmarks.size());
    std::set<std::string> a, b;
    for (const Landmark& l : tile.landmarks) a.insert(l.provenance.source_id);
    const Tile other = small->GetTile(ref.id).value();
    for (const Landmark& l : other.landmarks) b.insert(l.provenance.source_id);
    EXPECT_EQ(a, b);
  }
  // Re-importing changes nothing; a later large batch is an ordinary write.
  const EditResult again = bulk->Apply(batch).value();
  EXPECT_EQ(again.revision, Revision(1));
  EXPECT_EQ(again.unchanged, static_cast<int64_t>(n));
  EXPECT_EQ(again.upsert_ids, r.upsert_ids);
  EditBatch edited = batch;
  for (Landmark& l : edited.upserts) l.properties_json = R"({"v":"2"})";
  const EditResult second = bulk->Apply(edited).value();
  EXPECT_EQ(second.modified, static_cast<int64_t>(n));
  EXPECT_EQ(second.upsert_ids, r.upsert_ids);
  EXPECT_EQ(bulk->GetLandmarkHistory(r.upsert_ids[0]).value().size(), 2u);
}

TEST(SqliteMapStore, InvalidBatchIsRejectedWhole) {
  auto store = MakeTempStore();
  EditBatch batch;
  batch.upserts.push_back(MakePoint("osm:node/1", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
  batch.upserts.push_back(MakePoint("osm:node/2", LandmarkClass::kPole, std::nan(""), kHamburgLon));
  const StatusOr<EditResult> r = store->Apply(batch);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("upsert 1"), std::string::npos);
  EXPECT_NE(r.status().message().find("osm:node/2"), std::string::npos);
  EXPECT_EQ(store->GetRevision().value(), Revision(0));
  EXPECT_EQ(store->GetLandmarkBySourceId("osm:node/1").status().code(), Status::Code::kNotFound);
  EditBatch retire;
  retire.retirements.push_back(LandmarkId(5));
  EXPECT_EQ(store->Apply(retire).status().code(), Status::Code::kNotFound);
}

TEST(SqliteMapStore, BboxQueryFiltersByAreaClassAndState) {
  auto store = MakeTempStore();
  EditBatch batch;
  for (int i = 0; i < 50; ++i) {
    const double lat = kHamburgLat + 0.0002 * (i % 10);
    const double lon = kHamburgLon + 0.0003 * (i / 10);
    batch.upserts.push_back(MakePoint("p" + std::to_string(i),
                                      i % 2 ? LandmarkClass::kTree : LandmarkClass::kPole, lat, lon));
  }
  batch.upserts.push_back(MakeLine("w", LandmarkClass::kWall,
                                   {LatLon{kHamburgLat - 0.001, kHamburgLon - 0.001},
                                    LatLon{kHamburgLat - 0.0005, kHamburgLon + 0.0001}}));
  const EditResult r = store->Apply(batch).value();
  LandmarkQuery q;
  q.bbox = GeoBox{kHamburgLon - 0.00001, kHamburgLat - 0.00001, kHamburgLon + 0.00031,
                  kHamburgLat + 0.00041};  // i%10 in 0..2, i/10 in 0..1: 6 points.
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 6u);
  q.classes = {LandmarkClass::kTree};  // Odd i: 1 and 11.
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 2u);
  q.classes = {};
  q.max_results = 4;
  const LandmarkList limited = store->QueryLandmarks(q).value();
  EXPECT_EQ(limited.landmarks.size(), 4u);
  EXPECT_TRUE(limited.truncated);
  // The wall's box reaches into a box that holds none of its vertices.
  LandmarkQuery wq;
  wq.bbox = GeoBox{kHamburgLon - 0.0006, kHamburgLat - 0.0008, kHamburgLon - 0.0004, kHamburgLat - 0.0007};
  const LandmarkList walls = store->QueryLandmarks(wq).value();
  ASSERT_EQ(walls.landmarks.size(), 1u);
  EXPECT_EQ(walls.landmarks[0].provenance.source_id, "w");
  // Retired landmarks leave answers unless asked for.
  EditBatch retire;
  retire.retirements.push_back(r.upsert_ids[0]);
  ASSERT_TRUE(store->Apply(retire).ok());
  q.max_results = 100;
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 5u);
  q.include_inactive = true;
  EXPECT_EQ(store->QueryLandmarks(q).value().landmarks.size(), 6u);
  EXPECT_FALSE(store->QueryLandmarks(LandmarkQuery{GeoBox{1, 1, 0, 0}, {}, false, 10}).ok());
}

TEST(SqliteMapStore, WallAcrossBordersIsServedOnceAndReferencedByTheOtherTiles) {
  auto store = MakeTempStore();
  const Tiling& tiling = store->tiling();
  const TileId home = tiling.TileFor(LatLon{kHamburgLat, kHamburgLon}).value();
  const GeoBox b = tiling.Bounds(home);
  const double lat = 0.5 * (b.min_lat_deg + b.max_lat_deg);
  const double w = b.max_lon_deg - b.min_lon_deg;
  EditBatch batch;
  batch.upserts.push_back(MakeLine("wall", LandmarkClass::kWall,
                                   {LatLon{lat, b.min_lon_deg + 0.2 * w},
                                    LatLon{lat, b.max_lon_deg + 0.5 * w}}));
  const LandmarkId id = store->Apply(batch).value().upsert_ids[0];
  const Landmark wall = store->GetLandmark(id).value();
  const std::vector<TileId> touched = tiling.TilesTouched(wall.geometry_wgs84).value();
  ASSERT_EQ(touched.size(), 2u);
  int served = 0, referenced = 0;
  for (TileId t : touched) {
    const Tile tile = store->GetTile(t).value();
    served += static_cast<int>(tile.landmarks.size());
    for (const BorderRef& ref : tile.border_refs) {
      EXPECT_EQ(ref.landmark_id, id);
      EXPECT_EQ(ref.master_tile, wall.master_tile);
      ++referenced;
    }
  }
  EXPECT_EQ(served, 1);
  EXPECT_EQ(referenced, 1);
  // Tiles covering the area list both.
  EXPECT_EQ(store->TilesInBox(b, 100).value().size(), 2u);
}

TEST(SqliteMapStore, TileFrameIsTheTransverseMercatorCentredOnTheTile) {
  auto store = MakeTempStore();
  const Tiling& tiling = store->tiling();
  EditBatch batch;
  std::vector<LatLon> points;
  for (double lat : {0.3, 49.0, kHamburgLat, 70.5}) {
    const GeoBox b = tiling.Bounds(tiling.TileFor(LatLon{lat, kHamburgLon}).value());
    // Near the tile's corners, where the frame is farthest from its origin.
    points.push_back(LatLon{b.min_lat_deg + 1e-7, b.min_lon_deg + 1e-7});
    points.push_back(LatLon{b.max_lat_deg - 1e-7, b.max_lon_deg - 1e-7});
  }
  for (size_t i = 0; i < points.size(); ++i) {
    batch.upserts.push_back(MakePoint("f" + std::to_string(i), LandmarkClass::kPole,
                                      points[i].lat_deg, points[i].lon_deg));
  }
  const EditResult r = store->Apply(batch).value();
  for (size_t i = 0; i < points.size(); ++i) {
    const Landmark l = store->GetLandmark(r.upsert_ids[i]).value();
    const auto frame = Projection::LocalTransverseMercator(tiling.Center(l.master_tile)).value();
    const Eigen::Vector2d expected = frame->Forward(points[i]).value();
    ASSERT_EQ(l.geometry_in_tile_m.size(), 1u);
    // The column projection (lat_0 = 0) shifted to the tile centre agrees with PROJ's frame
    // of the tile to a few micrometres (series truncation of the tmerc algorithm).
    EXPECT_NEAR((l.geometry_in_tile_m[0] - expected).norm(), 0.0, 1e-5) << "point " << i;
    EXPECT_GT(expected.norm(), 50.0);
  }
}

TEST(SqliteMapStore, TileIdErrorsDistinguishMalformedFromEmpty) {
  auto store = MakeTempStore();
  EXPECT_EQ(store->GetTile(TileId(12)).status().code(), Status::Code::kInvalidArgument);
  const TileId empty = store->tiling().TileFor(LatLon{0.0, 0.0}).value();
  EXPECT_EQ(store->GetTile(empty).status().code(), Status::Code::kNotFound);
  EXPECT_EQ(store->GetTileChanges(empty, Revision(5)).status().code(), Status::Code::kOutOfRange);
  EXPECT_EQ(store->TilesInBox(GeoBox{-10, -10, 10, 10}, 1000).status().code(),
            Status::Code::kResourceExhausted);
}

TEST(SqliteMapStore, ReadOnlyStoreNeverWritesTheFile) {
  std::string path;
  {
    auto store = MakeTempStore(&path);
    EditBatch batch;
    batch.upserts.push_back(MakePoint("a", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
    ASSERT_TRUE(store->Apply(batch).ok());
  }  // Closing checkpoints the WAL into the main file.
  const std::string before = ReadFile(path);
  {
    MapStoreOptions ro;
    ro.read_only = true;
    auto store = OpenMapStore(path, ro).value();
    const TileId t = store->tiling().TileFor(LatLon{kHamburgLat, kHamburgLon}).value();
    for (int i = 0; i < 20; ++i) {
      ASSERT_TRUE(store->GetTile(t).ok());
      ASSERT_TRUE(store->GetMapInfo().ok());
      ASSERT_TRUE(store->GetTileChanges(t, Revision(0)).ok());
    }
    EditBatch batch;
    batch.upserts.push_back(MakePoint("b", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
    EXPECT_EQ(store->Apply(batch).status().code(), Status::Code::kFailedPrecondition);
  }
  EXPECT_EQ(ReadFile(path), before);
  // A read connection refuses writes even through raw SQL.
  auto conn = sqlite::Connection::Open(path, /*read_only=*/true, /*create=*/false).value();
  EXPECT_FALSE(conn->Exec("DELETE FROM landmarks").ok());
}

TEST(SqliteMapStore, ManyThreadsReadWhileOneWrites) {
  auto store = MakeTempStore();
  const TileId t = store->tiling().TileFor(LatLon{kHamburgLat, kHamburgLon}).value();
  {
    EditBatch batch;
    batch.upserts.push_back(MakePoint("seed", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0}, reads{0};
  std::vector<std::thread> readers;
  for (int k = 0; k < 6; ++k) {
    readers.emplace_back([&] {
      Revision last(0);
      while (!stop) {
        StatusOr<Tile> tile = store->GetTile(t);
        if (!tile.ok() || tile->revision < last ||
            static_cast<int64_t>(tile->landmarks.size()) != tile->revision.value()) {
          ++failures;  // Each revision adds one landmark: a snapshot must agree with itself.
        } else {
          last = tile->revision;
        }
        ++reads;
      }
    });
  }
  for (int i = 0; i < 40; ++i) {
    EditBatch batch;
    batch.upserts.push_back(MakePoint("p" + std::to_string(i), LandmarkClass::kPole,
                                      kHamburgLat + 1e-6 * i, kHamburgLon));
    ASSERT_TRUE(store->Apply(batch).ok());
    // Let the readers catch up so reads interleave with writes even on a loaded machine.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (reads.load() < 3 * (i + 1) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  stop = true;
  for (std::thread& th : readers) th.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GE(reads.load(), 120);
  EXPECT_EQ(store->GetTile(t).value().landmarks.size(), 41u);
}

TEST(SqliteMapStore, MigratesAVersion1FileToTheLatestVersion) {
  const std::string path = testing::MakeTempDir("rl_mapdb") + "/v1.sqlite";
  {
    // A file as a version-1 program left it: migration 1 only, one landmark row.
    auto c = sqlite::Connection::Open(path, /*read_only=*/false, /*create=*/true).value();
    ASSERT_TRUE(c->Exec("CREATE TABLE schema_version (version INTEGER PRIMARY KEY, "
                        "applied_unix_s REAL NOT NULL, summary TEXT NOT NULL)").ok());
    ASSERT_TRUE(c->Exec(sqlite::Migrations()[0].sql).ok());
    ASSERT_TRUE(c->Exec("INSERT INTO schema_version VALUES (1, 0, 'v1');"
                        "INSERT INTO meta VALUES ('tile_level', '16');").ok());
  }
  MapStoreOptions ro;
  ro.read_only = true;
  const auto old = OpenMapStore(path, ro);
  ASSERT_FALSE(old.ok());  // A reader does not migrate: it says how to.
  EXPECT_EQ(old.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(old.status().message().find("mapctl migrate"), std::string::npos);
  {
    auto store = OpenMapStore(path).value();
    EXPECT_EQ(store->SchemaVersion(), sqlite::LatestSchemaVersion());
    EditBatch batch;
    batch.upserts.push_back(MakePoint("keep", LandmarkClass::kPole, kHamburgLat, kHamburgLon));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT count(*) FROM change_proposals'"), "0\n");
  EXPECT_TRUE(OpenMapStore(path, ro).value()->GetLandmarkBySourceId("keep").ok());
}

TEST(SqliteMapStore, CircleAndRevisionQueries) {
  auto store = MakeTempStore();
  for (int i = 0; i < 3; ++i) {
    EditBatch batch;
    batch.author = "op" + std::to_string(i);
    batch.comment = "edit " + std::to_string(i);
    batch.upserts.push_back(MakePoint("p" + std::to_string(i), LandmarkClass::kPole,
                                      kHamburgLat + 0.01 * i, kHamburgLon));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  const std::vector<RevisionInfo> revs = store->GetRevisionsSince(Revision(1), 10).value();
  ASSERT_EQ(revs.size(), 2u);
  EXPECT_EQ(revs[0].revision, Revision(2));
  EXPECT_EQ(revs[0].author, "op1");
  EXPECT_EQ(revs[1].comment, "edit 2");
  EXPECT_EQ(revs[1].num_changes, 1);
  // 100 m around the first point finds its tile only; 2.5 km finds all three tiles.
  const std::vector<TileRef> near =
      store->TilesInCircle(LatLon{kHamburgLat, kHamburgLon}, 100.0, 100).value();
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].revision, Revision(1));
  EXPECT_EQ(store->TilesInCircle(LatLon{kHamburgLat + 0.01, kHamburgLon}, 2500.0, 1000).value().size(), 3u);
  EXPECT_EQ(store->GetTileRef(near[0].id).value().revision, Revision(1));
}

TEST(SqliteMapStore, QueryAgreesWithTheSqlite3Tool) {
  std::string path;
  auto store = MakeTempStore(&path);
  EditBatch batch;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.004, 0.004);
  for (int i = 0; i < 300; ++i) {
    batch.upserts.push_back(MakePoint("p" + std::to_string(i), LandmarkClass::kPole,
                                      kHamburgLat + u(rng), kHamburgLon + u(rng)));
  }
  int walls_leaving_their_tile = 0;
  for (int i = 0; i < 200; ++i) {  // Walls of ~85 m.
    const double lat = kHamburgLat + u(rng), lon = kHamburgLon + u(rng);
    batch.upserts.push_back(MakeLine("w" + std::to_string(i), LandmarkClass::kWall,
                                     {LatLon{lat, lon}, LatLon{lat + 0.0005, lon + 0.001}}));
    walls_leaving_their_tile +=
        store->tiling().TilesTouched(batch.upserts.back().geometry_wgs84).value().size() > 1;
  }
  ASSERT_GT(walls_leaving_their_tile, 20);
  ASSERT_TRUE(store->Apply(batch).ok());
  const TileId t = store->tiling().TileFor(LatLon{kHamburgLat, kHamburgLon}).value();
  const Tile tile = store->GetTile(t).value();
  std::string ours;
  for (const Landmark& l : tile.landmarks) ours += std::to_string(l.id.value()) + "\n";
  const std::string theirs = CommandOutput(
      "sqlite3 " + path + " 'SELECT id FROM landmarks WHERE master_tile = " +
      std::to_string(t.value()) + " AND state = 0 ORDER BY id'");
  EXPECT_EQ(ours, theirs);
  EXPECT_GT(tile.landmarks.size(), 10u);
  // The walls of the bbox query that the R*Tree holds against the R*Tree queried by the tool (a
  // box with a margin: the tool sees float32 boxes, so only walls well inside or outside are
  // compared). The R*Tree holds the walls that leave their master tile only (schema version 5).
  LandmarkQuery q;
  q.bbox = GeoBox{kHamburgLon - 0.004, kHamburgLat - 0.003, kHamburgLon + 0.002, kHamburgLat + 0.003};
  q.classes = {LandmarkClass::kWall};
  const LandmarkList list = store->QueryLandmarks(q).value();
  int ours_in_rtree = 0;
  for (const Landmark& l : list.landmarks) {
    ours_in_rtree += store->tiling().TilesTouched(l.geometry_wgs84).value().size() > 1;
  }
  char sql[512];
  std::snprintf(sql, sizeof(sql),
                "SELECT count(*) FROM landmark_rtree WHERE max_lon >= %.9f AND min_lon <= %.9f "
                "AND max_lat >= %.9f AND min_lat <= %.9f",
                q.bbox.min_lon_deg, q.bbox.max_lon_deg, q.bbox.min_lat_deg, q.bbox.max_lat_deg);
  const int tool_count = std::atoi(CommandOutput("sqlite3 " + path + " '" + sql + "'").c_str());
  EXPECT_NEAR(ours_in_rtree, tool_count, 1);
  EXPECT_GT(tool_count, 10);
  EXPECT_GT(static_cast<int>(list.landmarks.size()), tool_count);  // Walls inside one tile too.
  EXPECT_EQ(CommandOutput("sqlite3 " + path + " 'SELECT count(*) FROM landmark_rtree'"),
            std::to_string(walls_leaving_their_tile) + "\n");
}

}  // namespace
}  // namespace rl::mapdb
