#include "localizer/app/trajectory_drift.h"

#include <cmath>

#include <gtest/gtest.h>

#include "localizer/app/gnss_distance.h"

namespace rl::app {
namespace {

// A circle of radius 50 m driven at 10 m/s for 20 s (200 m), truth at 50 Hz.
std::vector<TruthSample> CircleTruth() {
  std::vector<TruthSample> truth;
  const double v = 10.0, w = 0.2;
  for (int i = 0; i <= 1000; ++i) {
    const double t = 5.0 + 0.02 * i;
    TruthSample s;
    s.t = Timestamp(t);
    s.T_map_vehicle = SE2(100.0, 200.0, 0.3) * SE2::FromTwist(v, 0.0, w, t - 5.0);
    truth.push_back(s);
  }
  return truth;
}

std::vector<OdometrySample> Odometry(double yaw_rate_bias_radps) {
  std::vector<OdometrySample> odo;
  for (int i = 0; i <= 400; ++i) odo.push_back({Timestamp(5.0 + 0.05 * i), 10.0, 0.0, 0.2 + yaw_rate_bias_radps, {}});
  return odo;
}

TEST(TrajectoryDrift, ExactOdometryHasNoDriftAtAnyStartFrame) {
  const auto truth = CircleTruth();
  // Dead reckoning in an arbitrary frame (the identity start of a mapping run), then aligned.
  const auto in_own_frame = DeadReckonPoses(Odometry(0.0), SE2(-7.0, 3.0, 2.0), Timestamp(5.0));
  const auto aligned = AlignAtStart(in_own_frame, truth);
  ASSERT_FALSE(aligned.empty());
  const TrajectoryDrift d = EvaluateDrift(truth, aligned);
  EXPECT_GT(d.count, 990);
  EXPECT_NEAR(d.length_m, 200.0, 0.1);
  // Only the linear interpolation between the 20 Hz poses on the 50 m circle: sag 0.6 mm.
  EXPECT_LT(d.end_error_m, 1e-6);
  EXPECT_LT(d.max_error_m, 1e-3);
  ASSERT_EQ(d.segments.size(), 4u);
  for (const SegmentDrift& s : d.segments) {
    EXPECT_GT(s.count, 0);
    EXPECT_LT(s.mean_translation_pct, 0.01);
  }
}

TEST(TrajectoryDrift, YawRateBiasGivesTheExpectedEndErrorAndRelativeError) {
  const auto truth = CircleTruth();
  const double bias = 0.01;  // rad/s: 0.2 rad over 20 s.
  const auto est = DeadReckonPoses(Odometry(bias), truth.front().T_map_vehicle, truth.front().t);
  const TrajectoryDrift d = EvaluateDrift(truth, est);
  // Closed form: the estimate is the circle of radius v / (w + bias) = 47.62 m.
  const SE2 end_est = truth.front().T_map_vehicle * SE2::FromTwist(10.0, 0.0, 0.2 + bias, 20.0);
  EXPECT_NEAR(d.end_error_m, (end_est.translation() - truth.back().T_map_vehicle.translation()).norm(), 1e-3);
  EXPECT_NEAR(d.end_yaw_error_deg, 0.2 * 180.0 / M_PI, 1e-3);
  EXPECT_NEAR(d.end_error_pct, 100.0 * d.end_error_m / d.length_m, 1e-9);
  // Over 10 m (1 s), the yaw error is bias * 1 s, i.e. 0.0573 deg per m; translation about
  // the arc's chord difference, ~L * bias * 1 s / 2 -> 0.5 %.
  const SegmentDrift& s10 = d.segments[0];
  EXPECT_NEAR(s10.mean_yaw_degpm, bias * 1.0 * 180.0 / M_PI / 10.0, 2e-3);
  EXPECT_NEAR(s10.mean_translation_pct, 0.5, 0.05);
  // A longer segment accumulates more: the relative error grows with the length.
  EXPECT_GT(d.segments[2].mean_translation_pct, s10.mean_translation_pct);
  EXPECT_EQ(d.segments[3].length_m, 100.0);
  EXPECT_GT(d.segments[3].count, 50);
}

TEST(TrajectoryDrift, NoOverlapGivesZeroCount) {
  const auto truth = CircleTruth();
  const std::vector<TimedPose> late = {{Timestamp(100.0), SE2()}, {Timestamp(101.0), SE2()}};
  EXPECT_TRUE(AlignAtStart(late, truth).empty());
  EXPECT_EQ(EvaluateDrift(truth, late).count, 0);
  EXPECT_EQ(EvaluateDrift(truth, {}).count, 0);
}

TEST(TrajectoryDrift, PathsSvgHasEveryPath) {
  const std::string svg = PathsSvg({{"a", "red", {{0, 0}, {10, 5}}, false}, {"b <fix>", "blue", {{1, 1}}, true}}, "t");
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_NE(svg.find("<circle"), std::string::npos);
  EXPECT_NE(svg.find("b &lt;fix&gt;"), std::string::npos);
}

TEST(GnssDistance, SingleFixSpikeIsCountedApart) {
  // Straight line at 5 m/s, fixes at 5 Hz with a 1 m offset; one fix 120 m off.
  std::vector<TimedPose> traj;
  for (int i = 0; i <= 200; ++i) traj.push_back({Timestamp(0.05 * i), SE2(0.25 * i, 0.0, 0.0)});
  std::vector<GnssFixInMap> fixes;
  for (int i = 0; i <= 50; ++i) fixes.push_back({Timestamp(0.2 * i), Eigen::Vector2d(1.0 * i, 1.0)});
  fixes[20].position_m += Eigen::Vector2d(-80.0, 90.0);
  const GnssDistance d = EvaluateGnssDistance(traj, fixes);
  EXPECT_EQ(d.all.count, 51);  // The first and last fix lie on the span's ends (inside).
  EXPECT_NEAR(d.all.max_m, std::hypot(80.0, 91.0), 1e-6);
  EXPECT_NEAR(d.all.max_at_s, 4.0, 1e-9);
  ASSERT_EQ(d.spikes.size(), 1u);
  EXPECT_NEAR(d.spikes[0].seconds, 4.0, 1e-9);
  EXPECT_EQ(d.without_spikes.count, 50);
  EXPECT_NEAR(d.without_spikes.max_m, 1.0, 1e-6);
  EXPECT_NEAR(d.without_spikes.median_m, 1.0, 1e-6);
}

TEST(GnssDistance, SteadyOffsetOfManyFixesIsNoSpike) {
  // A 15 m multipath episode over 10 fixes: each fix agrees with its neighbours, no spike.
  std::vector<GnssFixInMap> fixes;
  for (int i = 0; i <= 50; ++i) {
    fixes.push_back({Timestamp(0.2 * i), Eigen::Vector2d(1.0 * i, i >= 20 && i < 30 ? 15.0 : 0.0)});
  }
  int spikes = 0;
  for (size_t k = 0; k < fixes.size(); ++k) spikes += IsGnssSpike(fixes, k, {});
  EXPECT_EQ(spikes, 0);
  // With pose gaps over the drive only the fix at the last pose (10 s) is compared.
  std::vector<TimedPose> traj = {{Timestamp(0.0), SE2()}, {Timestamp(3.0), SE2(15, 0, 0)}, {Timestamp(10.0), SE2(50, 0, 0)}};
  const GnssDistance d = EvaluateGnssDistance(traj, fixes);
  EXPECT_EQ(d.all.count, 1);
  EXPECT_NEAR(d.all.max_at_s, 10.0, 1e-9);
}

}  // namespace
}  // namespace rl::app
