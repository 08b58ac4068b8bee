// Calibration (Step 3b): known mountings recovered from a reference ego-motion; the file format.

#include "localizer/radar/calibration.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <gtest/gtest.h>

#include "localizer/radar/calibration_json.h"
#include "tests/helpers/radar_scene.h"

namespace rl::radar {
namespace {

constexpr double kDeg = M_PI / 180.0;

// True mountings: nominal ones with yaw errors of 1-2 deg, 5-10 cm position errors and scale
// errors of 1-2 %.
std::vector<RadarSensor> Perturbed(const std::vector<RadarSensor>& nominal) {
  std::vector<RadarSensor> truth = nominal;
  for (size_t j = 0; j < truth.size(); ++j) {
    const double sign = j % 2 == 0 ? 1.0 : -1.0;
    truth[j].yaw_rad += sign * (1.0 + 0.2 * j) * kDeg;
    truth[j].x_m += 0.08 * sign;
    truth[j].y_m -= 0.05 * sign;
    truth[j].alpha_doppler = 1.0 + 0.015 * sign;
    truth[j].alpha_azimuth = 1.0 - 0.01 * sign;
  }
  return truth;
}

// Observations of every scan of a drive with the true motion (a reference system).
std::vector<CalibrationObservation> Observe(const testing::SyntheticDrive& drive) {
  std::vector<CalibrationObservation> out;
  for (const auto& scan : drive.scans) {
    CalibrationObservation ob;
    ob.sensor = scan.sensor;
    ob.t = scan.t;
    ob.motion = drive.motion.MotionAt(scan.t.seconds);
    for (const auto& d : scan.detections) {
      if (d.label == RadarDetection::Label::kStatic) ob.azimuth_doppler.emplace_back(d.azimuth_rad, d.doppler_mps);
    }
    out.push_back(ob);
  }
  return out;
}

testing::SyntheticDrive CurvyDrive(const std::vector<RadarSensor>& nominal,
                                   const std::vector<RadarSensor>& truth, double yaw_rate) {
  testing::SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(yaw_rate, 8.0, 0.0);
  motion.rate = Eigen::Vector3d(-yaw_rate / 2.0, 1.0, 0.0);  // Through zero yaw rate.
  testing::RadarSceneOptions scene;
  scene.seed = 11;
  return testing::MakeSyntheticDrive(nominal, truth, motion, scene, 0.0, 4.0);
}

TEST(Calibration, OfflineRecoversKnownMountingsFromReferenceMotion) {
  const auto nominal = testing::StandardCarRadars(6);
  const auto truth = Perturbed(nominal);
  const auto drive = CurvyDrive(nominal, truth, 0.5);
  const Calibration cal = CalibrateOffline(Observe(drive), nominal, CalibrationOptions{});
  ASSERT_EQ(cal.sensors.size(), truth.size());
  for (size_t j = 0; j < truth.size(); ++j) {
    const auto& c = cal.sensors[j];
    SCOPED_TRACE(j);
    EXPECT_TRUE(c.position_estimated);
    EXPECT_NEAR(c.sensor.yaw_rad, truth[j].yaw_rad, 0.05 * kDeg);
    EXPECT_NEAR(c.sensor.alpha_doppler, truth[j].alpha_doppler, 0.002);
    EXPECT_NEAR(c.sensor.alpha_azimuth, truth[j].alpha_azimuth, 0.005);
    EXPECT_NEAR(c.sensor.x_m, truth[j].x_m, 0.05);
    EXPECT_NEAR(c.sensor.y_m, truth[j].y_m, 0.05);
    EXPECT_LT(c.residual_rms_mps, 0.1);
  }
}

TEST(Calibration, PositionsNeedYawRate) {
  const auto nominal = testing::StandardCarRadars(4);
  const auto truth = Perturbed(nominal);
  testing::SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.0, 10.0, 0.0);
  testing::RadarSceneOptions scene;
  const auto drive = testing::MakeSyntheticDrive(nominal, truth, motion, scene, 0.0, 2.0);
  const Calibration cal = CalibrateOffline(Observe(drive), nominal, CalibrationOptions{});
  for (size_t j = 0; j < nominal.size(); ++j) {
    EXPECT_FALSE(cal.sensors[j].position_estimated);
    EXPECT_DOUBLE_EQ(cal.sensors[j].sensor.x_m, nominal[j].x_m);  // Held at the prior.
    EXPECT_NEAR(cal.sensors[j].sensor.yaw_rad, truth[j].yaw_rad, 0.1 * kDeg);
  }
}

TEST(Calibration, OnlineMedianRecoversMountingYaw) {
  const auto nominal = testing::StandardCarRadars(4);
  const auto truth = Perturbed(nominal);
  const auto drive = CurvyDrive(nominal, truth, 0.4);
  OnlineCalibration online(nominal, CalibrationOptions{});
  for (const auto& ob : Observe(drive)) online.Add(ob);
  const Calibration cal = online.Current();
  for (size_t j = 0; j < truth.size(); ++j) {
    EXPECT_GT(online.num_estimates(nominal[j].id), 40);
    EXPECT_NEAR(cal.sensors[j].sensor.yaw_rad, truth[j].yaw_rad, 0.2 * kDeg) << j;
    EXPECT_NEAR(cal.sensors[j].sensor.alpha_doppler, truth[j].alpha_doppler, 0.01) << j;
  }
}

TEST(Calibration, CalibratedOdometryBeatsNominalOnMisalignedRadars) {
  const auto nominal = testing::StandardCarRadars(4);
  const auto truth = Perturbed(nominal);
  const auto drive = CurvyDrive(nominal, truth, 0.3);
  const Calibration cal = CalibrateOffline(Observe(drive), nominal, CalibrationOptions{});
  auto error = [&](const std::vector<RadarSensor>& sensors) {
    const auto cycles = testing::RunOdometry(drive, RadarOdometryOptions{}, sensors);
    double sum = 0.0;
    for (const auto& c : cycles) sum += std::abs(c.motion[2] - c.truth[2]) + std::abs(c.motion[0] - c.truth[0]);
    return sum / cycles.size();
  };
  EXPECT_LT(error(cal.Apply(nominal)), 0.5 * error(nominal));
}

// The radars' stamps lag the reference by 80 ms: under acceleration (1 m/s^2, -0.25 rad/s^2)
// the search finds the offset and the mountings come out as without it.
TEST(Calibration, TimeOffsetAgainstTheReferenceIsRecoveredWithTheMountings) {
  const auto nominal = testing::StandardCarRadars(6);
  const auto truth = Perturbed(nominal);
  const auto drive = CurvyDrive(nominal, truth, 0.5);
  constexpr double kOffsetS = 0.08;  // True time = radar stamp + offset.
  std::vector<CalibrationObservation> obs = Observe(drive);
  for (auto& ob : obs) ob.t = ob.t - kOffsetS;
  const auto reference = [&](Timestamp t) -> std::optional<Eigen::Vector3d> {
    if (t.seconds < 0.0 || t.seconds > 4.0) return std::nullopt;
    return drive.motion.MotionAt(t.seconds);
  };
  const TimeOffsetEstimate alone = EstimateTimeOffset(obs, truth, reference, CalibrationOptions{});
  EXPECT_TRUE(alone.estimated);
  EXPECT_NEAR(alone.time_offset_s, kOffsetS, 0.003);
  EXPECT_LT(alone.rms_mps, alone.rms_at_zero_mps);

  TimeOffsetEstimate offset;
  const Calibration cal =
      CalibrateOfflineAgainstReference(obs, nominal, reference, CalibrationOptions{}, &offset);
  EXPECT_NEAR(offset.time_offset_s, kOffsetS, 0.003);
  for (size_t j = 0; j < truth.size(); ++j) {
    SCOPED_TRACE(j);
    EXPECT_NEAR(cal.sensors[j].sensor.time_offset_s, kOffsetS, 0.003);
    EXPECT_NEAR(cal.sensors[j].sensor.yaw_rad, truth[j].yaw_rad, 0.05 * kDeg);
    EXPECT_NEAR(cal.sensors[j].sensor.alpha_doppler, truth[j].alpha_doppler, 0.003);
  }
  // Without the search (max_time_offset_s = 0) the lag drags the mountings.
  CalibrationOptions no_search;
  no_search.max_time_offset_s = 0.0;
  const Calibration lagged = CalibrateOfflineAgainstReference(obs, nominal, reference, no_search);
  double worst = 0.0;
  for (size_t j = 0; j < truth.size(); ++j) {
    EXPECT_EQ(lagged.sensors[j].sensor.time_offset_s, 0.0);
    worst = std::max(worst, std::abs(lagged.sensors[j].sensor.yaw_rad - truth[j].yaw_rad));
  }
  EXPECT_GT(worst, 0.1 * kDeg);
}

TEST(Calibration, JsonRoundTripAndErrorsNameTheField) {
  Calibration cal;
  cal.reference = "truth";
  SensorCalibration c;
  c.sensor.id = SensorId(4);
  c.sensor.x_m = 3.6;
  c.sensor.y_m = 0.87;
  c.sensor.yaw_rad = 1.484;
  c.sensor.alpha_doppler = 1.01;
  c.sensor.time_offset_s = -0.11;
  c.position_estimated = true;
  c.num_detections = 123;
  cal.sensors.push_back(c);
  auto back = CalibrationFromJsonText(CalibrationToJsonText(cal));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->reference, "truth");
  ASSERT_EQ(back->sensors.size(), 1u);
  EXPECT_EQ(back->sensors[0].sensor.id, SensorId(4));
  EXPECT_DOUBLE_EQ(back->sensors[0].sensor.yaw_rad, 1.484);
  EXPECT_DOUBLE_EQ(back->sensors[0].sensor.alpha_doppler, 1.01);
  EXPECT_DOUBLE_EQ(back->sensors[0].sensor.time_offset_s, -0.11);
  EXPECT_TRUE(back->sensors[0].position_estimated);
  EXPECT_FALSE(back->sensors[0].alpha_azimuth_estimated);

  auto bad = CalibrationFromJsonText(
      R"({"format": "rl-radar-calibration/1", "sensors": [{"id": 1, "x": 1, "y": "a", "yaw": 0}]})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("sensors[0].y"), std::string::npos) << bad.status().message();
  auto broken = CalibrationFromJsonText("{\"format\": ");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("line 1"), std::string::npos) << broken.status().message();
  auto wrong_format = CalibrationFromJsonText(R"({"format": "x", "sensors": []})");
  EXPECT_FALSE(wrong_format.ok());
  auto bad_offset = CalibrationFromJsonText(
      R"({"format": "rl-radar-calibration/1", "sensors": [{"id": 1, "x": 1, "y": 0, "yaw": 0, "time_offset_s": 50}]})");
  ASSERT_FALSE(bad_offset.ok());
  EXPECT_NE(bad_offset.status().message().find("time_offset_s"), std::string::npos);
}

TEST(Calibration, OptionsValidate) {
  EXPECT_TRUE(CalibrationOptions{}.Validate().ok());
  CalibrationOptions o;
  o.prior_yaw_rad = 0.0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace rl::radar
