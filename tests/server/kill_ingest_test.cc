// A mapserver killed with SIGKILL while vehicles upload: every acknowledged batch is in the
// database afterwards, the database passes PRAGMA integrity_check, and a restarted server
// answers a re-sent acknowledged batch as a duplicate.
#include <signal.h>
#include <sqlite3.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "tests/helpers/fleet_harness.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/server_harness.h"

namespace rl::testing {
namespace {

const LatLon kCentre{kHamburgLat, kHamburgLon};

std::string QueryOne(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW) {
    out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  return out;
}

TEST(KillDuringIngest, LosesNoAcknowledgedBatchAndKeepsTheDatabaseIntact) {
  std::vector<mapdb::Landmark> landmarks;
  for (int i = 0; i < 20; ++i) {
    const LatLon p = Offset(kCentre, 5.0 * i, 0);
    landmarks.push_back(MakePoint("test:pole/" + std::to_string(i), LandmarkClass::kPole,
                                  p.lat_deg, p.lon_deg));
  }
  StatusOr<FleetMap> made = MakeFleetMap(landmarks);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  const std::string db_path = made->path;
  const std::vector<LandmarkId> ids = made->ids;
  made->fleet.reset();
  made->store.reset();
  const std::string tokens = made->dir + "/tokens.txt";
  std::ofstream(tokens) << FleetTokenFileText();
  const std::vector<std::string> args = {"--db", db_path, "--tokens", tokens, "--log-level",
                                         "info", "--merge-interval-s", "0.05",
                                         "--uploads-per-s", "100000"};
  StatusOr<std::unique_ptr<MapserverProcess>> server = MapserverProcess::Start(args);
  ASSERT_TRUE(server.ok()) << server.status().ToString();

  auto make_body = [&](int n) {
    auto b = MakeBatch("kill-" + std::to_string(n), "drive-" + std::to_string(n % 4), "car-1", n);
    for (int k = 0; k < 200; ++k) {
      const int i = k % 20;
      AddAssociated(&b, ids[i], Offset(kCentre, 5.0 * i + 0.01 * (k % 7), 0), 0.1, 1.7e9 + n);
    }
    return b.SerializeAsString();
  };
  std::mutex mu;
  std::set<std::string> acknowledged;
  std::atomic<bool> stop{false};
  const int port = (*server)->port();
  std::vector<std::thread> uploaders;
  for (int t = 0; t < 2; ++t) {
    uploaders.emplace_back([&, t] {
      httplib::Client client("127.0.0.1", port);
      client.set_read_timeout(5);
      for (int n = t; !stop; n += 2) {
        const auto r = PostBatch(&client, make_body(n));
        if (!r) break;  // The server is gone.
        if (r->status == 201 || r->status == 200) {
          std::lock_guard<std::mutex> lock(mu);
          acknowledged.insert("kill-" + std::to_string(n));
        }
      }
    });
  }
  // Kill once a good number of batches is in, while both uploaders are mid-request.
  for (int i = 0; i < 1000; ++i) {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (acknowledged.size() >= 40) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  (*server)->Signal(SIGKILL);
  const StatusOr<int> exit = (*server)->WaitExit(10);
  ASSERT_TRUE(exit.ok());
  EXPECT_EQ(*exit, -SIGKILL);
  stop = true;
  for (std::thread& t : uploaders) t.join();
  ASSERT_GE(acknowledged.size(), 40u);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  EXPECT_EQ(QueryOne(db, "PRAGMA integrity_check"), "ok");
  std::set<std::string> stored;
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT batch_id FROM observation_batches", -1, &stmt, nullptr),
            SQLITE_OK);
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    stored.insert(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
  }
  sqlite3_finalize(stmt);
  for (const std::string& id : acknowledged) EXPECT_EQ(stored.count(id), 1u) << id;
  // The batch and its counters are one commit.
  EXPECT_EQ(QueryOne(db, "SELECT value FROM fleet_merge_state WHERE key = 'ingested_observations'"),
            std::to_string(200 * stored.size()));
  sqlite3_close(db);

  // A restarted server knows the acknowledged batches.
  StatusOr<std::unique_ptr<MapserverProcess>> again = MapserverProcess::Start(args);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  httplib::Client client("127.0.0.1", (*again)->port());
  const int n = std::stoi(acknowledged.begin()->substr(5));
  const auto r = PostBatch(&client, make_body(n));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  proto::v1::ObservationBatchAck ack;
  ASSERT_TRUE(ack.ParseFromString(r->body));
  EXPECT_TRUE(ack.duplicate());
  (*again)->Signal(SIGTERM);
  EXPECT_EQ(*(*again)->WaitExit(10), 0);
}

}  // namespace
}  // namespace rl::testing
