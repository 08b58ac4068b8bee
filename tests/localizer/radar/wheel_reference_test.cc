// The wheel-speed and gyro reference of Step 3b (radar/wheel_reference.h): gyro bias at
// standstill, interpolation, holes, the lateral-acceleration limit, bad input; and why it is
// needed: on straight driving the radar odometry as its own reference keeps the yaw-rate error
// k vx of wrong mountings (localizer/radar/calibration.h), the wheel and gyro do not.

#include "localizer/radar/wheel_reference.h"

#include <cmath>
#include <limits>
#include <optional>

#include <gtest/gtest.h>

#include "localizer/radar/calibration.h"
#include "tests/helpers/radar_scene.h"

namespace rl::radar {
namespace {

constexpr double kDeg = M_PI / 180.0;

// 2 s standing, then 8 s at 10 m/s turning at 0.02 rad/s; gyro bias 0.004 rad/s.
void MakeLogs(std::vector<WheelSample>* wheel, std::vector<ImuSample>* imu) {
  for (int i = 0; i <= 500; ++i) {  // 50 Hz.
    const double t = 0.02 * i;
    wheel->push_back({Timestamp(t), t < 2.0 ? 0.0 : 10.0, std::nullopt});
  }
  for (int i = 0; i <= 1000; ++i) {  // 100 Hz.
    const double t = 0.01 * i;
    imu->push_back({Timestamp(t), (t < 2.0 ? 0.0 : 0.02) + 0.004, std::nullopt, std::nullopt});
  }
}

TEST(WheelReference, RemovesTheGyroBiasAtStandstillAndInterpolates) {
  std::vector<WheelSample> wheel;
  std::vector<ImuSample> imu;
  MakeLogs(&wheel, &imu);
  auto ref = WheelReference::Make(wheel, imu);
  ASSERT_TRUE(ref.ok()) << ref.status().ToString();
  EXPECT_TRUE(ref->yaw_rate_from_gyro());
  EXPECT_TRUE(ref->bias_removed());
  EXPECT_NEAR(ref->gyro_bias_radps(), 0.004, 1e-12);
  EXPECT_GT(ref->standstill_samples(), 150);
  const auto m = ref->At(Timestamp(5.005));
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR((*m)[0], 0.02, 1e-12);
  EXPECT_NEAR((*m)[1], 10.0, 1e-12);
  EXPECT_EQ((*m)[2], 0.0);
  EXPECT_FALSE(ref->At(Timestamp(-0.1)).has_value());
  EXPECT_FALSE(ref->At(Timestamp(10.5)).has_value());
  EXPECT_FALSE(ref->At(Timestamp(std::numeric_limits<double>::quiet_NaN())).has_value());
}

TEST(WheelReference, LeavesOutStrongLateralAccelerationAndHoles) {
  std::vector<WheelSample> wheel;
  std::vector<ImuSample> imu;
  MakeLogs(&wheel, &imu);
  for (ImuSample& m : imu) {
    if (m.t.seconds > 6.0 && m.t.seconds < 7.0) m.yaw_rate_radps = 0.2 + 0.004;  // 2 m/s^2.
  }
  imu.erase(std::remove_if(imu.begin(), imu.end(), [](const ImuSample& m) { return m.t.seconds > 8.0 && m.t.seconds < 8.5; }),
            imu.end());
  auto ref = WheelReference::Make(wheel, imu);
  ASSERT_TRUE(ref.ok());
  EXPECT_FALSE(ref->At(Timestamp(6.5)).has_value());  // Side slip: no reference.
  EXPECT_FALSE(ref->At(Timestamp(8.25)).has_value());  // 0.5 s without gyro samples.
  EXPECT_TRUE(ref->At(Timestamp(7.5)).has_value());
  WheelReferenceOptions loose;
  loose.max_lateral_acceleration_mps2 = 3.0;
  EXPECT_TRUE(WheelReference::Make(wheel, imu, loose)->At(Timestamp(6.5)).has_value());
}

TEST(WheelReference, FallsBackToTheWheelYawRateAndNamesWhatIsMissing) {
  std::vector<WheelSample> wheel;
  std::vector<ImuSample> imu;
  MakeLogs(&wheel, &imu);
  EXPECT_FALSE(WheelReference::Make({}, imu).ok());
  auto no_yaw = WheelReference::Make(wheel, {});
  ASSERT_FALSE(no_yaw.ok());
  EXPECT_NE(no_yaw.status().message().find("yaw rate"), std::string::npos);
  for (WheelSample& w : wheel) w.yaw_rate_radps = 0.01;
  wheel[10].speed_mps = std::numeric_limits<double>::quiet_NaN();  // Skipped.
  auto from_wheel = WheelReference::Make(wheel, {});
  ASSERT_TRUE(from_wheel.ok());
  EXPECT_FALSE(from_wheel->yaw_rate_from_gyro());
  EXPECT_NEAR((*from_wheel->At(Timestamp(5.0)))[0], 0.01, 1e-12);
  // Too little standstill: the bias is kept and reported.
  std::vector<WheelSample> moving = wheel;
  for (WheelSample& w : moving) w.speed_mps = 5.0;
  auto biased = WheelReference::Make(moving, imu);
  ASSERT_TRUE(biased.ok());
  EXPECT_FALSE(biased->bias_removed());
  EXPECT_EQ(biased->gyro_bias_radps(), 0.0);
  WheelReferenceOptions bad;
  bad.max_gap_s = 0.0;
  EXPECT_FALSE(WheelReference::Make(wheel, imu, bad).ok());
}

TEST(WheelReference, RenormalisesTheCommonDopplerScaleByTheMedian) {
  std::vector<RadarSensor> nominal(4);
  Calibration cal;
  const double alpha[4] = {1.012, 1.012, 1.012, 0.90};  // Wheel reads 1.2 % high; one side radar traded.
  for (int j = 0; j < 4; ++j) {
    nominal[j].id = SensorId(j + 1);
    SensorCalibration c;
    c.sensor = nominal[j];
    c.sensor.alpha_doppler = alpha[j];
    cal.sensors.push_back(c);
  }
  RenormaliseDopplerScale(nominal, &cal);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(cal.sensors[j].sensor.alpha_doppler, 1.0, 1e-12);
  EXPECT_NEAR(cal.sensors[3].sensor.alpha_doppler, 0.90 / 1.012, 1e-12);
}

// Straight driving (omega = 0, accelerating): the mountings' yaw-rate error k vx cannot be seen
// against the radar's own odometry, and is against the wheel and gyro.
TEST(WheelReference, CalibrationAgainstItSeesWhatSelfCalibrationCannot) {
  const auto nominal = testing::StandardCarRadars(6);
  // True mountings: nominal turned by k x_j with Doppler scales 1 - k y_j, the direction that
  // straight driving does not show, plus a common rotation.
  constexpr double kK = 0.004;  // rad/m
  std::vector<RadarSensor> truth = nominal;
  for (RadarSensor& s : truth) {
    s.yaw_rad += kK * s.x_m + 0.3 * kDeg;
    s.alpha_doppler = 1.0 - kK * s.y_m;
  }
  testing::SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.0, 6.0, 0.0);
  motion.rate = Eigen::Vector3d(0.0, 1.0, 0.0);
  testing::RadarSceneOptions scene;
  scene.seed = 5;
  const testing::SyntheticDrive drive = testing::MakeSyntheticDrive(nominal, truth, motion, scene, 0.0, 4.0);
  const auto cycles = testing::RunOdometry(drive, RadarOdometryOptions{}, nominal);
  ASSERT_GT(cycles.size(), 50u);
  // The odometry of the nominal mountings turns: omega = k vx (and vy from the rotation).
  double k_seen = 0.0;
  for (const auto& c : cycles) k_seen += (c.motion[0] - c.truth[0]) / c.truth[1];
  k_seen /= cycles.size();
  EXPECT_NEAR(k_seen, -kK, 0.3 * kK);

  // Observations of the static detections, with the motion of each reference.
  auto observe = [&](const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference) {
    std::vector<CalibrationObservation> out;
    for (const auto& scan : drive.scans) {
      const auto m = reference(scan.t);
      if (!m) continue;
      CalibrationObservation ob;
      ob.sensor = scan.sensor;
      ob.t = scan.t;
      ob.motion = *m;
      for (const auto& d : scan.detections) ob.azimuth_doppler.emplace_back(d.azimuth_rad, d.doppler_mps);
      out.push_back(ob);
    }
    return out;
  };
  auto odometry_at = [&](Timestamp t) -> std::optional<Eigen::Vector3d> {
    for (size_t i = 1; i < cycles.size(); ++i) {
      if (cycles[i].t_s < t.seconds) continue;
      const double f = (t.seconds - cycles[i - 1].t_s) / (cycles[i].t_s - cycles[i - 1].t_s);
      if (f < 0.0) return std::nullopt;
      return Eigen::Vector3d(cycles[i - 1].motion + f * (cycles[i].motion - cycles[i - 1].motion));
    }
    return std::nullopt;
  };
  const Calibration self = CalibrateOffline(observe(odometry_at), nominal, CalibrationOptions{});

  std::vector<WheelSample> wheel;
  std::vector<ImuSample> imu;
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.02 * i;
    const Eigen::Vector3d m = drive.motion.MotionAt(t);
    wheel.push_back({Timestamp(t), m[1] * 1.01, std::nullopt});  // 1 % scale error.
    imu.push_back({Timestamp(t), m[0], std::nullopt, std::nullopt});
  }
  auto wheel_reference = WheelReference::Make(wheel, imu);
  ASSERT_TRUE(wheel_reference.ok());
  Calibration against_wheel = CalibrateOffline(
      observe([&](Timestamp t) { return wheel_reference->At(t); }), nominal, CalibrationOptions{});
  RenormaliseDopplerScale(nominal, &against_wheel);

  // The front radars (x 3.4 m) and the rear ones (x -0.7 m) differ in yaw by k (3.4 + 0.7) =
  // 0.94 deg in truth; self-calibration keeps the nominal difference, the wheel recovers it.
  auto spread = [&](const Calibration& c) {
    return (c.sensors[0].sensor.yaw_rad - nominal[0].yaw_rad) - (c.sensors[3].sensor.yaw_rad - nominal[3].yaw_rad);
  };
  const double true_spread = (truth[0].yaw_rad - nominal[0].yaw_rad) - (truth[3].yaw_rad - nominal[3].yaw_rad);
  ASSERT_GT(std::abs(true_spread), 0.5 * kDeg);
  EXPECT_LT(std::abs(spread(self)), 0.3 * std::abs(true_spread));
  EXPECT_NEAR(spread(against_wheel), true_spread, 0.1 * kDeg);
  for (size_t j = 0; j < truth.size(); ++j) {
    SCOPED_TRACE(j);
    EXPECT_NEAR(against_wheel.sensors[j].sensor.yaw_rad, truth[j].yaw_rad, 0.05 * kDeg);  // 0.02 measured (self: up to 1.14).
  }
  // And the odometry with it no longer turns.
  const auto calibrated = testing::RunOdometry(drive, RadarOdometryOptions{}, against_wheel.Apply(nominal));
  double k_left = 0.0;
  for (const auto& c : calibrated) k_left += (c.motion[0] - c.truth[0]) / c.truth[1];
  k_left /= calibrated.size();
  EXPECT_LT(std::abs(k_left), 0.15 * kK);
}

}  // namespace
}  // namespace rl::radar
