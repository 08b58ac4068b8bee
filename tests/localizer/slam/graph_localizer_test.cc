// The localizer end to end on synthetic stadium drives (tests/helpers/slam_scenes.h).

#include <gtest/gtest.h>

#include "localizer/slam/graph_localizer.h"
#include "tests/helpers/slam_scenes.h"

namespace rl::slam {
namespace {

using rl::testing::MakeStadiumScene;
using rl::testing::RunScene;
using rl::testing::SlamSceneOptions;

class LocalizerSeedTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(LocalizerSeedTest, PointAndLineObservationsWithAMapTrackTheLoop) {
  SlamSceneOptions so;
  so.seed = GetParam();
  so.duration_s = 50.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.initial_pose = scene.truth.front().T_map_vehicle;
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  const auto r = RunScene(scene, &loc, /*gnss=*/false, /*observations=*/true, /*twists=*/true);
  ASSERT_FALSE(r.poses.empty());
  EXPECT_LT(r.p68_error_m, 0.15);
  EXPECT_LT(r.max_error_m, 0.6);
  EXPECT_GT(loc.summary().map_associations, 20);
  EXPECT_GT(loc.summary().marginalised_poses, 100);
  // Covariances are positive definite.
  for (const auto& p : r.poses) ASSERT_GT(p.covariance.determinant(), 0.0);
}

TEST_P(LocalizerSeedTest, InitialisesFromGnssWithoutAnInitialPose) {
  SlamSceneOptions so;
  so.seed = GetParam();
  so.duration_s = 50.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.expect_gnss = true;
  o.init_from_map = false;  // The GNSS rigid fit after 15 m of travel.
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  const auto r = RunScene(scene, &loc, true, true, true);
  EXPECT_EQ(loc.summary().initialised_by, "gnss");
  ASSERT_GT(r.position_errors_m.size(), 100u);
  // Once the map holds it, GNSS noise (1 m) no longer shows.
  std::vector<double> late(r.position_errors_m.end() - 100, r.position_errors_m.end());
  std::sort(late.begin(), late.end());
  EXPECT_LT(late[68], 0.2);
}

TEST_P(LocalizerSeedTest, InitialisesFromTheMapAtTheFirstGnssFix) {
  SlamSceneOptions so;
  so.seed = GetParam();
  so.duration_s = 20.0;
  so.pole_jitter_m = 2.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.expect_gnss = true;
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  const auto r = RunScene(scene, &loc, true, true, true);
  EXPECT_EQ(loc.summary().initialised_by, "map");
  ASSERT_TRUE(loc.summary().initialised_at.has_value());
  EXPECT_LT(loc.summary().initialised_at->seconds, 1.5);  // GNSS alone needs 15 m = 1.9 s of travel.
  ASSERT_FALSE(r.poses.empty());
  EXPECT_LT(r.max_error_m, 0.5);
}

// Few landmarks per scan (a sparse street, a short range): no single scan aligns, the evidence
// of the last seconds in the dead-reckoning frame does (initialisation with growing evidence).
TEST_P(LocalizerSeedTest, InitialisesFromTheMapWithEvidenceGatheredOverSeconds) {
  SlamSceneOptions so;
  so.seed = GetParam();
  so.duration_s = 20.0;
  so.pole_jitter_m = 2.0;
  so.detection_probability = 0.1;
  so.sensor_range_m = 20.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.expect_gnss = true;
  o.init_from_map = true;
  o.init_gnss_min_travel_m = 1e3;  // No GNSS heading: the map alone initialises.
  GraphLocalizerOptions one_scan = o;
  one_scan.init_map_max_window_s = one_scan.init_map_window_s;
  GraphLocalizer loc_one_scan(one_scan);
  loc_one_scan.SetMap(scene.map);
  RunScene(scene, &loc_one_scan, true, true, true);
  EXPECT_GT(loc_one_scan.summary().init_map_attempts, 5);
  EXPECT_GT(loc_one_scan.summary().init_map_outcomes.count("too_few_observations"), 0u);

  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  const auto r = RunScene(scene, &loc, true, true, true);
  EXPECT_EQ(loc.summary().initialised_by, "map");
  ASSERT_TRUE(loc.summary().initialised_at.has_value());
  EXPECT_LT(loc.summary().initialised_at->seconds, 4.0);
  if (loc_one_scan.summary().initialised_at.has_value()) {
    EXPECT_LT(loc.summary().initialised_at->seconds, loc_one_scan.summary().initialised_at->seconds);
  }
  EXPECT_EQ(loc.summary().init_map_outcomes.at("aligned"), 1);
  ASSERT_FALSE(r.poses.empty());
  EXPECT_LT(r.max_error_m, 0.5);
}

// GNSS fixes 8 m off for 20 s (claimed sigma 1 m) while the poles agree with the map.
TEST_P(LocalizerSeedTest, GnssMultipathDoesNotReinitialiseWhileTheMapAgrees) {
  SlamSceneOptions so;
  so.seed = GetParam();
  so.duration_s = 60.0;
  auto scene = MakeStadiumScene(so);
  for (GnssMeasurement& g : scene.gnss) {
    if (g.t.seconds >= 25.0 && g.t.seconds < 45.0) g.position_in_map += Eigen::Vector2d(6.0, 5.0);
  }
  for (const bool map_support : {true, false}) {
    GraphLocalizerOptions o;
    o.initial_pose = scene.truth.front().T_map_vehicle;
    if (!map_support) o.map_support_min_landmarks = 1000000;  // The plain GNSS divergence test.
    GraphLocalizer loc(o);
    loc.SetMap(scene.map);
    const auto r = RunScene(scene, &loc, true, true, true);
    if (map_support) {
      EXPECT_EQ(loc.summary().reinitialisations, 0);
      EXPECT_GE(loc.summary().gnss_far_fixes_map_supported, 10);
      EXPECT_LT(r.median_error_m, 0.3);
      EXPECT_LT(r.max_error_m, 1.0);  // The Cauchy-weighted fixes still pull a little in the turns.
    } else {
      EXPECT_GE(loc.summary().reinitialisations, 1);  // What the map support prevents.
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, LocalizerSeedTest, ::testing::Values(11u, 12u));

TEST(GraphLocalizer, MappingWithoutAMapBuildsTheLandmarks) {
  SlamSceneOptions so;
  so.seed = 5;
  so.duration_s = 40.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  GraphLocalizer loc(o);  // No map, no GNSS: the frame of the first pose (= truth start here).
  const auto r = RunScene(scene, &loc, false, true, true);
  EXPECT_EQ(loc.summary().initialised_by, "identity");
  const auto landmarks = loc.Landmarks();
  int points = 0;
  std::vector<double> errors;
  for (const auto& s : landmarks) {
    if (s.kind != ObservationKind::kPoint) continue;
    ++points;
    double best = 1e9;
    for (const auto& m : scene.map) {
      if (m.points_m.size() == 1) best = std::min(best, (m.points_m[0] - s.value).norm());
    }
    errors.push_back(best);
  }
  ASSERT_GT(points, 20);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.5);
  EXPECT_LT(r.median_error_m, 1.0);
}

TEST(GraphLocalizer, RecoversAfterAJump) {
  SlamSceneOptions so;
  so.seed = 7;
  so.duration_s = 70.0;
  so.jump_at_s = 30.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.expect_gnss = true;
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  const auto r = RunScene(scene, &loc, true, true, true);
  EXPECT_GE(loc.summary().reinitialisations, 1);
  std::vector<double> late(r.position_errors_m.end() - 50, r.position_errors_m.end());
  std::sort(late.begin(), late.end());
  EXPECT_LT(late[25], 0.5);
}

TEST(GraphLocalizer, GnssAndWheelAloneStayNearTheGnssAccuracy) {
  SlamSceneOptions so;
  so.seed = 8;
  so.duration_s = 60.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.expect_gnss = true;
  GraphLocalizer loc(o);
  const auto r = RunScene(scene, &loc, true, false, true);
  ASSERT_FALSE(r.poses.empty());
  EXPECT_LT(r.p68_error_m, 1.5);
  EXPECT_LT(r.max_error_m, 5.0);
}

TEST(GraphLocalizer, ObservationsAloneWithoutOdometryStillTrack) {
  SlamSceneOptions so;
  so.seed = 9;
  so.duration_s = 30.0;
  so.observation_rate_hz = 20.0;
  const auto scene = MakeStadiumScene(so);
  GraphLocalizerOptions o;
  o.initial_pose = scene.truth.front().T_map_vehicle;
  o.initial_pose_sigma_m = 0.1;
  o.initial_pose_sigma_yaw_rad = 0.01;
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  const auto r = RunScene(scene, &loc, false, true, /*twists=*/false, 20.0);
  ASSERT_FALSE(r.poses.empty());
  EXPECT_LT(r.median_error_m, 0.5);
}

TEST(GraphLocalizerOptions, ValidateNamesTheProblem) {
  GraphLocalizerOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.window.max_poses = 1;
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_NE(o.Validate().message().find("max_poses"), std::string::npos);
  o = GraphLocalizerOptions();
  o.gnss_min_sigma_m = -1.0;
  EXPECT_FALSE(GraphLocalizer::Create(o).ok());
}

}  // namespace
}  // namespace rl::slam
