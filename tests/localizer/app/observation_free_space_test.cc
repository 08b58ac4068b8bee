// Negative evidence only where the sensor saw through the landmark's place
// (ObservationReportOptions::require_free_space): a pole with a wall observed behind it gives a
// miss; one with nothing observed behind it (the view blocked by something the map lacks) or
// with only the other sensor type's surfaces behind it gives none.

#include <gtest/gtest.h>

#include "localizer/app/run_observations.h"

namespace rl::app {
namespace {

LocalMapLandmark Pole(const std::string& id, double e, double n) {
  LocalMapLandmark l;
  l.id = id;
  l.landmark_class = LandmarkClass::kPole;
  l.points_m = {{e, n}};
  return l;
}

class FreeSpaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto p = Projection::LocalTransverseMercator({53.576, 9.9558});
    ASSERT_TRUE(p.ok());
    projection_ = std::move(*p);
    options_.vehicle_id = "car-1";
    options_.drive_id = "drive-1";
  }
  static std::vector<ViewSensor> Lidar() {
    ViewSensor s;
    s.lidar = true;
    s.max_range_m = 60.0;
    return {s};
  }
  // Drives east along y = 0 at 4 m/s for 10 s; every 0.1 s the given surfaces (frame m) are
  // observed by the lidar (lidar = true) or a radar.
  void Drive(ObservationReporter* r, const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& surfaces_m,
             bool lidar) {
    for (int i = 0; i <= 100; ++i) {
      const double t = i * 0.1;
      const SE2 T_map_vehicle(4.0 * t, 0.0, 0.0);
      std::vector<ObservationReporter::SurfaceInVehicle> in_vehicle;
      for (const auto& [a, b] : surfaces_m) {
        in_vehicle.push_back({T_map_vehicle.Inverse() * a, T_map_vehicle.Inverse() * b});
      }
      r->AddObservedSurfaces(t, T_map_vehicle, in_vehicle, lidar);
      r->AddPose(t, T_map_vehicle, Eigen::Matrix3d::Identity() * 0.01);
    }
  }
  std::vector<int64_t> NegativeIds(ObservationReporter* r) {
    std::vector<int64_t> ids;
    for (const auto& b : r->Collect(10.0, {}, 1, /*final=*/true)) {
      for (const auto& n : b.negative()) ids.push_back(n.landmark_id());
    }
    return ids;
  }
  std::unique_ptr<Projection> projection_;
  ObservationReportOptions options_;
};

TEST_F(FreeSpaceTest, MissCountsOnlyWhereAnObservedSurfaceLiesBehindTheLandmark) {
  ObservationReporter r(options_, *projection_, Lidar(), [](const std::string&) { return int64_t{1}; });
  // Pole 11 at y = 8 with a facade observed at y = 12 behind it; pole 12 at y = -8 with nothing
  // observed behind it (a parked car the map lacks hides it: the lidar saw only the car's near
  // side, at y = -3, in front of the pole).
  r.SetMap({Pole("11", 20.0, 8.0), Pole("12", 20.0, -8.0)});
  Drive(&r, {{{-20.0, 12.0}, {80.0, 12.0}}, {{10.0, -3.0}, {30.0, -3.0}}}, /*lidar=*/true);
  EXPECT_EQ(NegativeIds(&r), std::vector<int64_t>{11});
  EXPECT_GT(r.counts().views_without_free_space, 0);
}

TEST_F(FreeSpaceTest, AnObservedPointOnTheLineOfSightBeyondCounts) {
  ObservationReporter r(options_, *projection_, Lidar(), [](const std::string&) { return int64_t{1}; });
  // A tree at (20, 16) behind pole 11 (20, 8): in line only while the vehicle is near x = 20.
  r.SetMap({Pole("11", 20.0, 8.0)});
  Drive(&r, {{{20.0, 16.0}, {20.0, 16.0}}}, /*lidar=*/true);
  const auto ids = NegativeIds(&r);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(ids[0], 11);
}

TEST_F(FreeSpaceTest, RadarSurfacesDoNotProveTheLidarsView) {
  ObservationReporter r(options_, *projection_, Lidar(), [](const std::string&) { return int64_t{1}; });
  r.SetMap({Pole("11", 20.0, 8.0)});
  Drive(&r, {{{-20.0, 12.0}, {80.0, 12.0}}}, /*lidar=*/false);
  EXPECT_TRUE(NegativeIds(&r).empty());
}

TEST_F(FreeSpaceTest, WithoutTheRequirementEveryUnoccludedViewCounts) {
  options_.require_free_space = false;
  ObservationReporter r(options_, *projection_, Lidar(), [](const std::string&) { return int64_t{1}; });
  r.SetMap({Pole("11", 20.0, 8.0), Pole("12", 20.0, -8.0)});
  Drive(&r, {}, /*lidar=*/true);
  EXPECT_EQ(NegativeIds(&r).size(), 2u);
}

TEST_F(FreeSpaceTest, BadFreeSpaceOptionsAreRefused) {
  options_.free_space_window_s = 0.0;
  EXPECT_FALSE(options_.Validate().ok());
  options_.free_space_window_s = 1.0;
  options_.free_space_beyond_m = -1.0;
  EXPECT_FALSE(options_.Validate().ok());
}

}  // namespace
}  // namespace rl::app
