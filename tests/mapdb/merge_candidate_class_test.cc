// Candidates of unknown class (radar point and line features, LandmarkCandidate.kind): validation,
// storage, and how the merge resolves their class; the per-class model error.
#include <cmath>

#include <gtest/gtest.h>

#include "mapdb/merge.h"
#include "mapdb/merge_math.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"
#include "tests/helpers/fleet_harness.h"
#include "tests/helpers/mapdb_fixtures.h"

namespace rl::mapdb {
namespace {

using testing::AddAssociated;
using testing::AddCandidate;
using testing::DistanceM;
using testing::MakeBatch;
using testing::Offset;

constexpr double kT0 = 1.7e9;
const LatLon kCentre{testing::kHamburgLat, testing::kHamburgLon};

// A candidate as a radar-only vehicle sends it: no class, its kind.
void AddRadarCandidate(proto::v1::ObservationBatch* b, const std::string& id, const LatLon& p,
                       double t_unix_s, proto::v1::CandidateKind kind = proto::v1::CANDIDATE_KIND_POINT) {
  AddCandidate(b, id, proto::v1::LANDMARK_CLASS_UNSPECIFIED, p, 0.1, t_unix_s);
  b->mutable_candidates(b->candidates_size() - 1)->set_kind(kind);
}

TEST(CandidateKind, BatchesWithoutTheKindParseAndValidateAsBefore) {
  // A batch of an older vehicle: a classified candidate, field 7 absent on the wire.
  auto b = MakeBatch("old", "drive-0", "car", 0.0);
  AddCandidate(&b, "c0", proto::v1::LANDMARK_CLASS_TREE, kCentre, 0.1, kT0);
  std::string wire;
  ASSERT_TRUE(b.SerializeToString(&wire));
  proto::v1::ObservationBatch parsed;
  ASSERT_TRUE(parsed.ParseFromString(wire));
  EXPECT_FALSE(parsed.candidates(0).has_kind());
  EXPECT_TRUE(ValidateObservationBatch(parsed, ObservationLimits{}).ok());
  const StatusOr<int> stored = StoredCandidateClass(parsed.candidates(0));
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(*stored, static_cast<int>(LandmarkClass::kTree));
  // The new field round-trips.
  AddRadarCandidate(&b, "r0", kCentre, kT0);
  ASSERT_TRUE(b.SerializeToString(&wire));
  ASSERT_TRUE(parsed.ParseFromString(wire));
  ASSERT_TRUE(parsed.candidates(1).has_kind());
  EXPECT_EQ(parsed.candidates(1).kind(), proto::v1::CANDIDATE_KIND_POINT);
  EXPECT_TRUE(ValidateObservationBatch(parsed, ObservationLimits{}).ok());
  EXPECT_EQ(*StoredCandidateClass(parsed.candidates(1)), kUnknownPointClass);
}

TEST(CandidateKind, ValidationNamesTheFieldOfAMissingOrContradictingClass) {
  auto expect_error = [](const proto::v1::ObservationBatch& b, const std::string& part) {
    const Status s = ValidateObservationBatch(b, ObservationLimits{});
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find(part), std::string::npos) << s.message();
  };
  auto b = MakeBatch("b", "drive-0", "car", 0.0);
  AddCandidate(&b, "c0", proto::v1::LANDMARK_CLASS_UNSPECIFIED, kCentre, 0.1, kT0);
  expect_error(b, "candidates[0].landmark_class is 0");  // Neither class nor kind.
  b.mutable_candidates(0)->set_kind(proto::v1::CANDIDATE_KIND_UNSPECIFIED);
  expect_error(b, "candidates[0].landmark_class is 0");
  b.mutable_candidates(0)->set_kind(static_cast<proto::v1::CandidateKind>(9));
  expect_error(b, "candidates[0].kind is 9");
  b.mutable_candidates(0)->set_kind(proto::v1::CANDIDATE_KIND_LINE);
  b.mutable_candidates(0)->set_landmark_class(proto::v1::LANDMARK_CLASS_POLE);
  expect_error(b, "contradicts landmark_class LANDMARK_CLASS_POLE");
  b.mutable_candidates(0)->set_kind(proto::v1::CANDIDATE_KIND_POINT);
  EXPECT_TRUE(ValidateObservationBatch(b, ObservationLimits{}).ok());
  b.mutable_candidates(0)->set_landmark_class(proto::v1::LANDMARK_CLASS_UNSPECIFIED);
  b.mutable_candidates(0)->set_kind(proto::v1::CANDIDATE_KIND_LINE);
  EXPECT_TRUE(ValidateObservationBatch(b, ObservationLimits{}).ok());
  EXPECT_EQ(*StoredCandidateClass(b.candidates(0)), static_cast<int>(LandmarkClass::kWall));
}

TEST(MergeMath, ClassFromTheMapIsACornerAtAWallVertexElseTheCommonerOfPoleAndTree) {
  PointClassContext context;
  context.wall_vertices_en_m = {{10.0, 0.0}, {10.0, 20.0}};
  context.points_en_m = {{LandmarkClass::kTree, {3.0, 0.0}},
                         {LandmarkClass::kTree, {-8.0, 0.0}},
                         {LandmarkClass::kPole, {5.0, 5.0}},
                         {LandmarkClass::kPole, {50.0, 0.0}},   // Beyond the context radius.
                         {LandmarkClass::kPole, {0.0, -60.0}}};
  PointClassInference r = InferPointClassFromMap({10.2, 0.3}, context, 0.5, 20.0);
  ASSERT_TRUE(r.landmark_class);
  EXPECT_EQ(*r.landmark_class, LandmarkClass::kCorner);
  EXPECT_NE(r.reason.find("wall vertex"), std::string::npos);
  r = InferPointClassFromMap({0.0, 0.0}, context, 0.5, 20.0);  // 2 trees, 1 pole within 20 m.
  ASSERT_TRUE(r.landmark_class);
  EXPECT_EQ(*r.landmark_class, LandmarkClass::kTree);
  context.points_en_m.push_back({LandmarkClass::kPole, {0.0, 4.0}});
  r = InferPointClassFromMap({0.0, 0.0}, context, 0.5, 20.0);  // A tie: no class.
  EXPECT_FALSE(r.landmark_class);
  r = InferPointClassFromMap({0.0, 200.0}, context, 0.5, 20.0);  // Nothing around.
  EXPECT_FALSE(r.landmark_class);
}

TEST(ModelErrorOptions, PerClassValuesAndUniform) {
  const ModelErrorOptions o;
  EXPECT_DOUBLE_EQ(o.ForStoredClass(static_cast<int>(LandmarkClass::kPole)), 0.10);
  EXPECT_DOUBLE_EQ(o.ForStoredClass(static_cast<int>(LandmarkClass::kTree)), 0.11);
  EXPECT_DOUBLE_EQ(o.ForStoredClass(static_cast<int>(LandmarkClass::kCorner)), 0.08);
  EXPECT_DOUBLE_EQ(o.ForStoredClass(kUnknownPointClass), 0.11);
  EXPECT_DOUBLE_EQ(o.ForStoredClass(static_cast<int>(LandmarkClass::kLaneMarking)), o.line_m);
  const ModelErrorOptions u = ModelErrorOptions::Uniform(0.05);
  EXPECT_DOUBLE_EQ(u.ForStoredClass(static_cast<int>(LandmarkClass::kTree)), 0.05);
  EXPECT_DOUBLE_EQ(u.ForStoredClass(kUnknownPointClass), 0.05);
}

// A map with a pole, a tree and an L-shaped building wall whose corner vertex has no corner
// landmark; poles and trees around for the class context.
class MergeCandidateClassTest : public testing::MergeFixture {
 public:
  // 1-sigma (east) of pole 0 after a refinement from two drives of ten records each.
  double SigmaAfterCorrelatedDrives() {
    const double drive_offset_m[2] = {0.12, -0.08};
    for (int d = 0; d < 2; ++d) {
      auto b = Drive(d);
      for (int k = 0; k < 10; ++k) {
        AddAssociated(&b, map_.ids[0], Offset(kCentre, drive_offset_m[d] + 0.01 * (k % 3), 0.0), 0.1,
                      kT0 + 3600.0 * d + k);
      }
      Ingest(b);
    }
    Merge();
    const StatusOr<proto::v1::ChangeList> list = review_->List(ChangeFilter{});
    EXPECT_TRUE(list.ok());
    if (!list.ok() || list->changes_size() != 1) {
      ADD_FAILURE() << "expected one change";
      return 0.0;
    }
    EXPECT_EQ(list->changes(0).kind(), proto::v1::CHANGE_KIND_REFINE);
    return std::sqrt(list->changes(0).after().covariance().ee_m2());
  }

  int DrivesBehindPoleZero() {
    const double offsets[5][2] = {{0.09, -0.09}, {-0.12, 0.03}, {0.0, 0.13}, {0.1, 0.08}, {-0.07, -0.11}};
    for (int d = 0; d < 5; ++d) {
      auto b = Drive(d);
      AddAssociated(&b, map_.ids[0], Offset(kCentre, offsets[d][0], offsets[d][1]), 0.03, kT0 + 3600.0 * d);
      Ingest(b);
    }
    Merge();
    const StatusOr<proto::v1::ChangeList> list = review_->List(ChangeFilter{});
    EXPECT_TRUE(list.ok());
    int drives = 0;
    if (list.ok()) {
      for (const auto& c : list->changes()) drives += c.evidence().drive_count();
    }
    return drives;
  }

 protected:
  void SetUp() override {
    std::vector<Landmark> landmarks;
    landmarks.push_back(testing::MakePoint("test:pole/0", LandmarkClass::kPole, kCentre.lat_deg,
                                           kCentre.lon_deg));
    const LatLon tree = Offset(kCentre, 30.0, 0.0);
    landmarks.push_back(testing::MakePoint("test:tree/0", LandmarkClass::kTree, tree.lat_deg, tree.lon_deg));
    for (int i = 1; i <= 3; ++i) {  // A row of poles south of the street.
      const LatLon p = Offset(kCentre, 10.0 * i, -6.0);
      landmarks.push_back(testing::MakePoint("test:pole/" + std::to_string(i), LandmarkClass::kPole,
                                             p.lat_deg, p.lon_deg));
    }
    landmarks.push_back(testing::MakeLine("test:wall/0", LandmarkClass::kWall,
                                          {Offset(kCentre, 0.0, 40.0), Offset(kCentre, 20.0, 40.0),
                                           Offset(kCentre, 20.0, 60.0)}));
    for (Landmark& l : landmarks) l.covariance_en_m2 = IsotropicCovariance(0.3);
    MakeMap(landmarks);
  }

  proto::v1::ObservationBatch Drive(int d) {
    return MakeBatch("b" + std::to_string(d), "drive-" + std::to_string(d), "car-" + std::to_string(d),
                     3600.0 * d);
  }
};

TEST_F(MergeCandidateClassTest, RadarPointsNextToAMappedPoleAreThatPole) {
  for (int d = 0; d < 4; ++d) {  // 0.4 m east of pole 0, missed by the vehicles' association.
    auto b = Drive(d);
    AddRadarCandidate(&b, "r", Offset(kCentre, 0.4, 0.0), kT0 + 3600.0 * d);
    Ingest(b);
  }
  const MergeReport r = Merge();
  EXPECT_EQ(r.candidates_classified, 4);
  EXPECT_EQ(r.candidates_absorbed, 4);  // As pole candidates: fused as observations of the pole.
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_REFINE);
  EXPECT_EQ(pending[0].landmark_id(), map_.ids[0].value());
  EXPECT_EQ(pending[0].evidence().drive_count(), 4);
}

TEST_F(MergeCandidateClassTest, RadarPointsJoinAgreeingLidarCandidates) {
  const LatLon truth = Offset(kCentre, 15.0, 3.0);  // Between the poles and the tree: no context.
  for (int d = 0; d < 3; ++d) {
    auto b = Drive(d);
    if (d < 2) {
      AddCandidate(&b, "l", proto::v1::LANDMARK_CLASS_TREE, Offset(truth, 0.05 * d, -0.05), 0.1,
                   kT0 + 3600.0 * d);
    } else {
      AddRadarCandidate(&b, "r", Offset(truth, -0.1, 0.1), kT0 + 3600.0 * d);
    }
    Ingest(b);
  }
  const MergeReport r = Merge();
  EXPECT_EQ(r.candidates_classified, 1);
  EXPECT_EQ(r.additions_class_inferred, 0);
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);  // Three drives agree: two lidar, one radar.
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_ADD);
  EXPECT_EQ(pending[0].after().landmark_class(), proto::v1::LANDMARK_CLASS_TREE);
  EXPECT_EQ(pending[0].evidence().drive_count(), 3);
  EXPECT_EQ(pending[0].after().properties_json().find("fleet_class"), std::string::npos);
}

TEST_F(MergeCandidateClassTest, RadarOnlyPointsAtAWallVertexBecomeACornerAddition) {
  options_.infer_class_from_map = true;
  const LatLon vertex = Offset(kCentre, 20.0, 40.0);
  for (int d = 0; d < 3; ++d) {
    auto b = Drive(d);
    AddRadarCandidate(&b, "r", Offset(vertex, 0.1 * (d - 1), -0.15), kT0 + 3600.0 * d);
    // A radar line along the wall: stored as a wall-like line, not proposed.
    AddRadarCandidate(&b, "w", Offset(kCentre, 10.0, 40.0), kT0 + 3600.0 * d,
                      proto::v1::CANDIDATE_KIND_LINE);
    Ingest(b);
    const MergeReport r = Merge();
    EXPECT_EQ(r.proposals_created, d == 2 ? 1 : 0) << "after drive " << d;
  }
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_ADD);
  EXPECT_EQ(pending[0].after().landmark_class(), proto::v1::LANDMARK_CLASS_CORNER);
  EXPECT_NE(pending[0].after().properties_json().find("wall vertex"), std::string::npos);
  const LatLon at{pending[0].after().geometry_wgs84(0).lat_deg(), pending[0].after().geometry_wgs84(0).lon_deg()};
  EXPECT_LT(DistanceM(at, vertex), 0.2);
  // A fourth drive's radar point joins it (its members now carry the class).
  auto b = Drive(3);
  AddRadarCandidate(&b, "r", vertex, kT0 + 4 * 3600.0);
  Ingest(b);
  Merge();
  const auto after = Pending();
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].evidence().drive_count(), 4);
}

TEST_F(MergeCandidateClassTest, RadarOnlyPointsWaitWithoutTheMapsClass) {  // The default.
  for (int d = 0; d < 4; ++d) {
    auto b = Drive(d);
    AddRadarCandidate(&b, "r", Offset(kCentre, 20.0, 40.0), kT0 + 3600.0 * d);
    Ingest(b);
  }
  Merge();
  EXPECT_TRUE(Pending().empty());
}

TEST_F(MergeCandidateClassTest, RadarPointsNextToAMissedPoleMoveIt) {
  const LatLon moved_to = Offset(kCentre, 0.0, 2.0);  // Pole 0, 2 m north of its map position.
  for (int d = 0; d < 2; ++d) {
    auto b = Drive(d);
    AddRadarCandidate(&b, "r", Offset(moved_to, 0.05 * d, 0.0), kT0 + 3600.0 * d);
    testing::AddNegative(&b, map_.ids[0], 3.0, kT0 + 3600.0 * d);
    Ingest(b);
  }
  Merge();
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].kind(), proto::v1::CHANGE_KIND_MOVE);
  EXPECT_EQ(pending[0].landmark_id(), map_.ids[0].value());
  const LatLon at{pending[0].after().geometry_wgs84(0).lat_deg(), pending[0].after().geometry_wgs84(0).lon_deg()};
  EXPECT_LT(DistanceM(at, moved_to), 0.1);
}

TEST_F(MergeCandidateClassTest, RadarPointsAmongPolesBecomeAPoleAddition) {
  options_.infer_class_from_map = true;
  const LatLon truth = Offset(kCentre, 25.0, -6.0);  // In the row of poles.
  for (int d = 0; d < 3; ++d) {
    auto b = Drive(d);
    AddRadarCandidate(&b, "r", Offset(truth, 0.05 * d, 0.0), kT0 + 3600.0 * d);
    Ingest(b);
  }
  const MergeReport r = Merge();
  EXPECT_EQ(r.additions_class_inferred, 1);
  const auto pending = Pending();
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(pending[0].after().landmark_class(), proto::v1::LANDMARK_CLASS_POLE);
}

// Five drives claim 0.03 m on pole 0 and are about 0.1 m off per axis (fixed offsets): with the
// poles' model error (0.10 m) all five are inliers, as reported some fall to the 99.9 % gate.

TEST_F(MergeCandidateClassTest, PerClassModelErrorKeepsOverconfidentPoleRecords) {
  EXPECT_EQ(DrivesBehindPoleZero(), 5);
}

TEST_F(MergeCandidateClassTest, OverconfidentPoleRecordsAsReportedLoseDrives) {
  options_.model_error = ModelErrorOptions::Uniform(0.0);
  EXPECT_LT(DrivesBehindPoleZero(), 5);
}

// MRCLAM-like: two drives, ten records each of pole 0 that share their drive's offset (its pose
// error). The fused estimate may not claim more than two drives know.
TEST_F(MergeCandidateClassTest, ManyRecordsOfFewDrivesClaimWhatTheDrivesKnow) {
  const double with = SigmaAfterCorrelatedDrives();
  // Records: 0.1 m reported plus the poles' 0.10 m model error: 0.02 m^2 per axis; two drives know
  // 0.01 m^2, fused with the prior's 0.3 m: 1 / (1 / 0.09 + 1 / 0.01).
  EXPECT_NEAR(with, std::sqrt(1.0 / (1.0 / 0.09 + 1.0 / 0.01)), 1e-4);
}

TEST_F(MergeCandidateClassTest, CountingRecordsAsIndependentClaimsTooMuch) {
  options_.count_drives_not_records = false;
  EXPECT_LT(SigmaAfterCorrelatedDrives(), 0.06);  // About sqrt(0.02 / 20) fused with the prior.
}

}  // namespace
}  // namespace rl::mapdb
