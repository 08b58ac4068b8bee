#include "localizer/eval/odometry_eval.h"

#include <cmath>

#include <gtest/gtest.h>

namespace rl::eval {
namespace {

OdometrySample Odo(double t_s, double vx_mps, double yaw_rate_radps, OdometryStatus status) {
  OdometrySample s;
  s.t = Timestamp(t_s);
  s.vx_mps = vx_mps;
  s.vy_mps = 0.1 * vx_mps;
  s.yaw_rate_radps = yaw_rate_radps;
  s.status = status;
  return s;
}

TruthSample Truth(double t_s, double vx_mps, double yaw_rate_radps) {
  TruthSample s;
  s.t = Timestamp(t_s);
  s.vx_mps = vx_mps;
  s.vy_mps = 0.0;
  s.yaw_rate_radps = yaw_rate_radps;
  return s;
}

TEST(InterpolateOdometry, LinearBetweenAcceptedCycles) {
  const std::vector<OdometrySample> odo = {Odo(0.0, 10.0, 0.0, OdometryStatus::kOk),
                                           Odo(0.1, 12.0, 0.2, OdometryStatus::kOk)};
  const auto m = InterpolateOdometry(odo, Timestamp(0.025));
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR((*m)[0], 0.05, 1e-12);   // yaw rate (rad/s)
  EXPECT_NEAR((*m)[1], 10.5, 1e-12);   // v_x (m/s)
  EXPECT_NEAR((*m)[2], 1.05, 1e-12);   // v_y (m/s)
}

TEST(InterpolateOdometry, NothingOutsideTheSpanOrNextToAPredictedCycle) {
  const std::vector<OdometrySample> odo = {Odo(0.0, 10.0, 0.0, OdometryStatus::kOk),
                                           Odo(0.1, 10.0, 0.0, OdometryStatus::kOk),
                                           Odo(0.2, 10.0, 0.0, OdometryStatus::kPredicted),
                                           Odo(0.3, 10.0, 0.0, OdometryStatus::kOk)};
  EXPECT_FALSE(InterpolateOdometry(odo, Timestamp(-0.01)).has_value());
  EXPECT_FALSE(InterpolateOdometry(odo, Timestamp(0.31)).has_value());
  EXPECT_TRUE(InterpolateOdometry(odo, Timestamp(0.05)).has_value());
  EXPECT_FALSE(InterpolateOdometry(odo, Timestamp(0.15)).has_value());
  EXPECT_FALSE(InterpolateOdometry(odo, Timestamp(0.25)).has_value());
  EXPECT_FALSE(InterpolateOdometry({}, Timestamp(0.0)).has_value());
}

TEST(EvaluateOdometry, ConstantOffsetGivesItsMeanAndNoSpread) {
  std::vector<TruthSample> truth;
  for (int i = 0; i <= 100; ++i) truth.push_back(Truth(0.01 * i, 5.0 + 0.01 * i, 0.1));
  std::vector<OdometrySample> odo;
  for (int i = 1; i < 20; ++i) {
    const double t = 0.05 * i;
    odo.push_back(Odo(t, 5.0 + t + 0.02, 0.1 + 0.001, OdometryStatus::kOk));
  }
  odo.push_back(Odo(2.0, 0.0, 0.0, OdometryStatus::kOk));      // Outside the truth's span.
  odo.push_back(Odo(0.5, 0.0, 0.0, OdometryStatus::kFailed));  // Counted, not evaluated.
  const OdometryEvaluation e = EvaluateOdometry(odo, truth);
  EXPECT_EQ(e.cycles, 21);
  EXPECT_EQ(e.failed, 1);
  EXPECT_EQ(e.outside_truth, 1);
  EXPECT_EQ(e.vx_mps.count, 19);
  EXPECT_NEAR(e.vx_mps.mean, 0.02, 1e-9);
  EXPECT_NEAR(e.vx_mps.std, 0.0, 1e-9);
  EXPECT_NEAR(e.yaw_rate_degps.mean, 0.001 * 180.0 / M_PI, 1e-9);
}

}  // namespace
}  // namespace rl::eval
