// The review API through real sockets: pending changes, approve (the tile API then serves the
// new revision), reject with a comment, revert, audit; Protobuf and JSON.
#include <gtest/gtest.h>

#include "mapdb/merge.h"
#include "proto/fleet.pb.h"
#include "proto/review.pb.h"
#include "proto/tile.pb.h"
#include "tests/helpers/fleet_harness.h"
#include "tests/helpers/mapdb_fixtures.h"

namespace rl::testing {
namespace {

const LatLon kCentre{kHamburgLat, kHamburgLon};

class ReviewApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<mapdb::Landmark> landmarks;
    for (int i = 0; i < 3; ++i) {
      const LatLon p = Offset(kCentre, 15.0 * i, 0);
      landmarks.push_back(MakePoint("test:pole/" + std::to_string(i), LandmarkClass::kPole,
                                    p.lat_deg, p.lon_deg));
    }
    StatusOr<FleetMap> map = MakeFleetMap(landmarks);
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    map_ = std::move(*map);
    StatusOr<std::unique_ptr<FleetServer>> server = FleetServer::Start(&map_);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(*server);
    client_ = server_->NewClient();
    // Three drives see pole 1 two metres east and a new tree; they never see pole 2.
    for (int d = 0; d < 3; ++d) {
      const double t = 1.7e9 + 3600.0 * d;
      auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car-1", 3600.0 * d);
      AddAssociated(&b, map_.ids[1], Offset(kCentre, 17.0, 0), 0.1, t);
      AddCandidate(&b, "t", proto::v1::LANDMARK_CLASS_TREE, Offset(kCentre, 5, 6), 0.1, t);
      AddNegative(&b, map_.ids[2], 4.0, t);
      const auto r = PostBatch(client_.get(), b.SerializeAsString());
      ASSERT_TRUE(r);
      ASSERT_EQ(r->status, 201);
    }
    const StatusOr<mapdb::MergeReport> merged = mapdb::RunMerge(
        *map_.store, *map_.fleet, server_->api().review(), mapdb::MergeOptions{}, 1.8e9);
    ASSERT_TRUE(merged.ok()) << merged.status().ToString();
    ASSERT_EQ(merged->proposals_created, 3);
  }

  httplib::Headers Operator() const {
    return {{"Authorization", std::string("Bearer ") + kOperatorToken}};
  }

  proto::v1::ChangeList Pending(const std::string& query = "") {
    const auto r = client_->Get("/api/v1/changes?status=pending" + query, Operator());
    proto::v1::ChangeList list;
    EXPECT_TRUE(r && r->status == 200 && list.ParseFromString(r->body)) << (r ? r->body : "");
    return list;
  }

  FleetMap map_;
  std::unique_ptr<FleetServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ReviewApiTest, ListsPendingChangesWithEvidenceAndFilters) {
  const proto::v1::ChangeList all = Pending();
  ASSERT_EQ(all.changes_size(), 3);
  std::map<proto::v1::ChangeKind, proto::v1::Change> by_kind;
  for (const auto& c : all.changes()) by_kind[c.kind()] = c;
  ASSERT_EQ(by_kind.count(proto::v1::CHANGE_KIND_MOVE), 1u);
  ASSERT_EQ(by_kind.count(proto::v1::CHANGE_KIND_ADD), 1u);
  ASSERT_EQ(by_kind.count(proto::v1::CHANGE_KIND_RETIRE), 1u);
  const proto::v1::Change& move = by_kind[proto::v1::CHANGE_KIND_MOVE];
  EXPECT_EQ(move.landmark_id(), map_.ids[1].value());
  EXPECT_NEAR(move.evidence().offset_m(), 2.0, 0.01);
  EXPECT_EQ(move.drive_ids_size(), 3);
  EXPECT_EQ(move.batch_ids_size(), 3);
  EXPECT_TRUE(move.has_before());
  EXPECT_TRUE(move.has_after());
  EXPECT_EQ(Pending("&class=tree").changes_size(), 1);
  EXPECT_EQ(Pending("&class=pole").changes_size(), 2);
  const LatLon sw = Offset(kCentre, 10, -5), ne = Offset(kCentre, 25, 5);
  const std::string bbox = "&bbox=" + std::to_string(sw.lon_deg) + "," + std::to_string(sw.lat_deg) +
                           "," + std::to_string(ne.lon_deg) + "," + std::to_string(ne.lat_deg);
  EXPECT_EQ(Pending(bbox).changes_size(), 1);
  const auto json = client_->Get("/api/v1/changes?format=json&class=tree", Operator());
  ASSERT_TRUE(json);
  EXPECT_EQ(json->status, 200);
  EXPECT_EQ(json->get_header_value("Content-Type"), "application/json");
  EXPECT_NE(json->body.find("\"CHANGE_KIND_ADD\""), std::string::npos) << json->body;
  const auto bad = client_->Get("/api/v1/changes?status=maybe", Operator());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("maybe"), std::string::npos);
}

TEST_F(ReviewApiTest, ApprovingAMoveRaisesTheTileRevisionVehiclesFetch) {
  proto::v1::Change move;
  const proto::v1::ChangeList pending = Pending();
  for (const auto& c : pending.changes()) {
    if (c.kind() == proto::v1::CHANGE_KIND_MOVE) move = c;
  }
  const uint64_t tile = move.before().master_tile();
  const auto tile_before = client_->Get("/api/v1/tiles/" + std::to_string(tile));
  ASSERT_TRUE(tile_before);
  ASSERT_EQ(tile_before->status, 200);
  proto::v1::Tile old_tile;
  ASSERT_TRUE(old_tile.ParseFromString(tile_before->body));
  const auto approved = client_->Post("/api/v1/changes/" + std::to_string(move.id()) +
                                          "/approve?comment=confirmed%20on%20site",
                                      Operator(), "", "text/plain");
  ASSERT_TRUE(approved);
  ASSERT_EQ(approved->status, 200) << approved->body;
  proto::v1::Change applied;
  ASSERT_TRUE(applied.ParseFromString(approved->body));
  EXPECT_EQ(applied.status(), proto::v1::CHANGE_STATUS_APPLIED);
  ASSERT_EQ(applied.decisions_size(), 1);
  EXPECT_EQ(applied.decisions(0).operator_(), "alice");
  EXPECT_EQ(applied.decisions(0).comment(), "confirmed on site");
  const auto changes = client_->Get("/api/v1/tiles/" + std::to_string(tile) +
                                    "/changes?since=" + std::to_string(old_tile.revision()));
  ASSERT_TRUE(changes);
  ASSERT_EQ(changes->status, 200);
  proto::v1::TileChanges diff;
  ASSERT_TRUE(diff.ParseFromString(changes->body));
  EXPECT_EQ(diff.to_revision(), applied.applied_revision());
  ASSERT_EQ(diff.changed_size(), 1);
  EXPECT_EQ(diff.changed(0).id(), map_.ids[1].value());
  EXPECT_NEAR(DistanceM({diff.changed(0).geometry_wgs84(0).lat_deg(),
                         diff.changed(0).geometry_wgs84(0).lon_deg()},
                        Offset(kCentre, 17.0, 0)),
              0.0, 0.02);
  // A second approval is a conflict.
  const auto again = client_->Post("/api/v1/changes/" + std::to_string(move.id()) + "/approve",
                                   Operator(), "", "text/plain");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 409);
  const auto unknown = client_->Post("/api/v1/changes/9999/approve", Operator(), "", "text/plain");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
}

TEST_F(ReviewApiTest, RejectNeedsACommentAndEverythingIsAudited) {
  const proto::v1::ChangeList pending = Pending();
  const int64_t first = pending.changes(0).id();
  const int64_t second = pending.changes(1).id();
  auto r = client_->Post("/api/v1/changes/" + std::to_string(first) + "/reject", Operator(), "",
                         "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  r = client_->Post("/api/v1/changes/" + std::to_string(first) + "/reject", Operator(),
                    "{\"comment\": \"a parked truck\"}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  const Revision before = *map_.store->GetRevision();
  r = client_->Post("/api/v1/changes/" + std::to_string(second) + "/approve", Operator(), "yes",
                    "text/plain");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Pending().changes_size(), 1);
  r = client_->Post("/api/v1/revert?to=" + std::to_string(before.value()) + "&format=json",
                    Operator(), "", "text/plain");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_NE(r->body.find("\"revertedChangeIds\""), std::string::npos) << r->body;
  r = client_->Post("/api/v1/revert?to=999", Operator(), "", "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  r = client_->Get("/api/v1/audit", Operator());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  proto::v1::AuditLog audit;
  ASSERT_TRUE(audit.ParseFromString(r->body));
  ASSERT_EQ(audit.entries_size(), 3);
  EXPECT_EQ(audit.entries(0).decision().verdict(), proto::v1::VERDICT_REVERT);
  EXPECT_EQ(audit.entries(1).decision().verdict(), proto::v1::VERDICT_APPROVE);
  EXPECT_EQ(audit.entries(1).decision().comment(), "yes");
  EXPECT_GT(audit.entries(1).revision(), 0);
  EXPECT_EQ(audit.entries(2).decision().verdict(), proto::v1::VERDICT_REJECT);
  EXPECT_EQ(audit.entries(2).decision().comment(), "a parked truck");
  for (const auto& e : audit.entries()) EXPECT_EQ(e.decision().operator_(), "alice");
  // Revision history and statistics are public.
  r = client_->Get("/api/v1/revisions?format=json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("revert to revision"), std::string::npos) << r->body;
  r = client_->Get("/api/v1/fleet/stats");
  ASSERT_TRUE(r);
  proto::v1::FleetStats stats;
  ASSERT_TRUE(stats.ParseFromString(r->body));
  EXPECT_EQ(stats.batches(), 3);
  EXPECT_EQ(stats.pending_changes(), 1);
  EXPECT_EQ(stats.rejected_changes(), 1);
  EXPECT_EQ(stats.reverted_changes(), 1);
}

}  // namespace
}  // namespace rl::testing
