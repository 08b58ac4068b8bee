// The grid over landmark states (landmark_grid.h) against a brute-force scan.

#include "localizer/slam/landmark_grid.h"

#include <random>

#include <gtest/gtest.h>

#include "common/segment.h"

namespace rl::slam {
namespace {

TEST(LandmarkGrid, QueryFindsEveryStateWithinTheRadiusAsABruteForceScan) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-200.0, 200.0), len(-30.0, 30.0);
  LandmarkGrid grid(10.0);
  std::vector<Segment2> geometry;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d a(u(rng), u(rng));
    const Eigen::Vector2d b = i % 2 == 0 ? a : Eigen::Vector2d(a + Eigen::Vector2d(len(rng), len(rng)));
    geometry.push_back({a, b});
    grid.Set(i, a, b);
  }
  // Move a quarter of them, remove another quarter.
  for (int i = 0; i < 500; ++i) {
    geometry[i].a += Eigen::Vector2d(25.0, -13.0);
    geometry[i].b += Eigen::Vector2d(25.0, -13.0);
    grid.Set(i, geometry[i].a, geometry[i].b);
  }
  for (int i = 500; i < 1000; ++i) grid.Remove(i);
  EXPECT_EQ(grid.size(), 1500u);
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector2d p(u(rng), u(rng));
    const std::vector<LandmarkStateId> found = grid.Query(p, p, 20.0);
    ASSERT_TRUE(std::is_sorted(found.begin(), found.end()));
    for (int i = 0; i < 2000; ++i) {
      const bool present = i < 500 || i >= 1000;
      const bool near = geometry[i].DistanceTo(p) <= 20.0;
      const bool in = std::binary_search(found.begin(), found.end(), i);
      if (!present) {
        EXPECT_FALSE(in) << i;
      } else if (near) {
        EXPECT_TRUE(in) << "state " << i << " query " << q;
      }
    }
  }
  grid.Clear();
  EXPECT_TRUE(grid.Query(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 500.0).empty());
}

}  // namespace
}  // namespace rl::slam
