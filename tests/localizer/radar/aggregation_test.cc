#include "localizer/radar/aggregation.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

namespace rl::radar {
namespace {

DriveInfo TwoRadars() {
  DriveInfo info;
  info.name = "test";
  SensorInfo front;
  front.id = SensorId(1);
  front.type = SensorType::kRadar;
  front.T_vehicle_sensor = SE2(3.5, 0.5, 0.3);
  front.sigma_range_m = 0.15;
  front.sigma_azimuth_rad = 0.01;
  front.sigma_doppler_mps = 0.03;
  SensorInfo side = front;
  side.id = SensorId(2);
  side.T_vehicle_sensor = SE2(1.0, -0.9, -1.5);
  SensorInfo lidar = front;
  lidar.id = SensorId(10);
  lidar.type = SensorType::kLidar;
  info.sensors = {front, side, lidar};
  return info;
}

MotionStream ConstantTwist(double vx, double vy, double w, double t0, double t1) {
  std::vector<OdometrySample> samples;
  for (double t = t0; t <= t1 + 1e-9; t += 0.05) samples.push_back({Timestamp(t), vx, vy, w, std::nullopt});
  return MotionStream(samples);
}

// A detection of a static world point p_world by `sensor` at time t, the vehicle moving on the
// arc of a constant twist from the origin at t = 0.
RadarDetection Observe(const Eigen::Vector2d& p_world, const SensorInfo& sensor, double t, double vx, double vy,
                       double w) {
  const SE2 T_world_vehicle = SE2::FromTwist(vx, vy, w, t);
  const Eigen::Vector2d p_sensor = (T_world_vehicle * sensor.T_vehicle_sensor).Inverse() * p_world;
  RadarDetection d;
  d.range_m = p_sensor.norm();
  d.azimuth_rad = std::atan2(p_sensor.y(), p_sensor.x());
  const Eigen::Vector2d v_vehicle(vx - w * sensor.T_vehicle_sensor.y(), vy + w * sensor.T_vehicle_sensor.x());
  const Eigen::Vector2d v_s = sensor.T_vehicle_sensor.rotation().transpose() * v_vehicle;
  d.doppler_mps = -(v_s.x() * std::cos(d.azimuth_rad) + v_s.y() * std::sin(d.azimuth_rad));
  return d;
}

TEST(MotionStream, IntegratesAConstantTwistExactly) {
  const MotionStream motion = ConstantTwist(10.0, 0.3, 0.4, 0.0, 2.0);
  const SE2 expected = SE2::FromTwist(10.0, 0.3, 0.4, 0.37);
  const SE2 got = motion.Motion(Timestamp(0.51), Timestamp(0.88));
  EXPECT_NEAR(got.x(), expected.x(), 1e-9);
  EXPECT_NEAR(got.y(), expected.y(), 1e-9);
  EXPECT_NEAR(got.yaw(), expected.yaw(), 1e-12);
  const SE2 back = motion.Motion(Timestamp(0.88), Timestamp(0.51));
  EXPECT_NEAR((back * got).translation().norm(), 0.0, 1e-9);
}

TEST(MotionStream, FromTruthDifferentiatesPosesWithoutTwist) {
  std::vector<TruthSample> truth;
  for (int k = 0; k <= 20; ++k) {
    TruthSample s;
    s.t = Timestamp(0.1 * k);
    s.T_map_vehicle = SE2(5.0, 2.0, 0.5) * SE2::FromTwist(8.0, 0.0, 0.2, 0.1 * k);
    truth.push_back(s);
  }
  const MotionStream motion = MotionStream::FromTruth(truth);
  const Twist w = motion.At(Timestamp(1.0));
  EXPECT_NEAR(w.vx_mps, 8.0, 0.01);
  EXPECT_NEAR(w.yaw_rate_radps, 0.2, 1e-9);
}

TEST(Aggregation, CompensatesMotionIntoTheVehicleFrameAtTheWindowEnd) {
  const DriveInfo info = TwoRadars();
  const double vx = 12.0, vy = 0.2, w = 0.3;
  const MotionStream motion = ConstantTwist(vx, vy, w, 0.0, 1.0);
  const Eigen::Vector2d landmark(30.0, 4.0);
  const Eigen::Vector2d landmark2(8.0, -12.0);
  std::vector<RadarScan> scans;
  for (int k = 0; k < 6; ++k) {
    const double t = 0.12 + 0.07 * k;
    scans.push_back({Timestamp(t), SensorId(1), {Observe(landmark, info.sensors[0], t, vx, vy, w)}});
    scans.push_back({Timestamp(t + 0.01), SensorId(2), {Observe(landmark2, info.sensors[1], t + 0.01, vx, vy, w)}});
  }
  const Timestamp t_end(0.5);
  const AggregationOptions options;
  const AggregatedWindow window = AggregateWindow(scans, info, motion, t_end, options);
  // Window (0.1, 0.5]: scans at 0.12 .. 0.47 (+0.01) are in, 0.54 is not.
  EXPECT_EQ(window.num_scans, 12);
  EXPECT_EQ(window.num_static, 12);
  const SE2 T_vehicle_world = SE2::FromTwist(vx, vy, w, t_end.seconds).Inverse();
  for (const AggregatedPoint& p : window.points) {
    const Eigen::Vector2d truth = T_vehicle_world * (p.sensor == SensorId(1) ? landmark : landmark2);
    EXPECT_NEAR((p.p_in_vehicle - truth).norm(), 0.0, 1e-9);
    EXPECT_NEAR(p.doppler_residual_mps, 0.0, 1e-9);
    EXPECT_GT(p.position_sigma_m, 0.15);
    // The viewpoint: where the radar stood at the scan time, in the same frame; the detection
    // lies at its measured range from it.
    const SensorInfo& sensor = info.sensors[p.sensor == SensorId(1) ? 0 : 1];
    const Eigen::Vector2d viewpoint =
        T_vehicle_world * (SE2::FromTwist(vx, vy, w, p.t.seconds) * sensor.T_vehicle_sensor).translation();
    EXPECT_NEAR((p.sensor_in_vehicle - viewpoint).norm(), 0.0, 1e-9);
    EXPECT_NEAR((p.p_in_vehicle - p.sensor_in_vehicle).norm(), p.range_m, 1e-9);
  }
}

TEST(Aggregation, DopplerTestRemovesMovingTargetsWithAzimuthAwareThreshold) {
  const DriveInfo info = TwoRadars();
  const double vx = 10.0;
  const MotionStream motion = ConstantTwist(vx, 0.0, 0.0, 0.0, 1.0);
  RadarScan scan{Timestamp(0.3), SensorId(1), {}};
  RadarDetection still = Observe({20.0, 0.5}, info.sensors[0], 0.3, vx, 0.0, 0.0);
  RadarDetection mover = still;
  mover.doppler_mps += 1.5;  // A car driving away at 1.5 m/s radial speed.
  RadarDetection close = still;
  close.range_m = 0.5;       // Bumper clutter.
  scan.detections = {still, mover, close};
  const AggregatedWindow window = AggregateWindow({scan}, info, motion, Timestamp(0.4), AggregationOptions{});
  ASSERT_EQ(window.points.size(), 2u);
  EXPECT_TRUE(window.points[0].is_static);
  EXPECT_FALSE(window.points[1].is_static);
  EXPECT_EQ(window.num_moving, 1);
  EXPECT_EQ(window.num_too_close, 1);
  // Threshold: 3 * sqrt(sigma_d^2 + (sigma_az * d(doppler)/d(az))^2 + sigma_ego^2).
  const Eigen::Vector2d v_s = info.sensors[0].T_vehicle_sensor.rotation().transpose() * Eigen::Vector2d(vx, 3.5 * 0.0);
  const double az = still.azimuth_rad;
  const double slope = v_s.x() * std::sin(az) - v_s.y() * std::cos(az);
  const double expected = 3.0 * std::sqrt(0.03 * 0.03 + std::pow(0.01 * slope, 2) + 0.1 * 0.1);
  EXPECT_NEAR(window.points[0].doppler_threshold_mps, expected, 1e-12);
}

TEST(Aggregation, IgnoresNonRadarsAndScansWithoutMotion) {
  const DriveInfo info = TwoRadars();
  const MotionStream motion = ConstantTwist(5.0, 0.0, 0.0, 1.0, 2.0);
  RadarDetection d;
  d.range_m = 10.0;
  const std::vector<RadarScan> scans = {{Timestamp(1.5), SensorId(10), {d}},   // lidar id
                                        {Timestamp(1.6), SensorId(99), {d}},   // unknown
                                        {Timestamp(0.3), SensorId(1), {d}}};   // before the motion
  AggregationOptions options;
  options.window_s = 2.0;
  const AggregatedWindow window = AggregateWindow(scans, info, motion, Timestamp(1.7), options);
  EXPECT_EQ(window.num_scans, 0);
  EXPECT_EQ(window.num_without_motion, 1);
  EXPECT_TRUE(window.points.empty());
}

// A radar whose stamps run 60 ms behind the vehicle clock: with its time_offset_s in the
// corrections, the window takes the scans by their vehicle-clock time and compensates them from
// there, so the static world lands where it is; without, the points are displaced by the
// vehicle's travel over the offset (0.72 m at 12 m/s).
TEST(Aggregation, TimeOffsetPutsScansOnTheVehicleClock) {
  const DriveInfo info = TwoRadars();
  const double vx = 12.0, vy = 0.0, w = 0.3, offset_s = 0.06;
  const MotionStream motion = ConstantTwist(vx, vy, w, 0.0, 1.0);
  const Eigen::Vector2d landmark(30.0, 4.0);
  std::vector<RadarScan> scans;
  for (int k = 0; k < 8; ++k) {
    const double t_vehicle = 0.05 + 0.06 * k;  // 0.05 .. 0.47 on the vehicle clock.
    scans.push_back({Timestamp(t_vehicle - offset_s), SensorId(1),
                     {Observe(landmark, info.sensors[0], t_vehicle, vx, vy, w)}});
  }
  AggregationOptions options;
  options.corrections.push_back({SensorId(1), 1.0, 1.0, offset_s});
  ASSERT_TRUE(options.Validate().ok());
  const Timestamp t_end(0.5);
  // (0.1, 0.5] on the vehicle clock: 0.11 .. 0.47, seven scans stamped 0.05 .. 0.41; by their
  // stamps alone only six would be in.
  const std::vector<RadarScan> in_window = ScansOfWindow(scans, t_end, options);
  ASSERT_EQ(in_window.size(), 7u);
  EXPECT_NEAR(in_window.front().t.seconds, 0.05, 1e-12);
  const AggregatedWindow window = AggregateWindow(in_window, info, motion, t_end, options);
  EXPECT_EQ(window.num_scans, 7);
  EXPECT_EQ(window.num_static, 7);
  const Eigen::Vector2d truth = SE2::FromTwist(vx, vy, w, t_end.seconds).Inverse() * landmark;
  for (const AggregatedPoint& p : window.points) {
    EXPECT_NEAR((p.p_in_vehicle - truth).norm(), 0.0, 1e-9);
    EXPECT_NEAR(p.doppler_residual_mps, 0.0, 1e-9);
    EXPECT_GT(p.t.seconds, 0.1);
  }
  // Without the offset the same scans are compensated from the wrong times.
  const AggregatedWindow stale = AggregateWindow(in_window, info, motion, t_end, AggregationOptions{});
  double worst_m = 0.0;
  for (const AggregatedPoint& p : stale.points) worst_m = std::max(worst_m, (p.p_in_vehicle - truth).norm());
  EXPECT_GT(worst_m, 0.5);
  // A bad offset is refused by Validate.
  options.corrections[0].time_offset_s = std::nan("");
  EXPECT_FALSE(options.Validate().ok());
}

TEST(Aggregation, WindowEndsStepByTheStride) {
  AggregationOptions options;
  const auto ends = WindowEnds(Timestamp(10.0), Timestamp(11.3), options);
  ASSERT_EQ(ends.size(), 3u);
  EXPECT_DOUBLE_EQ(ends[0].seconds, 10.4);
  EXPECT_NEAR(ends[2].seconds, 11.2, 1e-12);
  options.window_s = 0.0;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace rl::radar
