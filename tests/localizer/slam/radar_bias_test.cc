// The radar odometry's systematic errors as a graph state (GraphLocalizerOptions::
// radar_yaw_rate_bias_sigma_rad_per_m / radar_side_bias_sigma_rad, RelativePoseRadarBiasError).
// The stadium drive (tests/helpers/slam_scenes.h) with radar odometry alone, which reads the
// yaw rate k vx too high and the side velocity delta vx (what self-calibration of the mountings
// against the radar's own odometry leaves), localized against the map of poles and walls.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "localizer/slam/factors.h"
#include "localizer/slam/graph_localizer.h"
#include "localizer/slam/motion_integrator.h"
#include "localizer/slam/sliding_window_graph.h"
#include "tests/helpers/slam_scenes.h"

namespace rl::slam {
namespace {

constexpr double kK = 0.004;       // rad/m: 2.3 deg/s at 10 m/s (city drive 104's self-calibration).
constexpr double kDelta = 0.006;   // rad: 0.34 deg.

// The scene with radar odometry at 20 Hz from the truth, biased by k and delta, plus noise.
testing::SlamScene BiasedRadarScene() {
  testing::SlamSceneOptions so;
  so.seed = 3;
  so.duration_s = 50.0;
  so.speed_mps = 10.0;
  testing::SlamScene scene = testing::MakeStadiumScene(so);
  scene.twists.clear();
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  for (size_t i = 0; i < scene.truth.size(); i += 5) {  // Truth at 100 Hz.
    const TruthSample& ts = scene.truth[i];
    TwistSample r;
    r.t = ts.t;
    r.source = MeasurementSource::kRadar;
    r.vx_mps = *ts.vx_mps + 0.01 * n01(rng);
    r.vy_mps = kDelta * *ts.vx_mps + 0.02 * n01(rng);
    r.yaw_rate_radps = *ts.yaw_rate_radps + kK * *ts.vx_mps + 0.005 * n01(rng);
    r.sigma_vx_mps = 0.01;
    r.sigma_vy_mps = 0.02;
    r.sigma_yaw_rate_radps = 0.005;
    scene.twists.push_back(r);
  }
  return scene;
}

struct BiasRun {
  testing::SceneRunResult result;
  GraphLocalizerSummary summary;
};

BiasRun RunBiased(const testing::SlamScene& scene, const GraphLocalizerOptions& base) {
  GraphLocalizerOptions o = base;
  o.initial_pose = scene.truth.front().T_map_vehicle;
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  BiasRun run;
  run.result = testing::RunScene(scene, &loc, /*use_gnss=*/false, /*use_observations=*/true, /*use_twists=*/true);
  run.summary = loc.summary();
  return run;
}

TEST(RadarBias, StateEstimatesTheOdometryErrorsFromTheMap) {
  const testing::SlamScene scene = BiasedRadarScene();
  GraphLocalizerOptions with;
  with.radar_yaw_rate_bias_sigma_rad_per_m = 0.01;
  with.radar_side_bias_sigma_rad = 1.0 * M_PI / 180.0;
  ASSERT_TRUE(with.Validate().ok());
  const BiasRun b = RunBiased(scene, with);
  ASSERT_TRUE(b.summary.radar_yaw_rate_bias_rad_per_m.has_value());
  ASSERT_TRUE(b.summary.radar_side_bias_rad.has_value());
  EXPECT_NEAR(*b.summary.radar_yaw_rate_bias_rad_per_m, kK, 0.2 * kK);      // 0.00400 measured.
  EXPECT_NEAR(*b.summary.radar_side_bias_rad, kDelta, 0.3 * kDelta);  // 0.00578 measured.
  EXPECT_LT(b.result.median_error_m, 0.05);  // 0.018 m measured (max 0.07).

  // Without the state the same drive is localized worse: the odometry factors pull the heading
  // by k vx between the landmark fixes.
  const BiasRun a = RunBiased(scene, GraphLocalizerOptions{});
  EXPECT_FALSE(a.summary.radar_yaw_rate_bias_rad_per_m.has_value());
  EXPECT_GT(a.result.median_error_m, 3.0 * b.result.median_error_m);  // 0.132 m measured (max 1.75).
}

TEST(RadarBias, StateStaysNearZeroWithoutBias) {
  testing::SlamSceneOptions so;
  so.seed = 3;
  so.duration_s = 30.0;
  testing::SlamScene scene = testing::MakeStadiumScene(so);  // Wheel and IMU only: no radar share.
  GraphLocalizerOptions with;
  with.radar_yaw_rate_bias_sigma_rad_per_m = 0.01;
  with.radar_side_bias_sigma_rad = 1.0 * M_PI / 180.0;
  const BiasRun b = RunBiased(scene, with);
  const BiasRun a = RunBiased(scene, GraphLocalizerOptions{});
  ASSERT_TRUE(b.summary.radar_yaw_rate_bias_rad_per_m.has_value());
  EXPECT_EQ(*b.summary.radar_yaw_rate_bias_rad_per_m, 0.0);  // No factor carries it: the prior's zero.
  EXPECT_EQ(*b.summary.radar_side_bias_rad, 0.0);
  EXPECT_NEAR(b.result.median_error_m, a.result.median_error_m, 1e-9);
}

TEST(RadarBias, OptionsAreValidated) {
  GraphLocalizerOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.radar_yaw_rate_bias_sigma_rad_per_m = 0.01;  // Without delta's sigma.
  EXPECT_FALSE(o.Validate().ok());
  o.radar_side_bias_sigma_rad = 0.01;
  EXPECT_TRUE(o.Validate().ok());
  o.radar_yaw_rate_bias_sigma_rad_per_m = std::nan("");
  EXPECT_FALSE(o.Validate().ok());
  o.radar_yaw_rate_bias_sigma_rad_per_m = 0.5;
  EXPECT_FALSE(o.Validate().ok());
}

// The radar's share of each fused component: 1 alone, 1/(1 + (sigma_r/sigma_i)^2) beside an IMU.
TEST(RadarBias, MotionIntegratorLeversFollowTheRadarShare) {
  MotionIntegrator m;
  TwistSample r;
  r.source = MeasurementSource::kRadar;
  r.vx_mps = 10.0;
  r.vy_mps = 0.0;
  r.yaw_rate_radps = 0.0;
  r.sigma_vx_mps = 0.05;
  r.sigma_vy_mps = 0.05;
  r.sigma_yaw_rate_radps = 0.01;
  for (int i = 0; i <= 10; ++i) {
    r.t = Timestamp(0.1 * i);
    m.Add(r);
    if (i == 0) m.Mark();
  }
  EXPECT_NEAR(m.RadarYawLeverSinceMark(), 10.0, 1e-9);  // 10 m/s for 1 s.
  EXPECT_NEAR(m.RadarSideLeverSinceMark(), 10.0, 1e-9);
  TwistSample imu;
  imu.source = MeasurementSource::kImu;
  imu.yaw_rate_radps = 0.0;
  imu.sigma_yaw_rate_radps = 0.005;
  m.Mark();
  for (int i = 11; i <= 20; ++i) {
    r.t = imu.t = Timestamp(0.1 * i);
    m.Add(imu);
    m.Add(r);
  }
  // Radar weight 1/0.01^2 beside 1/0.005^2: a fifth of the yaw rate, after the first 0.1 s
  // (integrated with the twist held from before the IMU's first sample: radar alone).
  EXPECT_NEAR(m.RadarYawLeverSinceMark(), 1.0 + 9 * 0.1 * 10.0 * 0.2, 1e-9);
  EXPECT_NEAR(m.RadarSideLeverSinceMark(), 10.0, 1e-9);
  m.Mark();
  EXPECT_EQ(m.RadarYawLeverSinceMark(), 0.0);
}

// The factor against numeric differentiation, and its bias terms against the biased motion.
TEST(RadarBias, FactorMatchesNumericDerivativesAndRemovesTheBias) {
  const SE2 T_ij = SE2::FromTwist(10.0, kDelta * 10.0, 0.1 + kK * 10.0, 0.5);
  const Eigen::Matrix3d sqrt_info = Eigen::Vector3d(10.0, 20.0, 100.0).asDiagonal();
  const double yaw_lever = 5.0, side_lever = 5.0;
  RelativePoseRadarBiasError f(T_ij, sqrt_info, yaw_lever, side_lever);
  double pi[3] = {1.0, 2.0, 0.3};
  const SE2 T_true = SE2::FromTwist(10.0, 0.0, 0.1, 0.5);
  const SE2 Tj = SE2(pi[0], pi[1], pi[2]) * T_true;
  double pj[3] = {Tj.x(), Tj.y(), Tj.yaw()};
  double bias[2] = {kK, kDelta};
  double r[3];
  ASSERT_TRUE(f(pi, pj, bias, r));
  // The true motion explains the biased measurement once the bias is removed (to second order).
  EXPECT_LT(std::abs(r[0]), 10.0 * 0.002);
  EXPECT_LT(std::abs(r[1]), 20.0 * 0.002);
  EXPECT_LT(std::abs(r[2]), 100.0 * 1e-4);
  double zero[2] = {0.0, 0.0};
  double r0[3];
  ASSERT_TRUE(f(pi, pj, zero, r0));
  EXPECT_GT(std::abs(r0[2]), 100.0 * 0.9 * kK * yaw_lever);  // Without it: the whole k L.

  std::unique_ptr<ceres::CostFunction> autodiff(RelativePoseRadarBiasError::Create(T_ij, sqrt_info, yaw_lever, side_lever));
  std::unique_ptr<ceres::CostFunction> numeric(
      new ceres::NumericDiffCostFunction<RelativePoseRadarBiasError, ceres::CENTRAL, 3, 3, 3, 2>(
          new RelativePoseRadarBiasError(T_ij, sqrt_info, yaw_lever, side_lever)));
  const double* params[3] = {pi, pj, bias};
  double ja[3][9], jn[3][9];
  double* jac_a[3] = {ja[0], ja[1], ja[2]};
  double* jac_n[3] = {jn[0], jn[1], jn[2]};
  double ra[3], rn[3];
  ASSERT_TRUE(autodiff->Evaluate(params, ra, jac_a));
  ASSERT_TRUE(numeric->Evaluate(params, rn, jac_n));
  for (int b = 0; b < 3; ++b) {
    const int n = b < 2 ? 9 : 6;
    for (int k = 0; k < n; ++k) EXPECT_NEAR(ja[b][k], jn[b][k], 1e-6) << "block " << b << " entry " << k;
  }
}

}  // namespace
}  // namespace rl::slam
