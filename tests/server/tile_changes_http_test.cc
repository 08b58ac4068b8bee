// The changes endpoint, property-tested over random edit sequences through the real server:
// for every tile and every revision a client may hold it at,
//   tile at that revision + GET /api/v1/tiles/{id}/changes?since=REV == current tile.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "mapdb/landmark_proto.h"
#include "proto/tile.pb.h"
#include "tests/helpers/server_harness.h"
#include "tests/helpers/server_test_map.h"

namespace rl::server {
namespace {

// The canonical bytes of a tile, for comparing two tiles field by field.
std::string Canonical(const mapdb::Tile& tile) {
  proto::v1::Tile message;
  mapdb::ToProto(tile, &message);
  std::string bytes;
  google::protobuf::io::StringOutputStream stream(&bytes);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  return bytes;
}

class TileChangesHttpTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(TileChangesHttpTest, OldTilePlusChangesIsTheNewTile) {
  const uint32_t seed = GetParam();
  StatusOr<testing::ServerTestMap> map = testing::MakeServerTestMap(120, seed);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  mapdb::MapStore& store = *map->store;
  auto server = testing::InProcessServer::Start(store);
  ASSERT_TRUE(server.ok());
  auto client = (*server)->NewClient();
  std::mt19937 rng(seed * 7919u + 1u);
  const mapdb::GeoBox area = testing::ServerTestArea();

  // Snapshots a client could hold: tile id -> revision -> tile as fetched then.
  std::map<uint64_t, std::map<int64_t, mapdb::Tile>> snapshots;
  auto fetch_all = [&] {
    const auto refs = store.TilesInBox(area, 1000);
    ASSERT_TRUE(refs.ok());
    for (const mapdb::TileRef& ref : *refs) {
      const auto res = client->Get(("/api/v1/tiles/" + std::to_string(ref.id.value())).c_str());
      ASSERT_TRUE(res);
      ASSERT_EQ(res->status, 200);
      proto::v1::Tile wire;
      ASSERT_TRUE(wire.ParseFromString(res->body));
      StatusOr<mapdb::Tile> tile = mapdb::FromProto(wire);
      ASSERT_TRUE(tile.ok()) << tile.status().ToString();
      snapshots[ref.id.value()][tile->revision.value()] = std::move(*tile);
    }
  };
  fetch_all();

  int next_id = 0;
  std::vector<std::string> live;  // Source ids of active landmarks we added or imported.
  for (int i = 0; i < 120; ++i) live.push_back("test:" + std::to_string(i));
  constexpr int kSteps = 12;
  for (int step = 0; step < kSteps; ++step) {
    mapdb::EditBatch batch;
    batch.author = "property test";
    std::uniform_int_distribution<int> count(1, 6);
    // Modifies: move existing landmarks (a short nudge, or far, into another tile).
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = count(rng); k > 0 && !live.empty(); --k) {
      const std::string& source_id = live[rng() % live.size()];
      StatusOr<mapdb::Landmark> l = store.GetLandmarkBySourceId(source_id);
      ASSERT_TRUE(l.ok()) << source_id;
      bool duplicate = false;
      for (const auto& u : batch.upserts) duplicate |= u.provenance.source_id == source_id;
      if (duplicate) continue;
      const bool far = unit(rng) < 0.4;
      const LatLon target = testing::RandomPosition(&rng, area);
      const double dlat = far ? target.lat_deg - l->geometry_wgs84.front().lat_deg : 2e-5;
      const double dlon = far ? target.lon_deg - l->geometry_wgs84.front().lon_deg : 0.0;
      for (LatLon& p : l->geometry_wgs84) {
        p.lat_deg += dlat;
        p.lon_deg += dlon;
      }
      batch.upserts.push_back(*l);
    }
    // Retirements.
    for (int k = count(rng) / 2; k > 0 && !live.empty(); --k) {
      const size_t at = rng() % live.size();
      bool upserted = false;
      for (const auto& u : batch.upserts) upserted |= u.provenance.source_id == live[at];
      if (upserted) continue;
      StatusOr<mapdb::Landmark> l = store.GetLandmarkBySourceId(live[at]);
      ASSERT_TRUE(l.ok());
      batch.retirements.push_back(l->id);
      live.erase(live.begin() + static_cast<std::ptrdiff_t>(at));
    }
    // Adds (after choosing edits among the stored landmarks): new points and walls.
    for (auto& l : testing::RandomLandmarks(&rng, count(rng), area,
                                            "step" + std::to_string(step) + "-")) {
      l.provenance.source_id += "-" + std::to_string(next_id++);
      live.push_back(l.provenance.source_id);
      batch.upserts.push_back(std::move(l));
    }
    const StatusOr<mapdb::EditResult> result = store.Apply(batch);
    ASSERT_TRUE(result.ok()) << "step " << step << ": " << result.status().ToString();
    fetch_all();
  }

  // Every snapshot, brought forward by the changes endpoint, equals the current tile.
  int checked = 0;
  for (const auto& [tile_id, by_revision] : snapshots) {
    const std::string base = "/api/v1/tiles/" + std::to_string(tile_id);
    const auto current_res = client->Get(base.c_str());
    ASSERT_TRUE(current_res);
    proto::v1::Tile current_wire;
    ASSERT_TRUE(current_wire.ParseFromString(current_res->body));
    const mapdb::Tile current = *mapdb::FromProto(current_wire);
    // A tile that appeared later can be built from nothing (since=0).
    std::map<int64_t, mapdb::Tile> starts = by_revision;
    mapdb::Tile empty = current;
    empty.landmarks.clear();
    empty.border_refs.clear();
    empty.revision = Revision(0);
    starts.emplace(0, empty);
    for (const auto& [revision, old_tile] : starts) {
      const auto res =
          client->Get((base + "/changes?since=" + std::to_string(revision)).c_str());
      ASSERT_TRUE(res);
      ASSERT_EQ(res->status, 200) << base << " since " << revision;
      proto::v1::TileChanges wire;
      ASSERT_TRUE(wire.ParseFromString(res->body));
      const StatusOr<mapdb::TileChanges> changes = mapdb::FromProto(wire);
      ASSERT_TRUE(changes.ok()) << changes.status().ToString();
      EXPECT_EQ(changes->to_revision, current.revision);
      mapdb::Tile updated = old_tile;
      mapdb::ApplyTileChanges(*changes, &updated);
      EXPECT_EQ(Canonical(updated), Canonical(current))
          << "tile " << tile_id << " since " << revision << " (seed " << seed << ")";
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

INSTANTIATE_TEST_SUITE_P(Seeds, TileChangesHttpTest, ::testing::Values(1u, 2u, 3u));

}  // namespace
}  // namespace rl::server
