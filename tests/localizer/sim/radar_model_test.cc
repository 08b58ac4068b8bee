#include "localizer/sim/radar_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "localizer/sim/scene.h"
#include "tests/helpers/sim_scenes.h"

namespace rl::sim {
namespace {

using testing::FrontRadar;
using testing::StateAt;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Residual of the drive-log Doppler equation for a static detection under a calibration.
double DopplerResidual(const RadarDetection& d, const VehicleState& s, const RadarCalibration& c) {
  const Eigen::Vector2d v = SensorVelocity(s.vx_mps, s.vy_mps, s.yaw_rate_radps, c.T_vehicle_sensor);
  const double theta = c.azimuth_scale * d.azimuth_rad;
  return c.doppler_scale * d.doppler_mps + (v.x() * std::cos(theta) + v.y() * std::sin(theta));
}

TEST(RadarModel, StaticDetectionsSatisfyDopplerEquationUnderTrueCalibration) {
  const World world = testing::StraightStreet();
  Scene scene(world);
  const RadarSpec spec;
  RadarModelOptions options;
  options.clutter_per_scan = 0.0;
  // A side radar with the car in a curve: the lever arm and the side slip both matter.
  SensorInfo radar = FrontRadar();
  radar.T_vehicle_sensor = SE2(1.6, 0.9, M_PI / 2);
  RadarCalibration truth{radar.id, SE2(1.63, 0.87, M_PI / 2 + 0.02), 1.005, 0.99};
  RadarCalibration nominal{radar.id, radar.T_vehicle_sensor, 1.0, 1.0};
  Rng rng(7);
  std::vector<double> res_true, res_nominal;
  for (int k = 0; k < 40; ++k) {
    const VehicleState s = StateAt(120.0 + 2.0 * k, -1.5, 0.0, 12.0, 0.08, 0.15);
    const SimulatedScan scan = SimulateRadarScan(scene, s, radar, truth, spec, options, &rng);
    for (const auto& d : scan.scan.detections) {
      if (d.label != RadarDetection::Label::kStatic) continue;
      res_true.push_back(DopplerResidual(d, s, truth));
      res_nominal.push_back(DopplerResidual(d, s, nominal));
    }
  }
  ASSERT_GT(res_true.size(), 500u);
  // Noise: Doppler 0.028 m/s plus the azimuth noise (0.5-2 deg) times the sensor speed
  // component across the ray, 12 m/s * 0.0087 = 0.1 m/s at the boresight.
  EXPECT_NEAR(Median(res_true), 0.0, 0.01);
  std::vector<double> abs_true;
  for (double r : res_true) abs_true.push_back(std::abs(r));
  EXPECT_LT(1.4826 * Median(abs_true), 0.25);
  // The nominal mounting is off by 0.02 rad in yaw: a bias of about 12 m/s * 0.02 = 0.24 m/s
  // at the side radar's boresight, which calibration must find.
  EXPECT_GT(std::abs(Median(res_nominal)), 0.05);
}

TEST(RadarModel, OccludedPoleGivesNoDetection) {
  const RadarSpec spec;
  RadarModelOptions options;
  options.clutter_per_scan = 0.0;
  options.ghost_probability = 0.0;
  const SensorInfo radar = FrontRadar();
  const RadarCalibration truth{radar.id, SE2(), 1.0, 1.0};
  const VehicleState s = StateAt(0.0, 0.0, 0.0, 5.0, 0.0, 0.0);
  for (bool with_wall : {false, true}) {
    const World world = testing::PoleBehindWall(with_wall);
    Scene scene(world);
    Rng rng(3);
    int pole_hits = 0, wall_hits = 0;
    for (int k = 0; k < 50; ++k) {
      const SimulatedScan scan = SimulateRadarScan(scene, s, radar, truth, spec, options, &rng);
      for (const auto& p : scan.target_in_map) {
        if ((p - Eigen::Vector2d(20.0, 0.0)).norm() < 0.5) ++pole_hits;
        if (std::abs(p.x() - 10.0) < 0.01) ++wall_hits;
      }
    }
    if (with_wall) {
      EXPECT_EQ(pole_hits, 0);
      EXPECT_GT(wall_hits, 50);
    } else {
      EXPECT_GT(pole_hits, 50);  // About 3 * 0.8 / (1 + (20/45)^2) = 2 per scan.
    }
  }
}

TEST(RadarModel, FieldOfViewAndRangeLimitsHold) {
  World world = testing::StraightStreet();
  // Poles far out (beyond 100 m) and behind the sensor.
  world.points.push_back({"far", LandmarkClass::kPole, {330.0, 0.5}, 0.1});
  Scene scene(world);
  const RadarSpec spec;
  RadarModelOptions options;
  const SensorInfo radar = FrontRadar();
  const RadarCalibration truth{radar.id, SE2(0.0, 0.0, 0.01), 1.0, 1.0};
  const VehicleState s = StateAt(220.0, 0.0, 0.0, 10.0, 0.0, 0.0);
  Rng rng(11);
  int n = 0;
  for (int k = 0; k < 50; ++k) {
    const SimulatedScan scan = SimulateRadarScan(scene, s, radar, truth, spec, options, &rng);
    for (size_t i = 0; i < scan.scan.detections.size(); ++i) {
      const auto& d = scan.scan.detections[i];
      EXPECT_LE(std::abs(d.azimuth_rad), 0.5 * spec.fov_rad);
      EXPECT_LE(d.range_m, spec.max_range_m);
      EXPECT_GE(d.range_m, options.min_range_m);
      if (!scan.clutter[i]) {
        // Physical targets lie in front (within the FoV) and within range.
        const Eigen::Vector2d rel = scan.target_in_map[i] - s.T_map_vehicle.translation();
        EXPECT_GT(rel.x(), -1.0);
        EXPECT_LT(rel.norm(), spec.max_range_m + 1.0);
        EXPECT_GT((scan.target_in_map[i] - Eigen::Vector2d(330.0, 0.5)).norm(), 1.0);
      }
      ++n;
    }
  }
  EXPECT_GT(n, 500);
}

TEST(RadarModel, MovingVehicleHasItsOwnDoppler) {
  World world;
  world.origin = {53.5, 10.0};
  Scene scene(world);
  MovingBox car;
  car.id = "car_1";
  car.kind = "car";
  car.T_map_box = SE2(25.0, 0.0, 0.0);
  car.velocity_m = Eigen::Vector2d(8.0, 0.0);
  scene.SetMovers({car});
  const RadarSpec spec;
  RadarModelOptions options;
  options.clutter_per_scan = 0.0;
  const SensorInfo radar = FrontRadar();
  const RadarCalibration truth{radar.id, SE2(), 1.0, 1.0};
  const VehicleState s = StateAt(0.0, 0.0, 0.0, 12.0, 0.0, 0.0);
  Rng rng(5);
  int n = 0;
  for (int k = 0; k < 30; ++k) {
    const SimulatedScan scan = SimulateRadarScan(scene, s, radar, truth, spec, options, &rng);
    for (const auto& d : scan.scan.detections) {
      EXPECT_EQ(d.label, RadarDetection::Label::kMoving);
      // Closing at 4 m/s: radial velocity -4 cos(az), noise aside.
      EXPECT_NEAR(d.doppler_mps, -4.0 * std::cos(d.azimuth_rad), 0.15);
      EXPECT_NEAR(d.range_m * std::cos(d.azimuth_rad), 22.75, 0.6);  // The car's rear face.
      ++n;
    }
  }
  EXPECT_GT(n, 30);  // An extended object: several detections per scan.
}

TEST(RadarModel, AzimuthNoiseGrowsTowardsTheEdge) {
  const RadarSpec spec;
  EXPECT_DOUBLE_EQ(AzimuthSigma(0.0, spec), spec.sigma_azimuth_boresight_rad);
  EXPECT_DOUBLE_EQ(AzimuthSigma(0.5 * spec.fov_rad, spec), spec.sigma_azimuth_edge_rad);
  EXPECT_LT(AzimuthSigma(0.3, spec), AzimuthSigma(0.8, spec));
}

}  // namespace
}  // namespace rl::sim
