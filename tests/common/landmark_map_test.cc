#include "common/landmark_map.h"

#include <gtest/gtest.h>

namespace rl {
namespace {

constexpr char kMap[] = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.9558, 53.5760]},
  "properties": {"id": "lamp-1", "class": "pole", "sigma": 0.1, "height_m": 6}},
 {"type": "Feature", "geometry": {"type": "LineString",
  "coordinates": [[9.9560, 53.5760], [9.9570, 53.5761]]},
  "properties": {"id": "wall-1", "class": "wall"}},
 {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.9, 53.5]},
  "properties": {"id": "x", "class": "bench"}},
 {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.9, 95.0]},
  "properties": {"id": "y", "class": "tree"}},
 {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.9, 53.5]},
  "properties": {"class": "tree"}},
 {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.9, 53.5]},
  "properties": {"id": "z", "class": "wall"}}
]})";

TEST(LandmarkMap, ParsesUsableFeaturesAndReportsTheRest) {
  std::vector<SkippedFeature> skipped;
  auto map = ParseLandmarkMapGeoJson(kMap, &skipped);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  ASSERT_EQ(map->features.size(), 2u);
  EXPECT_EQ(map->features[0].id, "lamp-1");
  EXPECT_EQ(map->features[0].landmark_class, LandmarkClass::kPole);
  EXPECT_EQ(*map->features[0].sigma_m, 0.1);
  EXPECT_EQ(map->features[0].properties.Find("height_m")->as_number(), 6.0);
  EXPECT_EQ(map->features[1].geometry.size(), 2u);
  ASSERT_EQ(skipped.size(), 4u);
  EXPECT_NE(skipped[0].reason.find("bench"), std::string::npos);
  EXPECT_NE(skipped[1].reason.find("latitude"), std::string::npos);
  EXPECT_NE(skipped[2].reason.find("id"), std::string::npos);
  EXPECT_NE(skipped[3].reason.find("LineString"), std::string::npos);
}

TEST(LandmarkMap, WriteThenReadKeepsEverything) {
  auto map = ParseLandmarkMapGeoJson(kMap, nullptr);
  ASSERT_TRUE(map.ok());
  auto again = ParseLandmarkMapGeoJson(LandmarkMapToGeoJson(*map), nullptr);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->features.size(), map->features.size());
  for (size_t i = 0; i < map->features.size(); ++i) {
    EXPECT_EQ(again->features[i].id, map->features[i].id);
    EXPECT_EQ(again->features[i].properties, map->features[i].properties);
    EXPECT_EQ(again->features[i].geometry[0].lat_deg, map->features[i].geometry[0].lat_deg);
  }
}

TEST(LandmarkMap, RejectsDocumentsThatAreNotFeatureCollections) {
  EXPECT_FALSE(ParseLandmarkMapGeoJson("{\"type\": \"Feature\"}", nullptr).ok());
  EXPECT_FALSE(ParseLandmarkMapGeoJson("{\"type\": \"FeatureCollection\"", nullptr).ok());
}

TEST(LandmarkMap, ProjectsIntoTheLocalFrame) {
  auto map = ParseLandmarkMapGeoJson(kMap, nullptr);
  ASSERT_TRUE(map.ok());
  auto proj = Projection::LocalTransverseMercator({53.5760, 9.9558});
  ASSERT_TRUE(proj.ok());
  auto local = ToLocalFrame(*map, **proj);
  ASSERT_TRUE(local.ok());
  EXPECT_NEAR((*local)[0].points_m[0].norm(), 0.0, 1e-6);
  EXPECT_NEAR((*local)[1].points_m[0].x(), 13.25, 0.1);  // 0.0002 deg of longitude at 53.6 N.
}

}  // namespace
}  // namespace rl
