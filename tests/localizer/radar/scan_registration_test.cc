// The registration reference of Step 3b (radar/scan_registration.h): ICP of two point sets
// recovers their relative pose and refuses what it cannot, the drift regression recovers the
// yaw-rate error k v_x and the yaw-rate scale error s of an odometry from registered pairs with
// outliers, and the vehicle model gives the side velocity.

#include "localizer/radar/scan_registration.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace rl::radar {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A street: two building fronts 8 m either side with gaps, poles every 12 m, a few trees.
std::vector<Eigen::Vector2d> Street() {
  std::vector<Eigen::Vector2d> world;
  for (double x = -60.0; x <= 60.0; x += 0.7) {
    if (std::fmod(x + 60.0, 25.0) > 4.0) world.emplace_back(x, 8.0);
    if (std::fmod(x + 60.0, 31.0) > 6.0) world.emplace_back(x, -8.5);
  }
  for (double x = -54.0; x <= 60.0; x += 12.0) world.emplace_back(x, 6.0);
  world.emplace_back(5.0, -5.0);
  world.emplace_back(-17.0, -6.0);
  return world;
}

// The world points within 40 m of `pose` in its frame, with noise, and a few clutter points.
std::vector<Eigen::Vector2d> Observe(const std::vector<Eigen::Vector2d>& world, const SE2& pose, double noise_m,
                                     std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_m);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  std::vector<Eigen::Vector2d> out;
  const SE2 inv = pose.Inverse();
  for (const Eigen::Vector2d& p : world) {
    const Eigen::Vector2d q = inv * p;
    if (q.norm() > 40.0 || q.norm() < 2.0) continue;
    out.emplace_back(q.x() + n(rng), q.y() + n(rng));
  }
  for (int i = 0; i < 15; ++i) out.emplace_back(u(rng), u(rng));
  return out;
}

TEST(ScanRegistration, RecoversTheRelativePoseOfTwoWindows) {
  std::mt19937 rng(3);
  const auto world = Street();
  const SE2 pose_a(0.0, 0.0, 0.0), pose_b(7.0, 0.3, 2.0 * kDeg);
  const auto a = Observe(world, pose_a, 0.08, rng), b = Observe(world, pose_b, 0.08, rng);
  const SE2 truth = pose_a.Inverse() * pose_b;
  // The odometry's guess: 2.5 deg and 0.4 m off.
  const SE2 initial = truth * SE2(0.3, -0.25, -2.5 * kDeg);
  const PointRegistration r = RegisterPoints(a, b, initial, ScanRegistrationOptions{});
  ASSERT_TRUE(r.ok) << r.correspondences << " correspondences, rms " << r.rms_m;
  EXPECT_NEAR(WrapAngle(r.T_a_b.yaw() - truth.yaw()), 0.0, 0.1 * kDeg);
  EXPECT_NEAR((r.T_a_b.translation() - truth.translation()).norm(), 0.0, 0.05);
  EXPECT_GT(r.inlier_fraction, 0.7);
  EXPECT_LT(r.rms_m, 0.2);
}

TEST(ScanRegistration, RefusesTooFewPointsAndLargeCorrections) {
  std::mt19937 rng(4);
  const auto world = Street();
  const SE2 pose_b(6.0, 0.0, 0.0);
  const auto a = Observe(world, SE2(), 0.05, rng), b = Observe(world, pose_b, 0.05, rng);
  ScanRegistrationOptions options;
  const std::vector<Eigen::Vector2d> few(a.begin(), a.begin() + 10);
  EXPECT_FALSE(RegisterPoints(few, b, pose_b, options).ok);
  EXPECT_FALSE(RegisterPoints(a, {}, pose_b, options).ok);
  // A guess 0.4 m off across the street is corrected, beyond a correction limit of 0.1 m.
  const SE2 off = pose_b * SE2(0.0, 0.4, 0.0);
  EXPECT_TRUE(RegisterPoints(a, b, off, options).ok);
  options.max_correction_m = 0.1;
  const PointRegistration far = RegisterPoints(a, b, off, options);
  EXPECT_FALSE(far.ok);
  EXPECT_NEAR(far.T_a_b.y(), 0.0, 0.05);
  // Bad options are named.
  options.gates_m.clear();
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_TRUE(ScanRegistrationOptions{}.Validate().ok());
}

// Pairs of a drive with turns: the odometry's heading change is (1 + s) dpsi + k d of the true
// one, plus noise; a tenth of the pairs are wrong registrations.
std::vector<WindowPair> DriftPairs(double k, double s, bool turns, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.002);
  std::uniform_real_distribution<double> wild(-0.05, 0.05);
  std::vector<WindowPair> pairs;
  for (int i = 0; i < 200; ++i) {
    const double d = 2.0 + 0.07 * i;                        // 2-16 m.
    const double dpsi = turns ? 0.3 * std::sin(0.11 * i) : 0.0;  // up to 17 deg.
    WindowPair p;
    p.t_a = Timestamp(0.4 * i);
    p.t_b = Timestamp(0.4 * i + 0.8);
    const double odo_dpsi = (1.0 + s) * dpsi + k * d;
    p.T_a_b_odometry = SE2(d, 0.0, odo_dpsi);
    const double error = i % 10 == 3 ? wild(rng) : noise(rng);
    p.registration.T_a_b = SE2(d, 0.0, dpsi + error);
    p.registration.ok = i % 17 != 0;
    pairs.push_back(p);
  }
  return pairs;
}

TEST(ScanRegistration, DriftRegressionRecoversTheYawRateErrorAndScale) {
  std::mt19937 rng(7);
  const OdometryDriftEstimate e = EstimateOdometryDrift(DriftPairs(0.0035, 0.02, true, rng), OdometryDriftOptions{});
  ASSERT_TRUE(e.estimated);
  EXPECT_TRUE(e.scale_estimated);
  EXPECT_NEAR(e.yaw_rate_per_speed_rad_per_m, 0.0035, 1e-4);  // 3 % of k.
  EXPECT_NEAR(e.yaw_rate_scale_error, 0.02, 0.004);
  EXPECT_LT(e.sigma_k_rad_per_m, 1e-4);
  EXPECT_LT(e.pairs_used, e.pairs_registered);  // The wrong registrations are dropped.
  EXPECT_GT(e.pairs_used, 150);
  EXPECT_NEAR(e.yaw_scale_rad, 0.002, 0.001);

  // Corrected, the odometry's twist is the true one.
  const Eigen::Vector3d true_twist(0.1, 8.0, 0.0);
  const Eigen::Vector3d odometry((1.0 + 0.02) * 0.1 + 0.0035 * 8.0, 8.0, 0.0);
  OdometryDriftEstimate exact;
  exact.yaw_rate_per_speed_rad_per_m = 0.0035;
  exact.yaw_rate_scale_error = 0.02;
  exact.side_velocity_per_speed_rad = 0.01;
  const Eigen::Vector3d corrected = CorrectTwist(odometry + Eigen::Vector3d(0.0, 0.0, 0.08), exact);
  EXPECT_NEAR((corrected - true_twist).norm(), 0.0, 1e-12);
}

TEST(ScanRegistration, DriftRegressionWithoutTurnsOrPairs) {
  std::mt19937 rng(8);
  const OdometryDriftEstimate straight =
      EstimateOdometryDrift(DriftPairs(-0.002, 0.0, false, rng), OdometryDriftOptions{});
  ASSERT_TRUE(straight.estimated);
  EXPECT_FALSE(straight.scale_estimated);
  EXPECT_EQ(straight.yaw_rate_scale_error, 0.0);
  EXPECT_NEAR(straight.yaw_rate_per_speed_rad_per_m, -0.002, 1e-4);
  std::vector<WindowPair> few = DriftPairs(0.001, 0.0, true, rng);
  few.resize(15);
  EXPECT_FALSE(EstimateOdometryDrift(few, OdometryDriftOptions{}).estimated);
  EXPECT_FALSE(EstimateOdometryDrift({}, OdometryDriftOptions{}).estimated);
  OdometryDriftOptions bad;
  bad.max_travel_m = 1.0;
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(ScanRegistration, SideVelocityFromTheVehicleModel) {
  std::vector<OdometrySample> odometry;
  for (int i = 0; i < 400; ++i) {
    OdometrySample o;
    o.t = Timestamp(0.05 * i);
    o.vx_mps = i < 100 ? 1.0 : 10.0;                          // Slow cycles are left out.
    o.yaw_rate_radps = i >= 300 ? 0.2 : 0.001;                // So are turns.
    o.vy_mps = i >= 300 ? 0.5 : 0.006 * o.vx_mps;             // A common rotation of 0.006 rad.
    o.status = i == 150 ? OdometryStatus::kPredicted : OdometryStatus::kOk;
    if (i == 150) o.vy_mps = 3.0;
    odometry.push_back(o);
  }
  int used = 0;
  EXPECT_NEAR(EstimateSideVelocityRatio(odometry, SideVelocityOptions{}, &used), 0.006, 1e-12);
  EXPECT_EQ(used, 199);
  SideVelocityOptions strict;
  strict.min_samples = 500;
  EXPECT_EQ(EstimateSideVelocityRatio(odometry, strict, &used), 0.0);
}

}  // namespace
}  // namespace rl::radar
