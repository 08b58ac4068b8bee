#include <gtest/gtest.h>

#include "localizer/slam/motion_integrator.h"

namespace rl::slam {
namespace {

TwistSample Wheel(double t, double v) {
  TwistSample s;
  s.t = Timestamp(t);
  s.source = MeasurementSource::kWheel;
  s.vx_mps = v;
  return s;
}
TwistSample Imu(double t, double w) {
  TwistSample s;
  s.t = Timestamp(t);
  s.source = MeasurementSource::kImu;
  s.yaw_rate_radps = w;
  return s;
}

TEST(MotionIntegrator, IntegratesAnArcExactly) {
  MotionIntegrator m;
  for (int i = 0; i <= 100; ++i) {
    m.Add(Wheel(i * 0.05, 5.0));
    m.Add(Imu(i * 0.05, 0.2));
  }
  const SE2 expected = SE2::FromTwist(5.0, 0.0, 0.2, 5.0);
  const SE2 got = m.Relative(Timestamp(0.0), Timestamp(5.0));
  EXPECT_NEAR(got.x(), expected.x(), 1e-9);
  EXPECT_NEAR(got.y(), expected.y(), 1e-9);
  EXPECT_NEAR(got.yaw(), expected.yaw(), 1e-12);
  // Interpolated inside the history.
  EXPECT_NEAR(m.Relative(Timestamp(0.0), Timestamp(2.5)).yaw(), 0.5, 1e-9);
}

TEST(MotionIntegrator, FusesSourcesByInverseVariance) {
  MotionIntegrator m;
  TwistSample radar;
  radar.t = Timestamp(0.0);
  radar.source = MeasurementSource::kRadar;
  radar.vx_mps = 10.0;
  radar.vy_mps = 0.0;
  radar.yaw_rate_radps = 0.0;
  radar.sigma_vx_mps = 0.1;
  TwistSample wheel = Wheel(0.0, 11.0);
  wheel.sigma_vx_mps = 0.1;
  m.Add(radar);
  m.Add(wheel);
  EXPECT_NEAR(m.Twist()[0], 10.5, 1e-12);
}

TEST(MotionIntegrator, CovarianceGrowsWithTimeNotWithSampleRate) {
  auto run = [](double rate_hz) {
    MotionIntegrator m;
    for (double t = 0.0; t <= 2.0 + 1e-9; t += 1.0 / rate_hz) m.Add(Wheel(t, 5.0));
    m.AdvanceTo(Timestamp(0.0));
    return m.CovarianceSinceMark();
  };
  // Mark() was never called: the covariance covers the whole 2 s at both rates.
  const Eigen::Matrix3d a = run(10.0), b = run(100.0);
  EXPECT_NEAR(a(0, 0), b(0, 0), 0.05 * a(0, 0));
  EXPECT_GT(a(0, 0), 0.0);
}

TEST(MotionIntegrator, WithoutAnySourceTheMotionIsUncertain) {
  MotionIntegrator m;
  m.AdvanceTo(Timestamp(0.0));
  m.AdvanceTo(Timestamp(1.0));
  EXPECT_FALSE(m.HasMotionSource());
  EXPECT_GT(m.CovarianceSinceMark()(0, 0), 1.0);
}

TEST(MotionIntegratorOptions, RejectsNonPositiveSigmas) {
  MotionIntegratorOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.imu_yaw_rate_sigma_radps = 0.0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace rl::slam
