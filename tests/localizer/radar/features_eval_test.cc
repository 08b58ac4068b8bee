// Tests of the feature evaluation (localizer/eval/feature_eval.h) on a small hand-made world.
#include "localizer/eval/feature_eval.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/geodesy.h"
#include "common/json.h"

namespace rl::eval {
namespace {

const LatLon kOrigin{53.5, 10.0};

// A GeoJSON world in WGS84 from local (east, north) points.
std::string WorldText() {
  auto proj = std::move(Projection::LocalTransverseMercator(kOrigin).value());
  auto pos = [&](double e, double n) {
    const LatLon ll = *proj->Inverse({e, n});
    json::Value a = json::Value::MakeArray();
    a.push_back(ll.lon_deg);
    a.push_back(ll.lat_deg);
    return a;
  };
  auto feature = [&](const char* type, json::Value coords, json::Value props) {
    json::Value f = json::Value::MakeObject();
    f["type"] = "Feature";
    json::Value g = json::Value::MakeObject();
    g["type"] = type;
    g["coordinates"] = std::move(coords);
    f["geometry"] = g;
    f["properties"] = std::move(props);
    return f;
  };
  auto props = [](const char* id, const char* cls) {
    json::Value p = json::Value::MakeObject();
    p["id"] = id;
    p["class"] = cls;
    return p;
  };
  json::Value features = json::Value::MakeArray();
  features.push_back(feature("Point", pos(10.0, 5.0), props("pole1", "pole")));
  features.push_back(feature("Point", pos(20.0, -5.0), props("tree1", "tree")));
  features.push_back(feature("Point", pos(25.0, 5.0), props("hidden", "pole")));  // Behind the wall.
  json::Value wall = json::Value::MakeArray();
  wall.push_back(pos(10.0, 3.0));
  wall.push_back(pos(28.0, 3.0));
  features.push_back(feature("LineString", wall, props("wall1", "wall")));
  json::Value ring = json::Value::MakeArray(), outline = json::Value::MakeArray();
  for (auto [e, n] : {std::pair{4.0, -4.0}, {8.5, -4.0}, {8.5, -2.2}, {4.0, -2.2}, {4.0, -4.0}}) {
    outline.push_back(pos(e, n));
  }
  ring.push_back(outline);
  json::Value car = json::Value::MakeObject();
  car["id"] = "car1";
  car["object"] = "parked_car";
  features.push_back(feature("Polygon", ring, car));
  features.push_back(feature("LineString", wall, props("m1", "lane_marking")));
  json::Value doc = json::Value::MakeObject();
  doc["type"] = "FeatureCollection";
  doc["features"] = features;
  return json::Serialize(doc);
}

SensorInfo OmniRadar() {
  SensorInfo s;
  s.id = SensorId(1);
  s.type = SensorType::kRadar;
  s.fov_rad = 2.0 * M_PI;
  s.max_range_m = 100.0;
  return s;
}

TEST(FeatureEval, ParsesLandmarksEdgesAndObjects) {
  auto world = ParseTrueWorld(WorldText(), kOrigin);
  ASSERT_TRUE(world.ok()) << world.status().message();
  EXPECT_EQ(world->points.size(), 3u);
  ASSERT_EQ(world->lines.size(), 1u);
  EXPECT_NEAR(world->lines[0].segment_m.Length(), 18.0, 1e-6);
  ASSERT_EQ(world->objects.size(), 1u);
  EXPECT_EQ(world->objects[0].outline_m.size(), 4u);
  EXPECT_EQ(world->num_skipped, 1);  // The lane marking.
  EXPECT_FALSE(ParseTrueWorld("{\"type\": 1}", kOrigin).ok());
  EXPECT_FALSE(ParseTrueWorld("not json", kOrigin).ok());
}

TEST(FeatureEval, CountsMatchesParkedCarsAndVisibleLandmarks) {
  const TrueWorld world = *ParseTrueWorld(WorldText(), kOrigin);
  // The vehicle at (0, 0) heading east; features in the vehicle frame = map frame.
  std::vector<TruthSample> truth(2);
  truth[0].t = Timestamp(0.0);
  truth[1].t = Timestamp(10.0);
  std::vector<FeatureRecord> features;
  auto point = [&](double x, double y) {
    FeatureRecord r;
    r.t = Timestamp(1.0);
    r.kind = ObservationKind::kPoint;
    r.p0_in_vehicle = {x, y};
    features.push_back(r);
  };
  point(10.2, 5.1);   // Pole, 0.22 m off.
  point(6.0, -3.0);   // Parked car.
  point(0.0, 12.0);   // Nothing.
  FeatureRecord line;
  line.t = Timestamp(1.0);
  line.kind = ObservationKind::kLine;
  line.p0_in_vehicle = {22.5, 3.1};
  line.p1_in_vehicle = {27.0, 2.95};
  features.push_back(line);
  const FeatureEvalReport report = EvaluateFeatures(features, truth, world, {OmniRadar()}, FeatureEvalOptions{});
  EXPECT_EQ(report.num_windows, 1);
  EXPECT_EQ(report.points.num_features, 3);
  EXPECT_EQ(report.points.num_matched_features, 1);
  EXPECT_NEAR(report.points.position_errors_m[0], std::hypot(0.2, 0.1), 1e-3);
  EXPECT_EQ(report.points.num_on_objects, 1);
  EXPECT_EQ(report.num_features_on_parked_cars, 1);
  EXPECT_EQ(report.num_parked_cars_in_world, 1);
  // Recall: pole and tree visible; the pole behind the wall is not counted.
  EXPECT_EQ(report.points.num_landmark_visits, 2);
  EXPECT_EQ(report.points.num_landmark_visits_found, 1);
  EXPECT_EQ(report.lines.num_features, 1);
  EXPECT_EQ(report.lines.num_matched_features, 1);
  EXPECT_EQ(report.lines.num_landmark_visits, 1);
  EXPECT_EQ(report.lines.num_landmark_visits_found, 1);
  EXPECT_NEAR(report.points.precision(), 1.0 / 3.0, 1e-12);
  EXPECT_NE(report.ToText().find("parked cars: 1"), std::string::npos);
  EXPECT_TRUE(report.ToJson().Find("points") != nullptr);
}

TEST(FeatureEval, LineNeedsAngleAndDistance) {
  const TrueWorld world = *ParseTrueWorld(WorldText(), kOrigin);
  std::vector<TruthSample> truth(2);
  truth[1].t = Timestamp(10.0);
  FeatureRecord tilted;
  tilted.t = Timestamp(2.0);
  tilted.kind = ObservationKind::kLine;
  tilted.p0_in_vehicle = {22.5, 2.8};
  tilted.p1_in_vehicle = {27.5, 3.6};  // 9 degrees.
  FeatureRecord offset = tilted;
  offset.p0_in_vehicle = {22.5, 3.5};
  offset.p1_in_vehicle = {27.5, 3.5};  // 0.5 m off.
  const FeatureEvalReport report =
      EvaluateFeatures({tilted, offset}, truth, world, {OmniRadar()}, FeatureEvalOptions{});
  EXPECT_EQ(report.lines.num_features, 2);
  EXPECT_EQ(report.lines.num_matched_features, 0);
}

}  // namespace
}  // namespace rl::eval
