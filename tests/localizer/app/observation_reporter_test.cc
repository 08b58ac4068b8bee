#include "localizer/app/run_observations.h"

#include <gtest/gtest.h>

namespace rl::app {
namespace {

LocalMapLandmark Point(const std::string& id, LandmarkClass c, double e, double n) {
  LocalMapLandmark l;
  l.id = id;
  l.landmark_class = c;
  l.points_m = {{e, n}};
  return l;
}

LocalMapLandmark Wall(const std::string& id, Eigen::Vector2d a, Eigen::Vector2d b) {
  LocalMapLandmark l;
  l.id = id;
  l.landmark_class = LandmarkClass::kWall;
  l.points_m = {a, b};
  return l;
}

class ObservationReporterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto p = Projection::LocalTransverseMercator({53.576, 9.9558});
    ASSERT_TRUE(p.ok());
    projection_ = std::move(*p);
    options_.vehicle_id = "car-1";
    options_.drive_id = "drive-7";
    options_.unix_offset_s = 1.7e9;
    // The view geometry on its own; the free-space evidence: observation_free_space_test.cc.
    options_.require_free_space = false;
  }

  // A lidar of 60 m range on the roof, looking all around.
  static std::vector<ViewSensor> Lidar() {
    ViewSensor s;
    s.lidar = true;
    s.max_range_m = 60.0;
    return {s};
  }

  // Drives east along y = 0 from x = 0 to 40 m at 4 m/s with a 0.1 m pose sigma.
  static void Drive(ObservationReporter* r, double t_end_s = 10.0) {
    for (int i = 0; i * 0.05 <= t_end_s + 1e-9; ++i) {
      const double t = i * 0.05;
      r->AddPose(t, SE2(4.0 * t, 0.0, 0.0), Eigen::Matrix3d::Identity() * 0.01);
    }
  }

  std::unique_ptr<Projection> projection_;
  ObservationReportOptions options_;
};

TEST_F(ObservationReporterTest, UnseenPoleInViewGivesNegativeEvidenceAndOneBehindAWallNone) {
  ObservationReporter r(options_, *projection_, Lidar(), [](const std::string&) { return int64_t{3}; });
  r.SetMap({Point("11", LandmarkClass::kPole, 20.0, 8.0),     // In view, unseen.
            Point("12", LandmarkClass::kPole, 20.0, -20.0),   // Behind the wall at y = -10.
            Wall("13", {0.0, -10.0}, {60.0, -10.0}),
            Point("14", LandmarkClass::kTree, 200.0, 0.0)});  // Out of range.
  Drive(&r);
  const auto batches = r.Collect(10.0, {}, 5, /*final=*/true);
  ASSERT_EQ(batches.size(), 1u);
  const auto& b = batches[0];
  EXPECT_EQ(b.batch_id(), "car-1/drive-7/000000");
  EXPECT_EQ(b.vehicle_id(), "car-1");
  EXPECT_EQ(b.map_revision(), 5);
  EXPECT_DOUBLE_EQ(b.start_unix_s(), 1.7e9);
  EXPECT_DOUBLE_EQ(b.end_unix_s(), 1.7e9 + 10.0);
  ASSERT_EQ(b.pose_covariance_size(), 9);
  EXPECT_NEAR(b.pose_covariance(0), 0.01, 1e-12);
  ASSERT_EQ(b.negative_size(), 1);
  EXPECT_EQ(b.negative(0).landmark_id(), 11);
  EXPECT_EQ(b.negative(0).num_passes(), 1);
  // In view (within 36 m) for the whole drive, sampled every 0.5 s: 21 samples of 2/s * 0.5 s.
  EXPECT_NEAR(b.negative(0).expected_detections(), 21.0, 1e-9);
  EXPECT_EQ(b.associated_size(), 0);
}

TEST_F(ObservationReporterTest, AssociatedStateIsReportedOnceAndSuppressesNegativeEvidence) {
  ObservationReporter r(options_, *projection_, Lidar(), [](const std::string& id) {
    return id == "11" ? int64_t{4} : int64_t{0};
  });
  r.SetMap({Point("11", LandmarkClass::kPole, 20.0, 8.0)});
  slam::LandmarkState seen;
  seen.id = 1;
  seen.value = {20.1, 8.05};
  seen.covariance = Eigen::Matrix2d::Identity() * 0.01;
  seen.num_observations = 30;
  seen.first_seen = Timestamp(1.0);
  seen.last_seen = Timestamp(4.0);
  seen.map_id = "11";
  slam::LandmarkState fresh;  // A new tree, still being observed at t = 10: not yet settled.
  fresh.id = 2;
  fresh.landmark_class = LandmarkClass::kTree;
  fresh.value = {30.0, 5.0};
  fresh.covariance = Eigen::Matrix2d::Identity() * 0.04;
  fresh.num_observations = 12;
  fresh.first_seen = Timestamp(6.0);
  fresh.last_seen = Timestamp(9.5);
  slam::LandmarkState radar;  // A radar point feature: no class, reported with its kind.
  radar.id = 3;
  radar.value = {25.0, -5.0};
  radar.num_observations = 9;
  radar.last_seen = Timestamp(2.0);

  Drive(&r, 10.0);
  auto first = r.Collect(10.0, {seen, fresh, radar}, 7, /*final=*/false);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(first[0].associated_size(), 1);
  const auto& a = first[0].associated(0);
  EXPECT_EQ(a.landmark_id(), 11);
  EXPECT_EQ(a.map_revision(), 4);
  EXPECT_EQ(a.num_detections(), 30);
  EXPECT_DOUBLE_EQ(a.first_seen_unix_s(), 1.7e9 + 1.0);
  EXPECT_NEAR(a.covariance().ee_m2(), 0.01 + 0.02 * 0.02, 1e-12);
  ASSERT_EQ(a.estimated_geometry_wgs84_size(), 1);
  auto back = projection_->Forward({a.estimated_geometry_wgs84(0).lat_deg(), a.estimated_geometry_wgs84(0).lon_deg()});
  ASSERT_TRUE(back.ok());
  // Reported without the map prior (default sigma hypot(0.1, 0.1) m: lambda 50 against 100).
  EXPECT_NEAR((*back - Eigen::Vector2d(20.15, 8.075)).norm(), 0.0, 1e-6);
  // The tree was seen 0.5 s ago: not settled. The radar point settled: a candidate of kind point.
  ASSERT_EQ(first[0].candidates_size(), 1);
  EXPECT_EQ(first[0].candidates(0).candidate_id(), "slam-3");
  EXPECT_EQ(first[0].candidates(0).landmark_class(), proto::v1::LANDMARK_CLASS_UNSPECIFIED);
  ASSERT_TRUE(first[0].candidates(0).has_kind());
  EXPECT_EQ(first[0].candidates(0).kind(), proto::v1::CANDIDATE_KIND_POINT);
  EXPECT_EQ(first[0].negative_size(), 0);    // Pole 11 was associated.
  EXPECT_EQ(r.counts().candidates_without_class, 1);

  for (double t = 10.05; t <= 20.0 + 1e-9; t += 0.05) {
    r.AddPose(t, SE2(40.0 + 4.0 * (t - 10.0), 0.0, 0.0), Eigen::Matrix3d::Identity() * 0.01);
  }
  auto second = r.Collect(20.0, {seen, fresh, radar}, 7, /*final=*/false);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].batch_id(), "car-1/drive-7/000001");
  EXPECT_EQ(second[0].associated_size(), 0);  // Reported once.
  ASSERT_EQ(second[0].candidates_size(), 1);
  EXPECT_EQ(second[0].candidates(0).candidate_id(), "slam-2");
  EXPECT_EQ(second[0].candidates(0).landmark_class(), proto::v1::LANDMARK_CLASS_TREE);
  EXPECT_FALSE(second[0].candidates(0).has_kind());  // A classified candidate needs no kind.
  EXPECT_TRUE(r.Collect(30.0, {seen, fresh, radar}, 7, /*final=*/true).empty());  // Nothing left.
}

TEST_F(ObservationReporterTest, RadarLinesAreLineCandidatesAndUnclassifiedOnesCanBeLeftOut) {
  slam::LandmarkState line;  // A radar line feature (theta, d) with its extent.
  line.id = 4;
  line.kind = ObservationKind::kLine;
  line.value = {M_PI / 2.0, 12.0};
  line.covariance = Eigen::Matrix2d::Identity() * 1e-3;
  line.extent_min_m = -5.0;
  line.extent_max_m = 5.0;
  line.num_observations = 6;
  line.last_seen = Timestamp(2.0);
  {
    ObservationReporter r(options_, *projection_, Lidar(), nullptr);
    Drive(&r);
    const auto b = r.Collect(10.0, {line}, 1, /*final=*/true);
    ASSERT_EQ(b.size(), 1u);
    ASSERT_EQ(b[0].candidates_size(), 1);
    EXPECT_EQ(b[0].candidates(0).landmark_class(), proto::v1::LANDMARK_CLASS_UNSPECIFIED);
    EXPECT_EQ(b[0].candidates(0).kind(), proto::v1::CANDIDATE_KIND_LINE);
    EXPECT_EQ(b[0].candidates(0).geometry_wgs84_size(), 2);
  }
  options_.report_unclassified_candidates = false;  // As older vehicles: classified ones only.
  ObservationReporter r(options_, *projection_, Lidar(), nullptr);
  Drive(&r);
  const auto b = r.Collect(10.0, {line}, 1, /*final=*/true);
  for (const auto& batch : b) EXPECT_EQ(batch.candidates_size(), 0);
  EXPECT_EQ(r.counts().candidates_without_class, 0);
}

TEST_F(ObservationReporterTest, UnassociatedStateNextToTheLandmarkCountsAsDetection) {
  ObservationReporter r(options_, *projection_, Lidar(), nullptr);
  r.SetMap({Point("11", LandmarkClass::kCorner, 20.0, 8.0), Point("12", LandmarkClass::kCorner, 20.0, -8.0)});
  slam::LandmarkState near;  // Ambiguous between two map corners, say: no association, but seen.
  near.id = 5;
  near.landmark_class = LandmarkClass::kCorner;
  near.value = {20.4, 8.3};
  near.covariance = Eigen::Matrix2d::Identity() * 0.01;
  near.num_observations = 2;  // Too few for a candidate.
  near.last_seen = Timestamp(3.0);
  Drive(&r);
  const auto b = r.Collect(10.0, {near}, 1, /*final=*/true);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_EQ(b[0].negative_size(), 1);
  EXPECT_EQ(b[0].negative(0).landmark_id(), 12);
  EXPECT_EQ(b[0].candidates_size(), 0);
}

TEST_F(ObservationReporterTest, RawDetectionNextToTheLandmarkCountsAsDetection) {
  ObservationReporter r(options_, *projection_, Lidar(), nullptr);
  r.SetMap({Point("11", LandmarkClass::kPole, 20.0, 8.0), Point("12", LandmarkClass::kPole, 20.0, -8.0)});
  Drive(&r);
  // Seen once from (8, 0), never confirmed as a state: pole 11 is there.
  r.AddDetections(SE2(8.0, 0.0, 0.0), {{12.3, 7.8}});
  const auto b = r.Collect(10.0, {}, 1, /*final=*/true);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_EQ(b[0].negative_size(), 1);
  EXPECT_EQ(b[0].negative(0).landmark_id(), 12);
}

TEST_F(ObservationReporterTest, UncertainPosesGiveNoNegativeEvidence) {
  ObservationReporter r(options_, *projection_, Lidar(), nullptr);
  r.SetMap({Point("11", LandmarkClass::kPole, 20.0, 8.0)});
  for (double t = 0.0; t <= 10.0; t += 0.05) {
    r.AddPose(t, SE2(4.0 * t, 0.0, 0.0), Eigen::Matrix3d::Identity() * 4.0);  // 2 m sigma.
  }
  EXPECT_TRUE(r.Collect(10.0, {}, 1, /*final=*/true).empty());
}

TEST_F(ObservationReporterTest, RadarFieldOfViewLimitsWhatShouldHaveBeenSeen) {
  DriveInfo info;
  SensorInfo front;
  front.id = SensorId(1);
  front.type = SensorType::kRadar;
  front.fov_rad = 1.0;
  front.max_range_m = 100.0;
  SensorInfo camera;
  camera.id = SensorId(20);
  camera.type = SensorType::kCamera;
  info.sensors = {front, camera};
  const auto sensors = ViewSensorsOf(info, /*use_radar=*/true, /*use_lidar=*/true);
  ASSERT_EQ(sensors.size(), 1u);
  ObservationReporter r(options_, *projection_, sensors, nullptr);
  // Abeam of the whole drive (outside the front radar's +-0.5 rad) and ahead (inside).
  r.SetMap({Point("21", LandmarkClass::kPole, 20.0, 30.0), Point("22", LandmarkClass::kPole, 50.0, 2.0)});
  Drive(&r, 5.0);
  const auto b = r.Collect(5.0, {}, 1, /*final=*/true);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_EQ(b[0].negative_size(), 1);
  EXPECT_EQ(b[0].negative(0).landmark_id(), 22);
}

}  // namespace
}  // namespace rl::app
