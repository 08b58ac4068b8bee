#pragma once

// The two test vehicles of the paper's Fig. 3: a car with 6 short-range radars (4 corners and
// 2 sides, 360 degree coverage) and a semi-trailer truck with 4 (front corners and sides);
// both with a lidar (landmark extraction), a front camera (lane markings), wheel odometry, an
// IMU and a GNSS receiver. Mountings in the vehicle frame (rear-axle centre, x forward, y left).

#include <cstdint>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/se2.h"
#include "common/status.h"

namespace rl::sim {

// Radar figures of the RadarScenes series sensors (77 GHz SRR): FoV +-70 deg as the detections
// span it (the data set's site says about +-60), 100 m range, 0.15 m range resolution, 0.5 deg
// azimuth accuracy at the boresight degrading to 2 deg at the edge, 0.1 km/h Doppler resolution.
struct RadarSpec {
  double fov_rad = 2.4435;
  double max_range_m = 100.0;
  double sigma_range_m = 0.15;
  double sigma_azimuth_boresight_rad = 0.0087;
  double sigma_azimuth_edge_rad = 0.035;
  double sigma_doppler_mps = 0.028;
  double min_rate_hz = 13.0, max_rate_hz = 20.0;  // Each radar picks its own rate in this band.
};

struct VehicleModel {
  std::string kind;                // "car" or "truck".
  double wheelbase_m = 2.63;
  double length_m = 4.26;
  double width_m = 1.8;
  double rear_overhang_m = 0.78;   // Rear bumper behind the rear axle.
  std::vector<SensorInfo> radars;  // Nominal mountings (drive.json).
  SensorInfo lidar, camera, gnss, wheel, imu;
  RadarSpec radar_spec;
  double lidar_max_range_m = 60.0;
  double camera_max_range_m = 40.0;
  double camera_fov_rad = 0.9;
};

// "car" (e-Golf 7 dimensions) or "truck" (MAN tractor; the trailer is not modelled).
StatusOr<VehicleModel> MakeVehicle(const std::string& kind);

// The true mounting of one radar, which differs from the nominal one in drive.json.
// Measurement model (the paper's Eq. (1) scale factors): a target at true azimuth theta about the
// true boresight is reported at azimuth theta / azimuth_scale, and its true radial velocity
// v_r as v_r / doppler_scale; so theta_vehicle = yaw + azimuth_scale * azimuth and
// doppler_scale * doppler = -(v_s.x cos(theta) + v_s.y sin(theta)) for a static target.
struct RadarCalibration {
  SensorId sensor;
  SE2 T_vehicle_sensor;            // True mounting.
  double doppler_scale = 1.0;
  double azimuth_scale = 1.0;
};

struct CalibrationErrorOptions {
  double yaw_min_rad = 0.0087, yaw_max_rad = 0.026;  // |yaw error| 0.5-1.5 deg, random sign.
  double position_min_m = 0.02, position_max_m = 0.05;
  double doppler_scale_sigma = 0.005;
  double azimuth_scale_sigma = 0.01;
};

std::vector<RadarCalibration> DrawTrueCalibration(const VehicleModel& vehicle,
                                                  const CalibrationErrorOptions& options,
                                                  uint64_t seed);

}  // namespace rl::sim
