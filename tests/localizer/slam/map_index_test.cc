#include <gtest/gtest.h>

#include "localizer/slam/map_index.h"

namespace rl::slam {
namespace {

std::vector<LocalMapLandmark> TestMap() {
  std::vector<LocalMapLandmark> m;
  m.push_back({"p1", LandmarkClass::kPole, {{0.0, 0.0}}, 0.05});
  m.push_back({"t1", LandmarkClass::kTree, {{3.0, 0.0}}, std::nullopt});
  m.push_back({"w1", LandmarkClass::kWall, {{-50.0, 10.0}, {50.0, 10.0}, {50.0, 60.0}}, 0.1});
  m.push_back({"l1", LandmarkClass::kLaneMarking, {{-50.0, 2.0}, {50.0, 2.0}}, std::nullopt});
  return m;
}

TEST(MapIndex, FindsPointsByClassNearestFirst) {
  MapIndex index(TestMap());
  auto hits = index.Query({1.0, 0.0}, 5.0, {LandmarkClass::kPole, LandmarkClass::kTree});
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(index.landmarks()[hits[0].landmark_index].id, "p1");
  EXPECT_NEAR(hits[0].distance_m, 1.0, 1e-12);
  EXPECT_EQ(index.landmarks()[hits[1].landmark_index].id, "t1");
  // Other classes are not returned.
  EXPECT_TRUE(index.Query({1.0, 0.0}, 5.0, {LandmarkClass::kCorner}).empty());
  EXPECT_EQ(index.Query({1.0, 0.0}, 5.0, {LandmarkClass::kTree}).size(), 1u);
}

TEST(MapIndex, FindsTheMiddleOfALongWallAndWhichSegment) {
  MapIndex index(TestMap());
  auto hits = index.Query({0.3, 8.5}, 2.0, {LandmarkClass::kWall});
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].segment_index, 0);
  EXPECT_NEAR(hits[0].distance_m, 1.5, 1e-9);
  hits = index.Query({49.0, 30.0}, 2.0, {LandmarkClass::kWall});
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].segment_index, 1);
  EXPECT_TRUE(index.Query({0.0, 14.0}, 2.0, {LandmarkClass::kWall}).empty());
}

TEST(MapIndex, UsesTheDefaultSigmaWhereTheMapHasNone) {
  MapIndexOptions o;
  o.default_sigma_m = 0.3;
  MapIndex index(TestMap(), o);
  EXPECT_DOUBLE_EQ(index.SigmaOf(0), 0.05);
  EXPECT_DOUBLE_EQ(index.SigmaOf(1), 0.3);
  EXPECT_EQ(index.FindById("w1"), 2);
  EXPECT_EQ(index.FindById("nope"), -1);
}

TEST(MapIndex, FindByIdMatchesTheSensorReadIdentityWhereOneIsGiven) {
  // Served tiles: ids are the map service's, the sensor reads the source id (e.g. a barcode).
  std::vector<LocalMapLandmark> m;
  m.push_back({"1", LandmarkClass::kPole, {{0.0, 0.0}}, 0.05, "7"});
  m.push_back({"7", LandmarkClass::kPole, {{5.0, 0.0}}, 0.05, "12"});
  m.push_back({"9", LandmarkClass::kPole, {{9.0, 0.0}}, 0.05});
  MapIndex index(m);
  EXPECT_EQ(index.FindById("7"), 0);   // Not the landmark whose service id is 7.
  EXPECT_EQ(index.FindById("12"), 1);
  EXPECT_EQ(index.FindById("1"), -1);  // A service id alone is no sensor identity here.
  EXPECT_EQ(index.FindById("9"), 2);   // No sensor identity: the id is matched.
}

}  // namespace
}  // namespace rl::slam
