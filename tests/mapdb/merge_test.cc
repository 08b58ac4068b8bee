// The fleet merge: its estimators on known inputs, and the engine over a real SQLite map.
#include "mapdb/merge.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "mapdb/landmark_proto.h"
#include "mapdb/merge_math.h"
#include "mapdb/review_store.h"
#include "tests/helpers/fleet_harness.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::mapdb {
namespace {

using testing::AddAssociated;
using testing::AddCandidate;
using testing::AddNegative;
using testing::DistanceM;
using testing::MakeBatch;
using testing::Offset;

constexpr double kT0 = 1.7e9;
const LatLon kCentre{testing::kHamburgLat, testing::kHamburgLon};

TEST(MergeMath, FusesTwoKnownGaussiansInInformationForm) {
  // Lambda = diag(1 + 1/4, 1/4 + 1), eta = (0 + 2/4, 0 + 2): x = (0.4, 1.6), P = 0.8 I.
  std::vector<PointObservation> obs = {
      {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 4).asDiagonal()},
      {Eigen::Vector2d(2, 2), Eigen::Vector2d(4, 1).asDiagonal()}};
  FusionOptions options;
  options.loss = RobustLoss::kNone;
  const FusionResult r = FusePoints(obs, std::nullopt, options);
  EXPECT_NEAR(r.mean_en_m.x(), 0.4, 1e-12);
  EXPECT_NEAR(r.mean_en_m.y(), 1.6, 1e-12);
  EXPECT_NEAR(r.cov_en_m2(0, 0), 0.8, 1e-12);
  EXPECT_NEAR(r.cov_en_m2(1, 1), 0.8, 1e-12);
  EXPECT_NEAR(r.cov_en_m2(0, 1), 0.0, 1e-12);
  EXPECT_EQ(r.inliers, 2);
}

TEST(MergeMath, PriorEntersAsOneMoreInformationTerm) {
  std::vector<PointObservation> obs = {{Eigen::Vector2d(1, 0), Eigen::Matrix2d::Identity()}};
  FusionOptions options;
  options.loss = RobustLoss::kNone;
  const FusionResult r = FusePoints(
      obs, PointObservation{Eigen::Vector2d(0, 0), Eigen::Matrix2d::Identity() * 3.0}, options);
  // (1 * 1 + 0 / 3) / (1 + 1/3) = 0.75, P = 1 / (4/3) = 0.75.
  EXPECT_NEAR(r.mean_en_m.x(), 0.75, 1e-12);
  EXPECT_NEAR(r.cov_en_m2(0, 0), 0.75, 1e-12);
}

TEST(MergeMath, CauchyReweightingIgnoresGrossOutliers) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  const Eigen::Vector2d truth(3.0, -2.0);
  std::vector<PointObservation> obs;
  for (int i = 0; i < 20; ++i) {
    obs.push_back({truth + Eigen::Vector2d(noise(rng), noise(rng)),
                   Eigen::Matrix2d::Identity() * 0.01});
  }
  for (int i = 0; i < 5; ++i) {  // 20 % outliers, 4..8 m off on one side.
    obs.push_back({truth + Eigen::Vector2d(4.0 + i, 3.0), Eigen::Matrix2d::Identity() * 0.01});
  }
  FusionOptions plain;
  plain.loss = RobustLoss::kNone;
  const FusionResult mean = FusePoints(obs, std::nullopt, plain);
  const FusionResult robust = FusePoints(obs, std::nullopt, FusionOptions{});
  EXPECT_GT((mean.mean_en_m - truth).norm(), 1.0);
  EXPECT_LT((robust.mean_en_m - truth).norm(), 0.05);
  EXPECT_EQ(robust.inliers, 20);
  for (int i = 20; i < 25; ++i) EXPECT_EQ(robust.weights[i], 0.0) << i;
  FusionOptions huber;
  huber.loss = RobustLoss::kHuber;
  huber.scale = 1.345;
  EXPECT_LT((FusePoints(obs, std::nullopt, huber).mean_en_m - truth).norm(),
            (mean.mean_en_m - truth).norm() / 4);
}

TEST(MergeMath, PersistenceNeedsSeveralDrivesAndResetsOnASighting) {
  const double seen = kT0;
  std::vector<MissRecord> misses;
  for (int d = 0; d < 3; ++d) {
    misses.push_back({"drive-" + std::to_string(d), seen + 3600.0 * (d + 1), 4.0});
    misses.push_back({"drive-" + std::to_string(d), seen + 3600.0 * (d + 1) + 10, 4.0});
  }
  const PersistenceResult three = EvaluatePersistence(seen, misses);
  EXPECT_EQ(three.negative_drives, 3);
  EXPECT_LT(three.p_exists, 0.05);
  EXPECT_NEAR(three.unseen_span_s, 7210.0, 1e-6);
  // Two drives with strong misses suffice (cap 3.5 per drive: 2.94 - 7 < logit(0.05)); with the
  // former cap of 2 (q = 13 %) they left P(exists) at 0.26.
  const std::vector<MissRecord> two(misses.begin(), misses.begin() + 4);
  const PersistenceResult two_drives = EvaluatePersistence(seen, two);
  EXPECT_EQ(two_drives.negative_drives, 2);
  EXPECT_LT(two_drives.p_exists, 0.05);
  PersistenceOptions cap2;
  cap2.max_drop_per_drive = 2.0;
  EXPECT_GT(EvaluatePersistence(seen, two, cap2).p_exists, 0.2);
  // Many misses of one drive are capped: one drive alone cannot retire.
  std::vector<MissRecord> one_drive;
  for (int i = 0; i < 50; ++i) one_drive.push_back({"drive-0", seen + 10.0 * (i + 1), 5.0});
  EXPECT_GT(EvaluatePersistence(seen, one_drive).p_exists, 0.3);  // logit^-1(2.94 - 3.5) = 0.36.
  // A sighting after the misses: nothing counts.
  const PersistenceResult reset = EvaluatePersistence(seen + 1e6, misses);
  EXPECT_EQ(reset.negative_drives, 0);
  EXPECT_GT(reset.p_exists, 0.9);
  // Weak misses (a prediction of 0.1 detections: mostly hidden) hardly count.
  std::vector<MissRecord> weak;
  for (int d = 0; d < 5; ++d) weak.push_back({"d" + std::to_string(d), seen + d + 1.0, 0.1});
  EXPECT_GT(EvaluatePersistence(seen, weak).p_exists, 0.8);
}

TEST(MergeMath, ClustersSplitByDistance) {
  std::vector<Eigen::Vector2d> points = {{0, 0}, {0.3, 0}, {0.1, 0.2}, {10, 0}, {10.2, 0.1}};
  const auto clusters = ClusterPoints(points, 1.0);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(clusters[1], (std::vector<int>{3, 4}));
}

// ---- The engine over a real map ----

class MergeEngineTest : public testing::MergeFixture {
 protected:
  void SetUp() override {
    std::vector<Landmark> landmarks;
    for (int i = 0; i < 4; ++i) {
      const LatLon p = Offset(kCentre, 20.0 * i, 0.0);
      landmarks.push_back(testing::MakePoint("test:pole/" + std::to_string(i), LandmarkClass::kPole,
                                             p.lat_deg, p.lon_deg));
      landmarks.back().covariance_en_m2 = IsotropicCovariance(0.3);
    }
    MakeMap(landmarks);
  }

  LatLon PositionOf(int i) const { return Offset(kCentre, 20.0 * i, 0.0); }

  // Five drives associate the four poles at their true place with errors of 0.09 m per axis and
  // a reported sigma of 0.03 m.
  void IngestOverconfidentDrives() {
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.09);
    for (int d = 0; d < 5; ++d) {
      auto b = MakeBatch("h" + std::to_string(d), "drive-" + std::to_string(d), "car-" + std::to_string(d),
                         3600.0 * d);
      for (int i = 0; i < 4; ++i) {
        const double east_m = noise(rng), north_m = noise(rng);
        AddAssociated(&b, map_.ids[i], Offset(PositionOf(i), east_m, north_m), 0.03, kT0 + 3600.0 * d);
      }
      Ingest(b);
    }
  }
};

TEST_F(MergeEngineTest, CandidatesFromThreeDrivesBecomeOneAddition) {
  const LatLon truth = Offset(kCentre, 10.0, 8.0);
  const double jitter[3][2] = {{0.1, -0.05}, {-0.08, 0.1}, {0.02, -0.1}};
  for (int d = 0; d < 3; ++d) {
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car-" + std::to_string(d),
                       3600.0 * d);
    AddCandidate(&b, "c0", proto::v1::LANDMARK_CLASS_TREE,
                 Offset(truth, jitter[d][0], jitter[d][1]), 0.15, kT0 + 3600.0 * d);
    Ingest(b);
    const MergeReport r = Merge();
    EXPECT_EQ(r.proposals_created, d == 2 ? 1 : 0) << "after drive " << d;
  }
  const auto pending = Changes(proto::v1::CHANGE_STATUS_PENDING);
  ASSERT_EQ(pending.size(), 1u);
  const proto::v1::Change& add = pending[0];
  EXPECT_EQ(add.kind(), proto::v1::CHANGE_KIND_ADD);
  EXPECT_EQ(add.after().landmark_class(), proto::v1::LANDMARK_CLASS_TREE);
  EXPECT_EQ(add.drive_ids_size(), 3);
  EXPECT_EQ(add.evidence().drive_count(), 3);
  const LatLon proposed{add.after().geometry_wgs84(0).lat_deg(), add.after().geometry_wgs84(0).lon_deg()};
  EXPECT_LT(DistanceM(proposed, truth), 0.1);
  // A fourth drive's candidate joins the pending addition instead of proposing another.
  auto b = MakeBatch("b3", "drive-3", "car-3", 4 * 3600.0);
  AddCandidate(&b, "c0", proto::v1::LANDMARK_CLASS_TREE, truth, 0.15, kT0 + 4 * 3600.0);
  Ingest(b);
  Merge();
  const auto after = Changes(proto::v1::CHANGE_STATUS_PENDING);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].drive_ids_size(), 4);
  // Approved, it becomes an active fleet landmark.
  const Revision before = *map_.store->GetRevision();
  const StatusOr<proto::v1::Change> applied = review_->Approve(after[0].id(), "alice", "ok", kT0);
  ASSERT_TRUE(applied.ok()) << applied.status().ToString();
  EXPECT_EQ(applied->status(), proto::v1::CHANGE_STATUS_APPLIED);
  EXPECT_EQ(applied->applied_revision(), before.value() + 1);
  const StatusOr<Landmark> added = map_.store->GetLandmark(LandmarkId(applied->landmark_id()));
  ASSERT_TRUE(added.ok());
  EXPECT_EQ(added->state, LandmarkState::kActive);
  EXPECT_EQ(added->provenance.source, LandmarkSource::kFleet);
  EXPECT_EQ(added->provenance.drive_ids.size(), 4u);
}

TEST_F(MergeEngineTest, CandidatesOfTwoDrivesOrNearAnExistingLandmarkAddNothing) {
  for (int d = 0; d < 2; ++d) {
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 100.0 * d);
    AddCandidate(&b, "new", proto::v1::LANDMARK_CLASS_POLE, Offset(kCentre, 5, 5), 0.1, kT0);
    Ingest(b);
  }
  for (int d = 2; d < 6; ++d) {  // Next to pole 1: an association the vehicle missed.
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 100.0 * d);
    AddCandidate(&b, "old", proto::v1::LANDMARK_CLASS_POLE, Offset(PositionOf(1), 0.4, 0), 0.1, kT0);
    Ingest(b);
  }
  const MergeReport r = Merge();
  EXPECT_EQ(r.candidates_absorbed, 4);
  // No addition: the four candidates are observations of pole 1 (0.4 m off, within its 0.3 m
  // sigma: a refinement, pending since it moves the pole more than 0.1 m).
  const auto pending = Changes(proto::v1::CHANGE_STATUS_PENDING);
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_REFINE);
  EXPECT_EQ(pending[0].landmark_id(), map_.ids[1].value());
  EXPECT_EQ(pending[0].evidence().drive_count(), 4);
}

TEST_F(MergeEngineTest, NegativeEvidenceRetiresAfterPersistenceAndReview) {
  const LandmarkId gone = map_.ids[2];
  for (int d = 0; d < 3; ++d) {
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 3600.0 * d);
    AddNegative(&b, gone, 4.0, kT0 + 3600.0 * d);
    AddAssociated(&b, map_.ids[0], PositionOf(0), 0.1, kT0 + 3600.0 * d);
    Ingest(b);
    Merge();
    const auto pending = Changes(proto::v1::CHANGE_STATUS_PENDING);
    const bool has_retire = std::any_of(pending.begin(), pending.end(), [](const auto& c) {
      return c.kind() == proto::v1::CHANGE_KIND_RETIRE;
    });
    EXPECT_EQ(has_retire, d >= 1) << "after drive " << d;  // Two drives (PersistenceOptions).
  }
  const auto pending = Changes(proto::v1::CHANGE_STATUS_PENDING);
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].landmark_id(), gone.value());
  EXPECT_EQ(pending[0].evidence().drive_count(), 3);
  const TileId tile = map_.store->GetLandmark(gone)->master_tile;
  const Revision tile_before = map_.store->GetTileRef(tile)->revision;
  ASSERT_TRUE(review_->Approve(pending[0].id(), "alice", "gone", kT0).ok());
  EXPECT_EQ(map_.store->GetLandmark(gone)->state, LandmarkState::kRetired);
  EXPECT_GT(map_.store->GetTileRef(tile)->revision, tile_before);
  const StatusOr<TileChanges> changes = map_.store->GetTileChanges(tile, tile_before);
  ASSERT_TRUE(changes.ok());
  EXPECT_EQ(changes->removed_ids, std::vector<LandmarkId>{gone});
}

TEST_F(MergeEngineTest, OccludedOrReobservedLandmarksAreNotRetired) {
  // Pole 1: five drives pass, none reports it (hidden: no negative evidence is sent).
  // Pole 2: misses from three drives, then a fourth drive sees it.
  // Pole 3: five drives predict only 0.2 detections (mostly hidden) and miss it.
  for (int d = 0; d < 5; ++d) {
    const double t = kT0 + 3600.0 * d;
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 3600.0 * d);
    AddAssociated(&b, map_.ids[0], PositionOf(0), 0.1, t);
    if (d < 3) AddNegative(&b, map_.ids[2], 4.0, t);
    if (d == 3) AddAssociated(&b, map_.ids[2], PositionOf(2), 0.1, t);
    AddNegative(&b, map_.ids[3], 0.2, t);
    Ingest(b);
    if (d != 2) Merge();  // Drives 2 and 3 merge together: the sighting comes before review.
  }
  for (const auto& c : Changes(proto::v1::CHANGE_STATUS_PENDING)) {
    EXPECT_NE(c.kind(), proto::v1::CHANGE_KIND_RETIRE) << "landmark " << c.landmark_id();
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(map_.store->GetLandmark(map_.ids[i])->state, LandmarkState::kActive) << i;
  }
}

// Estimates that claim 0.03 m but are 0.09 m off per axis (as the fleet experiment's, mapdb/
// README.md "Covariance honesty"): with the model error every drive's record is an
// inlier; with the covariances as reported, the 99.9 % gate drops a good share of them.

// The drives behind all changes (each counts only its inliers' drives).
int64_t DrivesBehindChanges(ReviewStore& review) {
  const StatusOr<proto::v1::ChangeList> list = review.List(ChangeFilter{});
  EXPECT_TRUE(list.ok());
  int64_t drives = 0;
  if (list.ok()) {
    for (const auto& c : list->changes()) drives += c.evidence().drive_count();
  }
  return drives;
}

TEST_F(MergeEngineTest, OverconfidentEstimatesKeepEveryDriveWithTheModelError) {
  IngestOverconfidentDrives();
  options_.model_error = ModelErrorOptions::Uniform(0.08);
  Merge();
  EXPECT_EQ(DrivesBehindChanges(*review_), 20);  // 4 poles x 5 drives.
}

TEST_F(MergeEngineTest, OverconfidentEstimatesAsReportedLoseDrivesToTheGate) {
  IngestOverconfidentDrives();
  options_.model_error = ModelErrorOptions::Uniform(0.0);
  Merge();
  EXPECT_LE(DrivesBehindChanges(*review_), 17);
}

TEST_F(MergeEngineTest, SmallRefinementsApplyAutomaticallyAndMovesWaitForReview) {
  // Pole 0 is 5 cm off: refined without review. Pole 1 is 1.5 m off: a move, pending.
  for (int d = 0; d < 3; ++d) {
    const double t = kT0 + 3600.0 * d;
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 3600.0 * d);
    AddAssociated(&b, map_.ids[0], Offset(PositionOf(0), 0.05, 0.0), 0.05, t);
    AddAssociated(&b, map_.ids[1], Offset(PositionOf(1), 0.0, 1.5), 0.1, t);
    Ingest(b);
  }
  const Revision before = *map_.store->GetRevision();
  const MergeReport r = Merge();
  EXPECT_EQ(r.refinements_applied, 1);
  EXPECT_EQ(r.proposals_created, 1);
  EXPECT_EQ(r.revision.value(), before.value() + 1);
  const Landmark refined = *map_.store->GetLandmark(map_.ids[0]);
  EXPECT_NEAR(DistanceM(refined.geometry_wgs84[0], PositionOf(0)), 0.05, 0.01);
  EXPECT_LT(refined.covariance_en_m2(0, 0), 0.3 * 0.3);
  EXPECT_EQ(refined.revision.value(), before.value() + 1);
  const auto applied = Changes(proto::v1::CHANGE_STATUS_APPLIED);
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(applied[0].kind(), proto::v1::CHANGE_KIND_REFINE);
  ASSERT_EQ(applied[0].decisions_size(), 1);
  EXPECT_EQ(applied[0].decisions(0).operator_(), "fleet-merge");
  const auto pending = Changes(proto::v1::CHANGE_STATUS_PENDING);
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_MOVE);
  EXPECT_NEAR(pending[0].evidence().offset_m(), 1.5, 0.01);
  // Rejected, the move stays out of the map and is not proposed again by the same evidence.
  ASSERT_TRUE(review_->Reject(pending[0].id(), "alice", "construction site", kT0).ok());
  Merge();
  EXPECT_TRUE(Changes(proto::v1::CHANGE_STATUS_PENDING).empty());
  EXPECT_LT(DistanceM(map_.store->GetLandmark(map_.ids[1])->geometry_wgs84[0], PositionOf(1)), 1e-6);
}

TEST_F(MergeEngineTest, RevertRestoresTheEarlierRevision) {
  for (int d = 0; d < 3; ++d) {
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 3600.0 * d);
    AddAssociated(&b, map_.ids[1], Offset(PositionOf(1), 2.0, 0.0), 0.1, kT0 + 3600.0 * d);
    Ingest(b);
  }
  Merge();
  const Revision before = *map_.store->GetRevision();
  const auto pending = Changes(proto::v1::CHANGE_STATUS_PENDING);
  ASSERT_EQ(pending.size(), 1u);
  ASSERT_TRUE(review_->Approve(pending[0].id(), "alice", "", kT0).ok());
  EXPECT_NEAR(DistanceM(map_.store->GetLandmark(map_.ids[1])->geometry_wgs84[0], PositionOf(1)), 2.0, 0.01);
  const StatusOr<proto::v1::RevertResult> r = review_->Revert(before, "bob", "bad move", kT0);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->new_revision(), before.value() + 2);
  EXPECT_EQ(r->reverted_change_ids_size(), 1);
  EXPECT_LT(DistanceM(map_.store->GetLandmark(map_.ids[1])->geometry_wgs84[0], PositionOf(1)), 1e-6);
  EXPECT_EQ(review_->Get(pending[0].id())->status(), proto::v1::CHANGE_STATUS_REVERTED);
  const StatusOr<proto::v1::AuditLog> audit = review_->Audit(10);
  ASSERT_TRUE(audit.ok());
  ASSERT_EQ(audit->entries_size(), 2);
  EXPECT_EQ(audit->entries(0).decision().operator_(), "bob");
  EXPECT_EQ(audit->entries(0).decision().verdict(), proto::v1::VERDICT_REVERT);
  EXPECT_EQ(audit->entries(1).decision().operator_(), "alice");
  EXPECT_FALSE(review_->Revert(Revision(r->new_revision()), "bob", "", kT0).ok());
}

}  // namespace
}  // namespace rl::mapdb

namespace rl::mapdb {
namespace {

TEST(MapctlMerge, MergesStoredBatchesAndPrintsTheReport) {
  std::vector<Landmark> landmarks = {testing::MakePoint("test:pole/0", LandmarkClass::kPole,
                                                        kCentre.lat_deg, kCentre.lon_deg)};
  StatusOr<testing::FleetMap> map = testing::MakeFleetMap(landmarks);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  for (int d = 0; d < 3; ++d) {
    auto b = MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car", 3600.0 * d);
    AddCandidate(&b, "c", proto::v1::LANDMARK_CLASS_TREE, Offset(kCentre, 8, 8), 0.1, kT0);
    ASSERT_TRUE(map->fleet->Ingest(b, "car", kT0).ok());
  }
  const std::string path = map->path;
  map->fleet.reset();
  map->store.reset();
  const std::string command = testing::BinaryDir() + "/bin/mapctl merge --db " + path + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[256];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) out += buffer;
  EXPECT_EQ(pclose(pipe), 0) << out;
  EXPECT_NE(out.find("batches merged        3"), std::string::npos) << out;
  EXPECT_NE(out.find("proposals created     1"), std::string::npos) << out;
  // A second run finds nothing new.
  pipe = popen(command.c_str(), "r");
  out.clear();
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) out += buffer;
  EXPECT_EQ(pclose(pipe), 0);
  EXPECT_NE(out.find("batches merged        0"), std::string::npos) << out;
}

}  // namespace
}  // namespace rl::mapdb
