#include "localizer/sim/vehicle.h"

#include <cmath>

#include "localizer/sim/rng.h"

namespace rl::sim {
namespace {

SensorInfo Radar(int id, double x, double y, double yaw_deg, const RadarSpec& spec) {
  SensorInfo s;
  s.id = SensorId(id);
  s.type = SensorType::kRadar;
  s.type_name = "radar";
  s.T_vehicle_sensor = SE2(x, y, yaw_deg * M_PI / 180.0);
  s.fov_rad = spec.fov_rad;
  s.max_range_m = spec.max_range_m;
  s.sigma_range_m = spec.sigma_range_m;
  s.sigma_azimuth_rad = spec.sigma_azimuth_boresight_rad;
  s.sigma_doppler_mps = spec.sigma_doppler_mps;
  return s;
}

SensorInfo Other(int id, SensorType type, const char* name, double x, double y) {
  SensorInfo s;
  s.id = SensorId(id);
  s.type = type;
  s.type_name = name;
  s.T_vehicle_sensor = SE2(x, y, 0.0);
  return s;
}

}  // namespace

StatusOr<VehicleModel> MakeVehicle(const std::string& kind) {
  VehicleModel v;
  v.kind = kind;
  const RadarSpec& spec = v.radar_spec;
  if (kind == "car") {
    // e-Golf 7: length 4.27 m, width 1.80 m, wheelbase 2.63 m; bumpers at x = 3.48 / -0.78.
    v.wheelbase_m = 2.63;
    v.length_m = 4.26;
    v.width_m = 1.80;
    v.rear_overhang_m = 0.78;
    v.radars = {Radar(1, 3.40, -0.74, -45, spec), Radar(2, 3.40, 0.74, 45, spec),
                Radar(3, 1.60, -0.90, -90, spec), Radar(4, 1.60, 0.90, 90, spec),
                Radar(5, -0.72, -0.74, -135, spec), Radar(6, -0.72, 0.74, 135, spec)};
    v.lidar = Other(10, SensorType::kLidar, "lidar", 1.20, 0.0);
    v.camera = Other(20, SensorType::kCamera, "camera", 1.80, 0.0);
    v.gnss = Other(30, SensorType::kGnss, "gnss", 1.00, 0.0);
  } else if (kind == "truck") {
    // MAN TGX tractor: wheelbase 3.6 m, front overhang 1.4 m, width 2.5 m. Radars on the cab
    // corners and on the sides behind the cab.
    v.wheelbase_m = 3.60;
    v.length_m = 6.10;
    v.width_m = 2.50;
    v.rear_overhang_m = 1.10;
    v.radars = {Radar(1, 4.95, -1.15, -45, spec), Radar(2, 4.95, 1.15, 45, spec),
                Radar(3, 3.00, -1.25, -90, spec), Radar(4, 3.00, 1.25, 90, spec)};
    v.lidar = Other(10, SensorType::kLidar, "lidar", 4.80, 0.0);
    v.camera = Other(20, SensorType::kCamera, "camera", 4.60, 0.0);
    v.gnss = Other(30, SensorType::kGnss, "gnss", 3.50, 0.0);
    v.lidar_max_range_m = 60.0;
  } else {
    return InvalidArgumentError("--vehicle: unknown vehicle '" + kind + "' (car or truck)");
  }
  v.lidar.max_range_m = v.lidar_max_range_m;
  v.wheel = Other(40, SensorType::kWheel, "wheel", 0.0, 0.0);
  v.imu = Other(41, SensorType::kImu, "imu", 0.0, 0.0);
  return v;
}

std::vector<RadarCalibration> DrawTrueCalibration(const VehicleModel& vehicle,
                                                  const CalibrationErrorOptions& options,
                                                  uint64_t seed) {
  Rng rng(seed, 0x63616c69ull);
  std::vector<RadarCalibration> out;
  for (const auto& r : vehicle.radars) {
    RadarCalibration c;
    c.sensor = r.id;
    const double yaw_err = (rng.Bernoulli(0.5) ? 1.0 : -1.0) *
                           rng.Uniform(options.yaw_min_rad, options.yaw_max_rad);
    const double dir = rng.Uniform(-M_PI, M_PI);
    const double dist = rng.Uniform(options.position_min_m, options.position_max_m);
    c.T_vehicle_sensor = SE2(r.T_vehicle_sensor.x() + dist * std::cos(dir),
                             r.T_vehicle_sensor.y() + dist * std::sin(dir),
                             r.T_vehicle_sensor.yaw() + yaw_err);
    c.doppler_scale = 1.0 + rng.Normal(0.0, options.doppler_scale_sigma);
    c.azimuth_scale = 1.0 + rng.Normal(0.0, options.azimuth_scale_sigma);
    out.push_back(c);
  }
  return out;
}

}  // namespace rl::sim
