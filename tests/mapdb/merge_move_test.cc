// Moved landmarks found through candidates (MergeOptions::moved_search_radius_m): a landmark
// moved 1-3 m is not associated by the vehicles (outside their gate); they report it as a new
// candidate at its new place and send negative evidence at the old one. The merge proposes a move
// of the old landmark, not an addition beside it; without the misses it stays an addition.

#include <gtest/gtest.h>

#include "mapdb/landmark_proto.h"
#include "mapdb/merge.h"
#include "mapdb/review_store.h"
#include "tests/helpers/fleet_harness.h"
#include "tests/helpers/mapdb_fixtures.h"

namespace rl::mapdb {
namespace {

using testing::AddCandidate;
using testing::AddNegative;
using testing::MakeBatch;
using testing::Offset;

constexpr double kT0 = 1.7e9;
const LatLon kCentre{53.5760, 9.9558};

class MergeMoveTest : public testing::MergeFixture {
 protected:
  void SetUp() override {
    std::vector<Landmark> landmarks;
    for (int i = 0; i < 2; ++i) {
      const LatLon p = Offset(kCentre, 30.0 * i, 0.0);
      landmarks.push_back(testing::MakePoint("test:tree/" + std::to_string(i), LandmarkClass::kTree,
                                             p.lat_deg, p.lon_deg));
      landmarks.back().covariance_en_m2 = IsotropicCovariance(0.15);
    }
    MakeMap(landmarks);
  }

  // Three drives: candidates 2 m east of tree i; with `missed`, negative evidence at tree i.
  void ThreeDrives(int i, bool missed) {
    const LatLon moved_to = Offset(kCentre, 30.0 * i + 2.0, 0.0);
    for (int d = 0; d < 3; ++d) {
      auto b = MakeBatch("b" + std::to_string(i) + std::to_string(d), "drive-" + std::to_string(d),
                         "car-" + std::to_string(d), 3600.0 * d);
      AddCandidate(&b, "c" + std::to_string(i), proto::v1::LANDMARK_CLASS_TREE,
                   Offset(moved_to, 0.03 * d, -0.02 * d), 0.1, kT0 + 3600.0 * d);
      if (missed) AddNegative(&b, map_.ids[i], 4.0, kT0 + 3600.0 * d + 1.0);
      Ingest(b);
      ASSERT_FALSE(HasFatalFailure());
      ASSERT_TRUE(RunMerge(*map_.store, *map_.fleet, *review_, options_, kT0).ok());
    }
  }
};

TEST_F(MergeMoveTest, CandidatesNextToAMissedLandmarkMoveIt) {
  ThreeDrives(0, /*missed=*/true);
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);  // The move, and no retirement beside it (withdrawn).
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_MOVE);
  EXPECT_EQ(pending[0].landmark_id(), map_.ids[0].value());
  // Proposed after the second drive (min_move_drives); the third drive's lone candidate joins no
  // pending move (after the approval such candidates are absorbed by the moved landmark).
  EXPECT_EQ(pending[0].evidence().drive_count(), 2);
  ASSERT_TRUE(review_->Approve(pending[0].id(), "alice", "moved", kT0).ok());
  const StatusOr<Landmark> moved = map_.store->GetLandmark(map_.ids[0]);
  ASSERT_TRUE(moved.ok());
  EXPECT_EQ(moved->state, LandmarkState::kActive);
  EXPECT_LT(testing::DistanceM(moved->geometry_wgs84[0], Offset(kCentre, 2.03, -0.02)), 0.1);
  // The misses at the old place do not retire it at the new one.
  ASSERT_TRUE(RunMerge(*map_.store, *map_.fleet, *review_, options_, kT0).ok());
  EXPECT_TRUE(Pending().empty());
}

TEST_F(MergeMoveTest, CandidatesNextToALandmarkTheirDrivesDidNotAssociateMoveIt) {
  // Moved by about a metre: the vehicles count the detections at the new place as seeing it, so
  // they send no misses; but they never associate it either.
  ThreeDrives(0, /*missed=*/false);
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_MOVE);
}

TEST_F(MergeMoveTest, TwoDrivesSufficeForAMoveButNotForAnAddition) {
  const LatLon moved_to = Offset(kCentre, 2.0, 0.0), elsewhere = Offset(kCentre, 15.0, 0.0);
  for (int d = 0; d < 2; ++d) {
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car-" + std::to_string(d),
                       3600.0 * d);
    AddCandidate(&b, "moved", proto::v1::LANDMARK_CLASS_TREE, moved_to, 0.1, kT0 + 3600.0 * d);
    AddCandidate(&b, "new", proto::v1::LANDMARK_CLASS_TREE, elsewhere, 0.1, kT0 + 3600.0 * d);
    AddNegative(&b, map_.ids[0], 4.0, kT0 + 3600.0 * d + 1.0);
    ASSERT_TRUE(map_.fleet->Ingest(b, "car", kT0).ok());
    ASSERT_TRUE(RunMerge(*map_.store, *map_.fleet, *review_, options_, kT0).ok());
    const auto pending = Pending();
    ASSERT_EQ(pending.size(), d == 1 ? 1u : 0u) << "after drive " << d;
  }
  EXPECT_EQ(Pending()[0].kind(), proto::v1::CHANGE_KIND_MOVE);
}

TEST_F(MergeMoveTest, CandidatesNextToALandmarkTheirDrivesAssociatedAreAnAddition) {
  // The drives that report the candidates 2 m east of tree 1 also associate tree 1 at its place.
  for (int d = 0; d < 3; ++d) {
    auto b = MakeBatch("a" + std::to_string(d), "drive-" + std::to_string(d), "car-" + std::to_string(d),
                       3600.0 * d);
    testing::AddAssociated(&b, map_.ids[1], Offset(kCentre, 30.0, 0.0), 0.1, kT0 + 3600.0 * d);
    ASSERT_TRUE(map_.fleet->Ingest(b, "car", kT0).ok());
  }
  ThreeDrives(1, /*missed=*/false);
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_ADD);
}

// Moved by 0.8 m: the vehicles report candidates within existing_landmark_radius_m of the old
// place (absorbed); fused as observations of the landmark they agree on an offset far beyond its
// sigma, so the landmark is moved (not left in place, not refined half-way).
void CandidatesAt08m(testing::FleetMap* map, ReviewStore* review, const MergeOptions& options) {
  for (int d = 0; d < 3; ++d) {
    auto b = MakeBatch("m" + std::to_string(d), "drive-" + std::to_string(d), "car-" + std::to_string(d),
                       3600.0 * d);
    AddCandidate(&b, "c", proto::v1::LANDMARK_CLASS_TREE, Offset(kCentre, 0.8 + 0.02 * d, 0.01 * d), 0.05,
                 kT0 + 3600.0 * d);
    ASSERT_TRUE(map->fleet->Ingest(b, "car", kT0).ok());
    ASSERT_TRUE(RunMerge(*map->store, *map->fleet, *review, options, kT0).ok());
  }
}

TEST_F(MergeMoveTest, AbsorbedCandidatesAgreeingOnAnOffsetMoveTheLandmark) {
  CandidatesAt08m(&map_, review_.get(), options_);
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_MOVE);
  EXPECT_EQ(pending[0].landmark_id(), map_.ids[0].value());
  EXPECT_GE(pending[0].evidence().drive_count(), 2);
  ASSERT_TRUE(review_->Approve(pending[0].id(), "alice", "moved", kT0).ok());
  const StatusOr<Landmark> moved = map_.store->GetLandmark(map_.ids[0]);
  ASSERT_TRUE(moved.ok());
  EXPECT_LT(testing::DistanceM(moved->geometry_wgs84[0], Offset(kCentre, 0.82, 0.01)), 0.05);
}

TEST_F(MergeMoveTest, WithoutFusingAbsorbedCandidatesALandmarkMovedBelowAMetreStays) {
  options_.fuse_absorbed_candidates = false;
  CandidatesAt08m(&map_, review_.get(), options_);
  EXPECT_TRUE(Pending().empty());
}

TEST_F(MergeMoveTest, WithTheSearchOffMissedLandmarksAreRetiredAndTheCandidatesAdded) {
  options_.moved_search_radius_m = 0.0;
  ThreeDrives(0, /*missed=*/true);
  int adds = 0, retires = 0;
  for (const auto& c : Pending()) {
    adds += c.kind() == proto::v1::CHANGE_KIND_ADD;
    retires += c.kind() == proto::v1::CHANGE_KIND_RETIRE;
  }
  EXPECT_EQ(adds, 1);
  EXPECT_EQ(retires, 1);
}

}  // namespace
}  // namespace rl::mapdb
