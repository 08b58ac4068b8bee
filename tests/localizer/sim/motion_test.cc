// Route, ego motion, map errors, GNSS and the ray-casting index of the simulator.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "localizer/sim/other_sensors.h"
#include "localizer/sim/prior_map.h"
#include "localizer/sim/route.h"
#include "localizer/sim/spatial_index.h"
#include "localizer/sim/trajectory.h"
#include "tests/helpers/sim_scenes.h"

namespace rl::sim {
namespace {

// A square block of 200 m with its four streets, so that the route must turn 90 degrees.
World Block() {
  World w;
  w.name = "block";
  const std::vector<Eigen::Vector2d> c = {{0, 0}, {200, 0}, {200, 200}, {0, 200}};
  for (int k = 0; k < 4; ++k) {
    w.roads.push_back({"r" + std::to_string(k), "residential", {c[k], c[(k + 1) % 4]}, 10.0, 8.3, true, false});
  }
  return w;
}

TEST(SegmentGrid, RayFindsTheNearestSegment) {
  SegmentGrid grid(4.0);
  grid.Add({10, -5}, {10, 5}, 1);
  grid.Add({20, -5}, {20, 5}, 2);
  grid.Build();
  SegmentGrid::Hit hit;
  ASSERT_TRUE(grid.Cast({0, 0}, {1, 0}, 100.0, &hit));
  EXPECT_EQ(hit.tag, 1);
  EXPECT_NEAR(hit.distance_m, 10.0, 1e-9);
  ASSERT_TRUE(grid.Cast({0, 0}, {1, 0}, 100.0, &hit, /*ignore_tag=*/1));
  EXPECT_EQ(hit.tag, 2);
  EXPECT_FALSE(grid.Cast({0, 0}, {1, 0}, 9.0, &hit));
  EXPECT_FALSE(grid.Cast({0, 0}, {-1, 0}, 100.0, &hit));
  EXPECT_FALSE(grid.Cast({0, 8}, {1, 0}, 100.0, &hit));
}

TEST(Route, RandomWalkIsLongEnoughAndNeverTurnsBack) {
  const World w = Block();
  RouteOptions options;
  options.min_length_m = 2000.0;
  auto route = PlanRoute(w, options);
  ASSERT_TRUE(route.ok()) << route.status().ToString();
  double length = 0.0;
  for (size_t i = 1; i < route->size(); ++i) length += ((*route)[i].position_m - (*route)[i - 1].position_m).norm();
  EXPECT_GE(length, 2000.0);
  for (size_t i = 2; i < route->size(); ++i) {
    EXPECT_GT(((*route)[i].position_m - (*route)[i - 2].position_m).norm(), 1.0) << "U-turn at " << i;
  }
}

TEST(Route, RoadsWithoutACycleAreRejected) {
  World w;
  w.name = "dead_end";
  w.roads.push_back({"r", "residential", {{0, 0}, {100, 0}}, 8.0, 8.3, true, false});
  auto route = PlanRoute(w, RouteOptions{});
  ASSERT_FALSE(route.ok());
  EXPECT_NE(route.status().message().find("no cycle"), std::string::npos);
}

// A 600 m square grid of streets every 200 m (3 x 3 blocks).
World Grid() {
  World w;
  w.name = "grid";
  int k = 0;
  for (int i = 0; i <= 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double a = 200.0 * i, b = 200.0 * j, c = 200.0 * (j + 1);
      w.roads.push_back({"x" + std::to_string(k), "residential", {{a, b}, {a, c}}, 10.0, 8.3, true, false});
      w.roads.push_back({"y" + std::to_string(k++), "residential", {{b, a}, {c, a}}, 10.0, 8.3, true, false});
    }
  }
  return w;
}

double MaxDistanceFrom(const std::vector<RoutePoint>& route, const Eigen::Vector2d& c) {
  double d = 0.0;
  for (const RoutePoint& p : route) d = std::max(d, (p.position_m - c).norm());
  return d;
}

TEST(Route, AreaKeepsTheWalkInsideItsDisc) {
  const World w = Grid();
  // Around the middle (the default centre) only the central block's four streets lie within
  // 150 m: every seed drives around that block; without the area the walks leave it.
  int left_without_area = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    RouteOptions o;
    o.min_length_m = 3000.0;
    o.seed = seed;
    auto free_route = PlanRoute(w, o);
    ASSERT_TRUE(free_route.ok()) << free_route.status().ToString();
    if (MaxDistanceFrom(*free_route, {300.0, 300.0}) > 150.0) ++left_without_area;
    o.area_radius_m = 150.0;
    auto route = PlanRoute(w, o);
    ASSERT_TRUE(route.ok()) << route.status().ToString();
    EXPECT_LE(MaxDistanceFrom(*route, {300.0, 300.0}), 150.0) << "seed " << seed;
    double length = 0.0;
    for (size_t i = 1; i < route->size(); ++i) length += ((*route)[i].position_m - (*route)[i - 1].position_m).norm();
    EXPECT_GE(length, 3000.0);
  }
  EXPECT_GE(left_without_area, 4);
  // An explicit centre: the corner block at (100, 100).
  RouteOptions o;
  o.min_length_m = 2000.0;
  o.area_radius_m = 150.0;
  o.area_center_m = Eigen::Vector2d(100.0, 100.0);
  auto corner = PlanRoute(w, o);
  ASSERT_TRUE(corner.ok()) << corner.status().ToString();
  EXPECT_LE(MaxDistanceFrom(*corner, {100.0, 100.0}), 150.0);
}

TEST(Route, AreaWithoutACycleOrWithABadRadiusIsRejected) {
  const World w = Grid();
  RouteOptions o;
  o.area_radius_m = 120.0;  // No whole block inside: nothing to drive round.
  auto route = PlanRoute(w, o);
  ASSERT_FALSE(route.ok());
  EXPECT_NE(route.status().message().find("within 120 m"), std::string::npos) << route.status().message();
  o.area_radius_m = -1.0;
  route = PlanRoute(w, o);
  ASSERT_FALSE(route.ok());
  EXPECT_NE(route.status().message().find("radius"), std::string::npos);
  o.area_radius_m = 150.0;
  o.area_center_m = Eigen::Vector2d(std::nan(""), 0.0);
  EXPECT_FALSE(PlanRoute(w, o).ok());
}

TEST(Trajectory, TruthIsKinematicallyConsistentAndWithinLimits) {
  const World w = Block();
  RouteOptions ro;
  ro.min_length_m = 1500.0;
  auto route = PlanRoute(w, ro);
  ASSERT_TRUE(route.ok());
  MotionOptions mo;
  auto traj = PlanTrajectory(*route, 150.0, mo, 3);
  ASSERT_TRUE(traj.ok()) << traj.status().ToString();
  const auto& s = traj->samples();
  ASSERT_EQ(s.size(), 15001u);
  EXPECT_EQ(s.front().speed_mps, 0.0);
  // Dead reckoning of (vx, vy, yaw rate) reproduces the poses.
  SE2 pose = s.front().T_map_vehicle;
  double max_lat = 0.0, max_speed = 0.0, max_vy = 0.0;
  for (size_t k = 0; k + 1 < s.size(); ++k) {
    pose = pose * SE2::FromTwist(s[k].vx_mps, s[k].vy_mps, s[k].yaw_rate_radps, 0.01);
    max_lat = std::max(max_lat, std::abs(s[k].ay_mps2));
    max_speed = std::max(max_speed, s[k].speed_mps);
    max_vy = std::max(max_vy, std::abs(s[k].vy_mps));
    if (k > 0) {
      EXPECT_LE(std::abs(s[k + 1].speed_mps - s[k].speed_mps), 0.01 * mo.decel_mps2 + 1e-6);
    }
  }
  const double driven = s.back().s_m;
  EXPECT_GT(driven, 300.0);
  EXPECT_LT((pose.translation() - s.back().T_map_vehicle.translation()).norm(), 0.005 * driven);
  EXPECT_LE(max_speed, 8.3 + 1e-6);
  EXPECT_LE(max_lat, mo.lateral_accel_mps2 * 1.2);
  EXPECT_GT(max_vy, 0.01);   // A little side slip in the corners...
  EXPECT_LT(max_vy, 0.3);    // ...and only a little.
}

TEST(PriorMap, ErrorRatesAndNoiseAreAsConfigured) {
  World w;
  for (int i = 0; i < 20000; ++i) {
    w.points.push_back({"p" + std::to_string(i), LandmarkClass::kPole, {i * 1.0, 0.0}, 0.1});
  }
  const World original = w;
  MapErrorOptions o;
  const PriorMapResult r = ApplyMapErrors(&w, o, 9);
  const double n = 20000.0;
  EXPECT_NEAR(r.gone.size() / n, o.gone_rate, 0.005);
  EXPECT_NEAR(1.0 - r.map.size() / n, o.missing_rate, 0.005);
  int moved = 0, missing = 0;
  for (const auto& st : r.status) {
    moved += st.moved ? 1 : 0;
    missing += st.in_map ? 0 : 1;
  }
  EXPECT_NEAR(moved / n, o.moved_rate, 0.005);
  EXPECT_NEAR(missing / n, o.missing_rate, 0.005);
  EXPECT_EQ(w.points.size() + r.gone.size(), original.points.size());
  // Noise of the map positions against the true ones (unmoved landmarks).
  double sum2 = 0.0;
  int count = 0;
  for (const auto& m : r.map) {
    const int i = std::stoi(m.id.substr(1));
    const Eigen::Vector2d d = m.points_m[0] - original.points[i].position_m;
    if (d.norm() > 0.9) continue;  // Moved ones.
    sum2 += d.squaredNorm();
    ++count;
    EXPECT_DOUBLE_EQ(m.sigma_m, o.sigma_m);
  }
  EXPECT_NEAR(std::sqrt(sum2 / (2.0 * count)), o.sigma_m, 0.01);
}

TEST(Gnss, MultipathJumpsExceedTheClaimedSigma) {
  const World w = Block();
  RouteOptions ro;
  ro.min_length_m = 3000.0;
  auto route = PlanRoute(w, ro);
  ASSERT_TRUE(route.ok());
  auto traj = PlanTrajectory(*route, 600.0, MotionOptions{}, 1);
  ASSERT_TRUE(traj.ok());
  SensorInfo antenna;
  GnssOptions o;
  o.multipath_per_min = 2.0;
  const auto fixes = SimulateGnss(*traj, 600.0, antenna, o, 4);
  ASSERT_EQ(fixes.size(), 3001u);
  int beyond = 0;
  for (const auto& f : fixes) {
    const double err = (f.position_m - traj->At(f.t_s).T_map_vehicle.translation()).norm();
    beyond += err > 3.0 * f.sigma_h_m ? 1 : 0;
    EXPECT_LT(f.sigma_h_m, 1.6);
  }
  EXPECT_GT(beyond, 50);  // Fixes whose error is far beyond what the receiver claims.
}

}  // namespace
}  // namespace rl::sim
