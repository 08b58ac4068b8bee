#include <random>

#include <gtest/gtest.h>

#include "localizer/slam/rigid_alignment.h"

namespace rl::slam {
namespace {

TEST(AlignRigid2D, RecoversAKnownTransform) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 20);
  const SE2 T(4.0, -7.0, 2.5);
  std::vector<Eigen::Vector2d> from, to;
  for (int i = 0; i < 10; ++i) {
    from.emplace_back(u(rng), u(rng));
    to.push_back(T * from.back());
  }
  double rms = 1.0;
  const auto got = AlignRigid2D(from, to, std::vector<double>(10, 1.0), std::nullopt, &rms);
  ASSERT_TRUE(got.has_value());
  EXPECT_NEAR(got->x(), 4.0, 1e-9);
  EXPECT_NEAR(got->y(), -7.0, 1e-9);
  EXPECT_NEAR(got->yaw(), 2.5, 1e-9);
  EXPECT_LT(rms, 1e-9);
}

TEST(AlignRigid2D, DegenerateInputHasNoRotation) {
  EXPECT_FALSE(AlignRigid2D({{1, 1}, {1, 1}}, {{0, 0}, {2, 2}}, {1, 1}).has_value());
  // With a fixed yaw one pair is enough.
  const auto t = AlignRigid2D({{1, 1}}, {{3, 1}}, {1}, 0.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->x(), 2.0, 1e-12);
}

}  // namespace
}  // namespace rl::slam
