#include "localizer/client/tile_client.h"

#include <chrono>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "mapdb/map_store.h"
#include "tests/helpers/server_harness.h"
#include "tests/helpers/test_paths.h"

namespace rl::client {
namespace {

constexpr double kLat = 53.5760;
constexpr double kLon = 9.9558;

mapdb::Landmark Pole(const std::string& source_id, double dlat, double dlon) {
  mapdb::Landmark l;
  l.landmark_class = LandmarkClass::kPole;
  l.geometry_wgs84 = {{kLat + dlat, kLon + dlon}};
  l.provenance.source_id = source_id;
  return l;
}

mapdb::Landmark Wall(const std::string& source_id, LatLon a, LatLon b) {
  mapdb::Landmark l;
  l.landmark_class = LandmarkClass::kWall;
  l.geometry_wgs84 = {a, b};
  l.provenance.source_id = source_id;
  return l;
}

class TileClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("tile_client");
    auto store = mapdb::OpenMapStore(dir_ + "/map.sqlite");
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(*store);
    mapdb::EditBatch batch;
    batch.author = "test";
    // A 3 x 3 km grid of poles, one every ~100 m, and a long wall across many tiles.
    for (int i = -15; i <= 15; ++i) {
      for (int j = -15; j <= 15; ++j) {
        batch.upserts.push_back(
            Pole("p" + std::to_string(i) + "_" + std::to_string(j), i * 0.0009, j * 0.0015));
      }
    }
    batch.upserts.push_back(Wall("long-wall", {kLat + 0.0002, kLon - 0.02}, {kLat + 0.0002, kLon + 0.02}));
    ASSERT_TRUE(store_->Apply(batch).ok());
    StartServer();
  }

  void StartServer() {
    auto server = testing::InProcessServer::Start(*store_);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(*server);
    port_ = server_->port();
  }

  TileClientOptions Options() const {
    TileClientOptions o;
    o.base_url = "http://127.0.0.1:" + std::to_string(port_);
    o.cache_dir = dir_ + "/cache";
    o.radius_m = 300.0;
    o.lookahead_m = 0.0;
    return o;
  }

  // Landmark ids the store has within `radius_m` of the centre's tiles (what the client must
  // hold at least).
  std::set<std::string> StoreIdsNear(double radius_m) {
    auto tiles = store_->TilesInCircle({kLat, kLon}, radius_m, 1000);
    EXPECT_TRUE(tiles.ok());
    std::set<std::string> ids;
    for (const auto& ref : *tiles) {
      auto tile = store_->GetTile(ref.id);
      EXPECT_TRUE(tile.ok());
      for (const auto& l : tile->landmarks) ids.insert(std::to_string(l.id.value()));
    }
    return ids;
  }

  std::string dir_;
  std::unique_ptr<mapdb::MapStore> store_;
  std::unique_ptr<testing::InProcessServer> server_;
  int port_ = 0;
};

TEST_F(TileClientTest, SyncFetchesEveryTileOfTheAreaAndBorderPolylines) {
  auto client = TileClient::Start(Options());
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());
  const auto map = (*client)->Landmarks();
  std::set<std::string> have;
  bool wall = false;
  for (const auto& f : map->features) {
    have.insert(f.id);
    wall |= f.properties.Find("source_id")->as_string() == "long-wall";
  }
  for (const auto& id : StoreIdsNear(300.0)) EXPECT_EQ(have.count(id), 1u) << id;
  EXPECT_TRUE(wall) << "a wall crossing the area must come with its master tile";
  const auto stats = (*client)->stats();
  EXPECT_GT(stats.tile_downloads, 0);
  EXPECT_EQ(stats.change_sets_applied, 0);
}

TEST_F(TileClientTest, SecondSyncSendsNoTileRequestsAndChangesComeAsDifferences) {
  auto client = TileClient::Start(Options());
  ASSERT_TRUE(client.ok());
  ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());
  const auto downloads = (*client)->stats().tile_downloads;
  ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());
  EXPECT_EQ((*client)->stats().tile_downloads, downloads);

  // Move one pole by ~5 m and add one: the client gets them through /changes?since=.
  mapdb::EditBatch edit;
  edit.author = "test";
  edit.upserts.push_back(Pole("p0_0", 0.00004, 0.0));
  edit.upserts.push_back(Pole("new-pole", 0.0003, 0.0003));
  auto result = store_->Apply(edit);
  ASSERT_TRUE(result.ok());
  ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());
  EXPECT_GE((*client)->stats().change_sets_applied, 1);
  const auto map = (*client)->Landmarks();
  bool moved = false, added = false;
  for (const auto& f : map->features) {
    const std::string sid = f.properties.Find("source_id")->as_string();
    if (sid == "p0_0") moved = std::abs(f.geometry[0].lat_deg - (kLat + 0.00004)) < 1e-9;
    if (sid == "new-pole") added = true;
  }
  EXPECT_TRUE(moved);
  EXPECT_TRUE(added);
}

TEST_F(TileClientTest, CacheSurvivesRestartAndServesWithTheServerDown) {
  size_t count = 0;
  {
    auto client = TileClient::Start(Options());
    ASSERT_TRUE(client.ok());
    ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());
    count = (*client)->Landmarks()->features.size();
    ASSERT_GT(count, 0u);
  }
  server_.reset();  // The server is gone.
  auto options = Options();
  options.http.connect_timeout_s = 0.2;
  options.http.read_timeout_s = 0.2;
  auto client = TileClient::Start(options);
  ASSERT_TRUE(client.ok());
  EXPECT_EQ((*client)->Landmarks()->features.size(), count);
  const auto start = std::chrono::steady_clock::now();
  const Status st = (*client)->SyncArea({kLat, kLon}, 300.0);
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(st.code(), Status::Code::kUnavailable) << st.ToString();
  EXPECT_LT(took_s, 5.0) << "a dead server must fail fast, not hang";
  EXPECT_EQ((*client)->Landmarks()->features.size(), count);
}

TEST_F(TileClientTest, WorkerFollowsThePositionWithoutBlockingTheCaller) {
  auto options = Options();
  options.lookahead_m = 150.0;
  auto client = TileClient::Start(options);
  ASSERT_TRUE(client.ok());
  const auto start = std::chrono::steady_clock::now();
  (*client)->UpdatePosition({kLat, kLon}, 0.0);
  const double call_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(call_s, 0.05);
  ASSERT_TRUE((*client)->WaitForSync(10.0)) << (*client)->stats().last_error;
  EXPECT_GT((*client)->Landmarks()->features.size(), 10u);
  EXPECT_EQ((*client)->stats().syncs, 1);
}

TEST_F(TileClientTest, CorruptCacheFilesAreDroppedWithAWarning) {
  {
    auto client = TileClient::Start(Options());
    ASSERT_TRUE(client.ok());
    ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());
  }
  // Truncate one cached tile.
  std::string victim;
  for (const auto& e : std::filesystem::directory_iterator(dir_ + "/cache")) victim = e.path();
  ASSERT_FALSE(victim.empty());
  std::filesystem::resize_file(victim, 20);
  auto client = TileClient::Start(Options());
  ASSERT_TRUE(client.ok());
  ASSERT_EQ((*client)->cache_warnings().size(), 1u);
  EXPECT_NE((*client)->cache_warnings()[0].find("corrupt"), std::string::npos);
  ASSERT_TRUE((*client)->SyncArea({kLat, kLon}, 300.0).ok());  // Fetched again.
}

TEST(TileClientOptions, RejectsBadSettings) {
  TileClientOptions o;
  o.base_url = "https://example:443";
  EXPECT_FALSE(o.Validate().ok());
  o.base_url = "http://127.0.0.1:99999";
  EXPECT_FALSE(o.Validate().ok());
  o.base_url = "http://127.0.0.1:8080";
  EXPECT_TRUE(o.Validate().ok());
  o.radius_m = std::nan("");
  EXPECT_FALSE(o.Validate().ok());
}

TEST(ApplyTileChanges, RejectsChangesForAnotherRevision) {
  proto::v1::Tile tile;
  tile.set_id(7);
  tile.set_revision(3);
  proto::v1::TileChanges changes;
  changes.set_tile_id(7);
  changes.set_since_revision(2);
  EXPECT_EQ(ApplyTileChanges(changes, &tile).code(), Status::Code::kFailedPrecondition);
  changes.set_since_revision(3);
  changes.set_to_revision(5);
  auto* l = changes.add_added();
  l->set_id(11);
  ASSERT_TRUE(ApplyTileChanges(changes, &tile).ok());
  EXPECT_EQ(tile.revision(), 5);
  EXPECT_EQ(tile.landmarks_size(), 1);
}

}  // namespace
}  // namespace rl::client
