#include "tests/helpers/radar_scene.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace rl::testing {

std::vector<radar::RadarSensor> StandardCarRadars(int count) {
  // (x, y, yaw) of the six radars in the vehicle frame (rear axle origin), a 4.3 m car.
  const double layout[6][3] = {{3.6, -0.8, -0.75},  {3.6, 0.8, 0.75},   {1.8, 0.9, 1.57},
                               {-0.9, 0.8, 2.4},    {-0.9, -0.8, -2.4}, {1.8, -0.9, -1.57}};
  const int order[6] = {0, 3, 1, 4, 2, 5};
  std::vector<radar::RadarSensor> sensors;
  for (int k = 0; k < std::min(count, 6); ++k) {
    const int i = order[k];
    radar::RadarSensor s;
    s.id = SensorId(i + 1);
    s.x_m = layout[i][0];
    s.y_m = layout[i][1];
    s.yaw_rad = layout[i][2];
    s.sigma_doppler_mps = 0.03;
    s.sigma_azimuth_rad = 0.0087;
    sensors.push_back(s);
  }
  std::sort(sensors.begin(), sensors.end(), [](auto& a, auto& b) { return a.id < b.id; });
  return sensors;
}

RadarScan MakeScan(const radar::RadarSensor& sensor, double t_s, const SceneMotion& motion,
                   const RadarSceneOptions& options, uint64_t stream) {
  std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ull + stream);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d x = motion.MotionAt(t_s);
  const Eigen::Vector2d v_sensor(x[1] - x[0] * sensor.y_m, x[2] + x[0] * sensor.x_m);
  // Movers: rigid velocities in the vehicle frame (absolute), 3-15 m/s in any direction.
  std::vector<Eigen::Vector2d> movers;
  for (int m = 0; m < std::max(1, options.movers_per_scan); ++m) {
    const double speed = 3.0 + 12.0 * unit(rng), heading = 2.0 * M_PI * unit(rng);
    movers.emplace_back(speed * std::cos(heading), speed * std::sin(heading));
  }
  RadarScan scan;
  scan.t = Timestamp(t_s);
  scan.sensor = sensor.id;
  for (int i = 0; i < options.detections_per_scan; ++i) {
    const double phi = (unit(rng) - 0.5) * options.fov_rad;  // True angle off the boresight.
    const double theta = sensor.yaw_rad + phi;                // In the vehicle frame.
    const Eigen::Vector2d u(std::cos(theta), std::sin(theta));
    const bool moving = unit(rng) < options.outlier_ratio;
    Eigen::Vector2d relative = v_sensor;
    if (moving) relative -= movers[static_cast<size_t>(unit(rng) * movers.size()) % movers.size()];
    RadarDetection d;
    d.range_m = 2.0 + 60.0 * unit(rng);
    // Model of calibration.h: theta = beta + alpha_thetaS theta^S, -alpha_vD v^D = u . v.
    d.azimuth_rad = phi / sensor.alpha_azimuth + options.azimuth_noise_rad * normal(rng);
    d.doppler_mps = -u.dot(relative) / sensor.alpha_doppler + options.doppler_noise_mps * normal(rng);
    d.label = moving ? RadarDetection::Label::kMoving : RadarDetection::Label::kStatic;
    scan.detections.push_back(d);
  }
  return scan;
}

SyntheticDrive MakeSyntheticDrive(const std::vector<radar::RadarSensor>& nominal,
                                  const std::vector<radar::RadarSensor>& truth,
                                  const SceneMotion& motion, const RadarSceneOptions& options,
                                  double t_start_s, double t_end_s) {
  SyntheticDrive drive{nominal, truth, {}, motion};
  for (size_t j = 0; j < truth.size(); ++j) {
    // Unsynchronised radars: offsets spread over the scan period.
    const double offset = options.synchronised
                              ? 0.0
                              : options.scan_period_s * (0.13 + 0.61 * j) -
                                    options.scan_period_s * std::floor(0.13 + 0.61 * j);
    for (int k = 0;; ++k) {
      const double t = t_start_s + offset + k * options.scan_period_s;
      if (t >= t_end_s) break;
      drive.scans.push_back(MakeScan(truth[j], t, motion, options,
                                     static_cast<uint64_t>(truth[j].id.value()) * 1000003ull + k));
    }
  }
  std::stable_sort(drive.scans.begin(), drive.scans.end(),
                   [](const RadarScan& a, const RadarScan& b) { return a.t < b.t; });
  return drive;
}

std::vector<CycleOutcome> RunOdometry(const SyntheticDrive& drive,
                                      const radar::RadarOdometryOptions& options,
                                      const std::vector<radar::RadarSensor>& sensors) {
  std::vector<CycleOutcome> out;
  if (drive.scans.empty()) return out;
  radar::RadarOdometry odometry(sensors, options);
  const double dt = 1.0 / options.output_rate_hz;
  size_t next = 0;
  const double t_first = drive.scans.front().t.seconds + options.window_s;
  const double t_last = drive.scans.back().t.seconds;
  for (int k = 0;; ++k) {
    const double t_end = t_first + k * dt;
    if (t_end > t_last + 1e-9) break;
    while (next < drive.scans.size() && drive.scans[next].t.seconds <= t_end) {
      (void)odometry.AddScan(drive.scans[next]);
      ++next;
    }
    const radar::OdometryCycle c = odometry.ComputeCycle(Timestamp(t_end));
    CycleOutcome o;
    o.t_s = c.t.seconds;
    o.status = c.status;
    o.motion = c.motion;
    o.truth = drive.motion.MotionAt(c.t.seconds);
    o.raw = c.raw;
    o.num_scans = c.num_scans;
    out.push_back(o);
  }
  return out;
}

}  // namespace rl::testing
