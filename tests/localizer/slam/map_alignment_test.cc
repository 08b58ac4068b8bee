// Global alignment of point observations to the map near a position prior (map_alignment.h).

#include "localizer/slam/map_alignment.h"

#include <random>

#include <gtest/gtest.h>

namespace rl::slam {
namespace {

// Poles and trees scattered over 200 m x 200 m.
std::vector<LocalMapLandmark> ScatteredMap(uint32_t seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  std::vector<LocalMapLandmark> map;
  for (int i = 0; i < n; ++i) {
    LocalMapLandmark m;
    m.id = "lm" + std::to_string(i);
    m.landmark_class = i % 3 == 0 ? LandmarkClass::kTree : LandmarkClass::kPole;
    m.points_m = {Eigen::Vector2d(u(rng), u(rng))};
    map.push_back(m);
  }
  return map;
}

// Noisy observations (in the vehicle frame = odom frame here) of the map landmarks within 30 m,
// some of them without a class, plus clutter.
std::vector<AlignmentObservation> Observe(const std::vector<LocalMapLandmark>& map, const SE2& T_map_vehicle,
                                          uint32_t seed, int clutter) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 0.05);
  std::uniform_real_distribution<double> u(-25.0, 25.0);
  std::vector<AlignmentObservation> obs;
  for (const LocalMapLandmark& m : map) {
    const Eigen::Vector2d p = T_map_vehicle.Inverse() * m.points_m[0];
    if (p.norm() > 30.0) continue;
    AlignmentObservation o;
    o.p_in_odom = p + Eigen::Vector2d(n(rng), n(rng));
    o.classes = {m.landmark_class};
    obs.push_back(o);
  }
  for (int i = 0; i < clutter; ++i) {
    AlignmentObservation o;
    o.p_in_odom = Eigen::Vector2d(u(rng), u(rng));
    o.classes = {LandmarkClass::kPole, LandmarkClass::kTree};
    obs.push_back(o);
  }
  return obs;
}

class MapAlignmentSeedTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(MapAlignmentSeedTest, FindsTheHeadingAndPositionFromAnOffsetPrior) {
  const uint32_t seed = GetParam();
  const MapIndex index(ScatteredMap(seed, 400));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI), pos(-50.0, 50.0);
  for (int trial = 0; trial < 5; ++trial) {
    const SE2 truth(pos(rng), pos(rng), yaw(rng));
    const auto obs = Observe(index.landmarks(), truth, seed + trial, 10);
    // The prior (a GNSS fix) 3 m off.
    const Eigen::Vector2d prior = truth.translation() + Eigen::Vector2d(2.1, -2.1);
    const auto a = AlignToMap(obs, SE2(), prior, 5.0, index);
    ASSERT_TRUE(a.has_value()) << "trial " << trial;
    EXPECT_LT((a->T_map_odom.translation() - truth.translation()).norm(), 0.1) << "trial " << trial;
    EXPECT_LT(std::abs(WrapAngle(a->T_map_odom.yaw() - truth.yaw())), 0.01) << "trial " << trial;
    EXPECT_GE(a->inliers, 6);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, MapAlignmentSeedTest, ::testing::Values(3u, 4u));

TEST(MapAlignment, RefusesARegularRowOfPoles) {
  // Poles every 10 m on both sides of a straight road: every 10 m shift fits equally well.
  std::vector<LocalMapLandmark> map;
  for (int i = -20; i <= 20; ++i) {
    for (double side : {-6.0, 6.0}) {
      LocalMapLandmark m;
      m.id = "p" + std::to_string(map.size());
      m.points_m = {Eigen::Vector2d(10.0 * i, side)};
      map.push_back(m);
    }
  }
  const MapIndex index(map);
  const SE2 truth(3.0, 0.0, 0.0);
  const auto obs = Observe(map, truth, 1, 0);
  EXPECT_FALSE(AlignToMap(obs, SE2(), truth.translation(), 12.0, index).has_value());
  // Inside a prior smaller than the spacing the row is unambiguous again.
  const auto a = AlignToMap(obs, SE2(), truth.translation(), 3.0, index);
  ASSERT_TRUE(a.has_value());
  EXPECT_LT((a->T_map_odom.translation() - truth.translation()).norm(), 0.1);
}

TEST(MapAlignment, NeedsEnoughObservations) {
  const MapIndex index(ScatteredMap(1, 400));
  const SE2 truth(0.0, 0.0, 1.0);
  auto obs = Observe(index.landmarks(), truth, 1, 0);
  obs.resize(std::min<size_t>(obs.size(), 4));
  MapAlignmentReport report;
  EXPECT_FALSE(AlignToMap(obs, SE2(), truth.translation(), 5.0, index, {}, &report).has_value());
  EXPECT_EQ(report.outcome, MapAlignmentReport::Outcome::kTooFewObservations);
  EXPECT_EQ(report.observations, 4);
  EXPECT_FALSE(AlignToMap({}, SE2(), truth.translation(), 5.0, index, {}, &report).has_value());
  EXPECT_STREQ(MapAlignmentOutcomeName(report.outcome), "too_few_observations");
}

TEST(MapAlignment, ReportsWhyItDidOrDidNotTake) {
  const MapIndex index(ScatteredMap(2, 400));
  const SE2 truth(10.0, -20.0, 0.4);
  const auto obs = Observe(index.landmarks(), truth, 2, 5);
  MapAlignmentReport report;
  ASSERT_TRUE(AlignToMap(obs, SE2(), truth.translation(), 5.0, index, {}, &report).has_value());
  EXPECT_EQ(report.outcome, MapAlignmentReport::Outcome::kAligned);
  EXPECT_GE(report.inliers, 6);
  // Clutter only: nothing in the map matches.
  std::vector<AlignmentObservation> clutter;
  for (int i = 0; i < 12; ++i) {
    AlignmentObservation o;
    o.p_in_odom = Eigen::Vector2d(1.0 + 0.5 * i, 0.3 * i);
    o.classes = {LandmarkClass::kCorner};  // The map holds no corners.
    clutter.push_back(o);
  }
  EXPECT_FALSE(AlignToMap(clutter, SE2(), truth.translation(), 5.0, index, {}, &report).has_value());
  EXPECT_EQ(report.outcome, MapAlignmentReport::Outcome::kNoPeak);
}

// Landmarks 30-50 m away (a start in a wide street) align as well as near ones: the vote's
// heading steps smear them by range x step (0.9 m at 50 m), the refinement recovers it.
TEST(MapAlignment, AlignsOnFarLandmarks) {
  const MapIndex index(ScatteredMap(6, 400));
  const SE2 truth(-5.0, 15.0, -2.0);
  std::mt19937 rng(6);
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<AlignmentObservation> obs;
  for (const LocalMapLandmark& m : index.landmarks()) {
    const Eigen::Vector2d p = truth.Inverse() * m.points_m[0];
    if (p.norm() < 30.0 || p.norm() > 48.0) continue;
    AlignmentObservation o;
    o.p_in_odom = p + Eigen::Vector2d(n(rng), n(rng));
    o.classes = {m.landmark_class};
    obs.push_back(o);
  }
  ASSERT_GE(obs.size(), 6u);
  const auto a = AlignToMap(obs, SE2(), truth.translation() + Eigen::Vector2d(1.5, 1.5), 5.0, index);
  ASSERT_TRUE(a.has_value());
  EXPECT_LT((a->T_map_odom.translation() - truth.translation()).norm(), 0.15);
  EXPECT_LT(std::abs(WrapAngle(a->T_map_odom.yaw() - truth.yaw())), 0.005);
}

}  // namespace
}  // namespace rl::slam
