// The mapserver binary as a child process: flags, access log, and clean shutdown on signals.
#include <signal.h>

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "proto/tile.pb.h"
#include "tests/helpers/server_harness.h"
#include "tests/helpers/server_test_map.h"
#include "tests/helpers/test_paths.h"

namespace rl::server {
namespace {

using testing::MapserverProcess;
using testing::RunMapserver;

class MapserverProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<testing::ServerTestMap> map = testing::MakeServerTestMap(150, /*seed=*/5);
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    map_ = std::move(*map);
    tiles_ = *map_.store->TilesInBox(testing::ServerTestArea(), 1000);
  }
  testing::ServerTestMap map_;
  std::vector<mapdb::TileRef> tiles_;
};

TEST_F(MapserverProcessTest, HelpExitsZeroAndListsTheFlags) {
  const auto run = RunMapserver({"--help"});
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->first, 0);
  for (const char* flag : {"--db", "--listen", "--threads", "--log-level"}) {
    EXPECT_NE(run->second.find(flag), std::string::npos) << flag << " in\n" << run->second;
  }
}

TEST_F(MapserverProcessTest, BadCommandLinesFailWithAMessage) {
  auto run = RunMapserver({});
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->first, 2);
  EXPECT_NE(run->second.find("db"), std::string::npos) << run->second;

  run = RunMapserver({"--db", map_.path, "--listen", "localhost"});
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->first, 2);
  EXPECT_NE(run->second.find("is not HOST:PORT"), std::string::npos) << run->second;

  run = RunMapserver({"--db", map_.path, "--log-level", "loud"});
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->first, 2);
  EXPECT_NE(run->second.find("'loud'"), std::string::npos) << run->second;

  run = RunMapserver({"--db", map_.path, "--threads", "0"});
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->first, 2);
  EXPECT_NE(run->second.find("threads"), std::string::npos) << run->second;

  run = RunMapserver({"--db", map_.dir + "/missing.sqlite", "--listen", "127.0.0.1:0"});
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->first, 1);
  EXPECT_NE(run->second.find("cannot open map"), std::string::npos) << run->second;
}

TEST_F(MapserverProcessTest, ServesTilesAndWritesOneAccessLineEach) {
  auto process = MapserverProcess::Start({"--db", map_.path, "--threads", "4"});
  ASSERT_TRUE(process.ok()) << process.status().ToString();
  httplib::Client client("127.0.0.1", (*process)->port());
  const std::string path = "/api/v1/tiles/" + std::to_string(tiles_.front().id.value());
  const httplib::Result res = client.Get(path.c_str());
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  proto::v1::Tile tile;
  EXPECT_TRUE(tile.ParseFromString(res->body));
  const httplib::Result bad = client.Get("/api/v1/tiles?bbox=oops");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);

  (*process)->Signal(SIGTERM);
  const StatusOr<int> code = (*process)->WaitExit(10.0);
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  EXPECT_EQ(*code, 0);
  const std::string log = (*process)->log();
  const std::string line = "access method=GET path=" + path + " status=200 bytes=" +
                           std::to_string(res->body.size()) + " latency_ms=";
  EXPECT_NE(log.find(line), std::string::npos) << log;
  EXPECT_NE(log.find("access method=GET path=/api/v1/tiles?bbox=oops status=400"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("route=/api/v1/tiles/{id} remote=127.0.0.1"), std::string::npos) << log;
}

// The server only reads; a writer in another process (here: this test, as `mapctl import`
// would) commits a new revision, and the very next request sees it.
TEST_F(MapserverProcessTest, SeesRevisionsWrittenByAnotherProcess) {
  auto process = MapserverProcess::Start({"--db", map_.path});
  ASSERT_TRUE(process.ok()) << process.status().ToString();
  httplib::Client client("127.0.0.1", (*process)->port());
  const TileId id = tiles_.front().id;
  const std::string path = "/api/v1/tiles/" + std::to_string(id.value());
  const httplib::Result before = client.Get(path.c_str());
  ASSERT_TRUE(before);
  ASSERT_EQ(before->status, 200);
  proto::v1::Tile old_tile;
  ASSERT_TRUE(old_tile.ParseFromString(before->body));
  const std::string old_etag = before->get_header_value("ETag");
  ASSERT_EQ(client.Get(path.c_str(), {{"If-None-Match", old_etag}})->status, 304);

  mapdb::EditBatch batch;
  batch.upserts.push_back(testing::MakePointLandmark("test:written-elsewhere", LandmarkClass::kTree,
                                                     map_.store->tiling().Center(id)));
  ASSERT_TRUE(map_.store->Apply(batch).ok());

  const httplib::Result after = client.Get(path.c_str(), {{"If-None-Match", old_etag}});
  ASSERT_TRUE(after);
  ASSERT_EQ(after->status, 200);
  EXPECT_NE(after->get_header_value("ETag"), old_etag);
  proto::v1::Tile new_tile;
  ASSERT_TRUE(new_tile.ParseFromString(after->body));
  EXPECT_EQ(new_tile.landmarks_size(), old_tile.landmarks_size() + 1);
  EXPECT_GT(new_tile.revision(), old_tile.revision());
}

// Clients keep requesting while SIGTERM arrives: every answer that arrives is whole, the
// process exits 0 promptly, logs the shutdown, and the port is closed afterwards.
void ExpectCleanShutdown(int signal_number, const std::vector<std::string>& args,
                         const std::string& tile_path) {
  auto process = MapserverProcess::Start(args);
  ASSERT_TRUE(process.ok()) << process.status().ToString();
  const int port = (*process)->port();
  std::atomic<bool> stop{false};
  std::atomic<int> whole{0};
  std::atomic<int> broken{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < 4; ++t) {
    clients.emplace_back([&] {
      httplib::Client client("127.0.0.1", port);
      client.set_read_timeout(5);
      while (!stop) {
        const httplib::Result res = client.Get(tile_path.c_str());
        if (!res) {
          // Refused or closed after shutdown began; never a partial answer (checked below).
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        proto::v1::Tile tile;
        if (res->status == 200 && tile.ParseFromString(res->body)) {
          ++whole;
        } else {
          ++broken;
        }
      }
    });
  }
  while (whole < 50) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto signalled = std::chrono::steady_clock::now();
  (*process)->Signal(signal_number);
  const StatusOr<int> code = (*process)->WaitExit(10.0);
  const double shutdown_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  stop = true;
  for (auto& c : clients) c.join();
  ASSERT_TRUE(code.ok()) << code.status().ToString();
  EXPECT_EQ(*code, 0);
  EXPECT_LT(shutdown_s, 5.0);
  EXPECT_EQ(broken.load(), 0);
  const std::string log = (*process)->log();
  EXPECT_NE(log.find(signal_number == SIGTERM ? "received SIGTERM" : "received SIGINT"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("mapserver stopped"), std::string::npos) << log;
  httplib::Client after("127.0.0.1", port);
  after.set_connection_timeout(1);
  EXPECT_FALSE(after.Get("/healthz"));
}

TEST_F(MapserverProcessTest, SigtermStopsCleanlyWhileClientsAreRequesting) {
  ExpectCleanShutdown(SIGTERM, {"--db", map_.path, "--threads", "4"},
                      "/api/v1/tiles/" + std::to_string(tiles_.front().id.value()));
}

TEST_F(MapserverProcessTest, SigintStopsCleanlyToo) {
  ExpectCleanShutdown(SIGINT, {"--db", map_.path, "--threads", "2", "--log-level", "debug"},
                      "/api/v1/tiles/" + std::to_string(tiles_.front().id.value()));
}

}  // namespace
}  // namespace rl::server
