#pragma once

// Entry header of the simulation core: one call turns a world, a vehicle and options into a
// complete drive (all streams, the reference motion, the true radar calibration and the prior
// map). Pure: no files, clocks or printing (localizer/sim/app writes the drive log).
//
//   World world = *BuildCityWorld(geojson, origin, {});
//   DriveOptions options = DefaultDriveOptions("city", "car");
//   SimulatedDrive drive = *SimulateDrive(std::move(world), *MakeVehicle("car"), options, {});

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/sim/other_sensors.h"
#include "localizer/sim/prior_map.h"
#include "localizer/sim/radar_model.h"
#include "localizer/sim/traffic.h"
#include "localizer/sim/trajectory.h"
#include "localizer/sim/vehicle.h"
#include "localizer/sim/world.h"

namespace rl::sim {

struct DriveOptions {
  std::string name = "sim";
  uint64_t seed = 1;                   // Route, traffic, sensor noise, odometry, GNSS, calibration.
  // The world's own randomness (parked cars, scatterers: LoadWorld) and the prior map's errors
  // (ApplyMapErrors). Unset: `seed`. Several drives with one world_seed and different seeds
  // drive different routes through one world against one prior map (the fleet experiment).
  std::optional<uint64_t> world_seed;
  uint64_t WorldSeed() const { return world_seed.value_or(seed); }
  double duration_s = 120.0;
  // The route stays within this radius (m) of route_area_center_m (unset: the middle of the
  // roads), RouteOptions::area_radius_m; 0: the whole road network. Drives of one world with
  // different seeds and one area share streets, as a fleet serving one district does.
  double route_area_radius_m = 0.0;
  std::optional<Eigen::Vector2d> route_area_center_m;  // World frame m.
  MotionOptions motion;
  TrafficOptions traffic;
  RadarModelOptions radar;
  LidarOptions lidar;
  CameraOptions camera;
  OdometryOptions odometry;
  GnssOptions gnss;
  MapErrorOptions map_errors;
  CalibrationErrorOptions calibration;
  double scan_jitter_s = 0.001;    // Per-scan timing jitter of each radar clock.
  bool lidar_enabled = true;
  bool camera_enabled = true;
  Status Validate() const;
};

// The defaults of a scenario ("city", "terminal", "karlsruhe") and vehicle ("car", "truck").
DriveOptions DefaultDriveOptions(const std::string& scenario, const std::string& vehicle);

struct SimulatedDrive {
  DriveInfo info;                  // drive.json: NOMINAL mountings; map = "map.geojson".
  std::vector<RadarScan> radar;    // Time order.
  std::vector<WheelSample> wheel;
  std::vector<ImuSample> imu;
  std::vector<GnssFixLocal> gnss;  // Frame m; the app converts to WGS84.
  std::vector<LandmarkObservation> landmarks;
  std::vector<TruthSample> truth;  // 100 Hz.
  std::vector<RadarCalibration> true_calibration;
  PriorMapResult prior_map;
  World world;                     // The true world of the drive (after map errors).
  double route_length_m = 0.0;
  double distance_driven_m = 0.0;
  int num_traffic_actors = 0;
};

// progress(fraction in [0, 1]) is called now and then; may be empty.
StatusOr<SimulatedDrive> SimulateDrive(World world, const VehicleModel& vehicle,
                                       const DriveOptions& options,
                                       const std::function<void(double)>& progress);

}  // namespace rl::sim
