#pragma once

// 77 GHz short-range radar model. One scan of one radar at one time:
//   1. sensor pose and velocity from the reference motion and the TRUE mounting;
//   2. extended surfaces (walls, fences, curbs, guard rails, parked and moving vehicles): a fan
//      of rays over the field of view finds the visible parts; each hit is detected with a
//      probability that is high near perpendicular incidence and low at grazing angles;
//   3. point landmarks (poles, trees, corners) and scatterers: a few detections each, the
//      probability falling with range, when the line of sight is free;
//   4. multipath ghosts (a detection mirrored across a wall seen in the same scan) and clutter;
//   5. measurement: noise in range, azimuth (worse at the FoV edge) and Doppler, and the true
//      azimuth and Doppler scale factors (vehicle.h, RadarCalibration).
// Doppler of a static target: doppler = -(v_s.x cos(az) + v_s.y sin(az)) (drive-log spec), with
// v_s the sensor velocity in the sensor frame including the yaw-rate lever arm.

#include <vector>

#include "common/drive_data.h"
#include "localizer/sim/rng.h"
#include "localizer/sim/scene.h"
#include "localizer/sim/trajectory.h"
#include "localizer/sim/vehicle.h"

namespace rl::sim {

struct RadarModelOptions {
  double fan_step_rad = 0.006;     // Ray spacing over the FoV for extended surfaces (0.34 deg).
  // Surface hit: p = surface_p * reflectivity * (grazing + (1 - grazing) * cos^k) * f(range).
  double surface_p = 1.0;
  double surface_grazing = 0.15;
  double surface_incidence_exponent = 3.0;
  double range_scale_m = 80.0;     // f(r) = 1 / (1 + (r / range_scale)^2).
  // Antenna pattern: every detection probability is scaled by exp(-az^2 / (2 sigma^2)), which
  // gives the real sensors' azimuth histogram (peaked at the boresight, few beyond +-50 deg).
  double beam_sigma_rad = 0.5;
  double pole_max_detections = 4;  // Per scan and object; each with p = point_p * f(r).
  double pole_p = 0.9;
  double tree_max_detections = 5;
  double tree_p = 0.7;
  double corner_max_detections = 2;
  double corner_p = 0.8;
  double scatterer_p = 0.9;
  double scatterer_range_m = 80.0; // Scatterers are weak: not seen beyond this.
  double ghost_probability = 0.03; // Per detection: a mirror image across a wall of the scan.
  double clutter_per_scan = 2.0;   // Poisson mean of random false detections.
  double min_range_m = 0.5;
  Status Validate() const;
};

// Per-scan result with the ground truth that the tests check.
struct SimulatedScan {
  RadarScan scan;
  // For each detection: the true target position in frame m (ghosts: the mirror image) and
  // whether it is clutter (no physical target).
  std::vector<Eigen::Vector2d> target_in_map;
  std::vector<bool> clutter;
};

// Simulates one scan. `nominal` carries the FoV and range limits; `truth` the true mounting.
SimulatedScan SimulateRadarScan(const Scene& scene, const VehicleState& state,
                                const SensorInfo& nominal, const RadarCalibration& truth,
                                const RadarSpec& spec, const RadarModelOptions& options, Rng* rng);

// Sensor velocity in the sensor frame for a vehicle motion and a mounting (lever arm included).
Eigen::Vector2d SensorVelocity(double vx_mps, double vy_mps, double yaw_rate_radps,
                               const SE2& T_vehicle_sensor);

// Azimuth 1-sigma at a (true) azimuth: boresight value growing quadratically to the edge value.
double AzimuthSigma(double azimuth_rad, const RadarSpec& spec);

}  // namespace rl::sim
