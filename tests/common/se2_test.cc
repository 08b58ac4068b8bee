#include "common/se2.h"

#include <gtest/gtest.h>

#include "common/segment.h"

namespace rl {
namespace {

TEST(SE2, ComposeWithInverseIsIdentity) {
  const SE2 t_a_b(3.0, -2.0, 0.7);
  const SE2 id = t_a_b * t_a_b.Inverse();
  EXPECT_NEAR(id.x(), 0.0, 1e-12);
  EXPECT_NEAR(id.y(), 0.0, 1e-12);
  EXPECT_NEAR(id.yaw(), 0.0, 1e-12);
}

TEST(SE2, MapsPointsFromChildIntoParentFrame) {
  const SE2 t_map_vehicle(10.0, 5.0, M_PI / 2.0);
  const Eigen::Vector2d p_map = t_map_vehicle * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p_map.x(), 10.0, 1e-12);
  EXPECT_NEAR(p_map.y(), 6.0, 1e-12);
}

TEST(SE2, TwistIntegratesAQuarterCircle) {
  // v = 1 m/s, omega = pi/2 rad/s for 1 s: a quarter circle of radius 2/pi.
  const SE2 d = SE2::FromTwist(1.0, 0.0, M_PI / 2.0, 1.0);
  const double r = 2.0 / M_PI;
  EXPECT_NEAR(d.x(), r, 1e-12);
  EXPECT_NEAR(d.y(), r, 1e-12);
  EXPECT_NEAR(d.yaw(), M_PI / 2.0, 1e-12);
}

TEST(SE2, TwistWithZeroYawRateIsStraight) {
  const SE2 d = SE2::FromTwist(2.0, 0.5, 0.0, 0.5);
  EXPECT_NEAR(d.x(), 1.0, 1e-12);
  EXPECT_NEAR(d.y(), 0.25, 1e-12);
}

TEST(SE2, WrapAngleStaysInHalfOpenRange) {
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = WrapAngle(a);
    EXPECT_GE(w, -M_PI);
    EXPECT_LT(w, M_PI);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
}

TEST(SE2, InterpolationTakesTheShortArc) {
  const SE2 a(0, 0, M_PI - 0.1), b(2, 0, -M_PI + 0.1);
  const SE2 mid = Interpolate(a, b, 0.5);
  EXPECT_NEAR(mid.x(), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(mid.yaw()), M_PI, 1e-9);
}

TEST(Segment2, DistancesAndAngles) {
  Segment2 s{{0, 0}, {4, 0}};
  EXPECT_NEAR(s.DistanceTo({2, 3}), 3.0, 1e-12);
  EXPECT_NEAR(s.DistanceTo({6, 0}), 2.0, 1e-12);
  EXPECT_NEAR(s.SignedLineDistance({1, -2}), -2.0, 1e-12);
  Segment2 reversed{{4, 0}, {0, 0}};
  EXPECT_NEAR(UndirectedAngleDifference(s.UndirectedAngle(), reversed.UndirectedAngle()), 0.0,
              1e-12);
  EXPECT_NEAR(UndirectedAngleDifference(0.05, M_PI - 0.05), 0.1, 1e-12);
}

}  // namespace
}  // namespace rl
