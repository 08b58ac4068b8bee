#include "localizer/sim/drive_simulator.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "localizer/sim/route.h"
#include "localizer/sim/scene.h"

namespace rl::sim {
namespace {

// Rounds to a multiple of q (a power of ten): scaling by the exact integer 1/q keeps the result
// the double nearest to the decimal, so the files print it short.
double Round(double v, double q) {
  const double inv = std::round(1.0 / q);
  return std::round(v * inv) / inv;
}

// Radar outputs are quantised (and the files stay compact): 1 mm, 1e-5 rad, 0.1 mm/s.
void Quantise(RadarScan* scan) {
  for (auto& d : scan->detections) {
    d.range_m = Round(d.range_m, 1e-3);
    d.azimuth_rad = Round(d.azimuth_rad, 1e-5);
    d.doppler_mps = Round(d.doppler_mps, 1e-4);
  }
}

void QuantiseObservation(LandmarkObservation* o) {
  o->p0_in_vehicle = Eigen::Vector2d(Round(o->p0_in_vehicle.x(), 1e-3), Round(o->p0_in_vehicle.y(), 1e-3));
  o->p1_in_vehicle = Eigen::Vector2d(Round(o->p1_in_vehicle.x(), 1e-3), Round(o->p1_in_vehicle.y(), 1e-3));
}

}  // namespace

Status DriveOptions::Validate() const {
  if (!(duration_s > 0.0 && duration_s <= 24 * 3600.0)) {
    return InvalidArgumentError("--duration must be in (0, 86400] s");
  }
  if (!(gnss.rate_hz >= 1.0 && gnss.rate_hz <= 10.0)) return InvalidArgumentError("GNSS rate must be 1-10 Hz");
  RL_RETURN_IF_ERROR(motion.Validate());
  RL_RETURN_IF_ERROR(radar.Validate());
  RL_RETURN_IF_ERROR(map_errors.Validate());
  if (!(route_area_radius_m >= 0.0 && std::isfinite(route_area_radius_m))) {
    return InvalidArgumentError("--route-area-m must be >= 0 m (0: the whole road network)");
  }
  if (route_area_center_m && !route_area_center_m->allFinite()) {
    return InvalidArgumentError("--route-center must be finite");
  }
  return Status::Ok();
}

DriveOptions DefaultDriveOptions(const std::string& scenario, const std::string& vehicle) {
  DriveOptions o;
  o.name = scenario + "-" + vehicle;
  if (vehicle == "truck") {
    o.motion.accel_mps2 = 0.8;
    o.motion.decel_mps2 = 1.5;
    o.motion.lateral_accel_mps2 = 1.5;
    o.motion.corner_smoothing_m = 9.0;
    o.motion.slip_gain_s = 0.07;
  }
  if (scenario == "terminal") {
    // The paper's breakdown case: tractor-trailers crossing in front of the waiting ego.
    o.traffic.crossing_probability = 1.0;
    o.traffic.min_stop_s = 6.0;
    o.traffic.crossing_kind = "tractor_trailer";
    o.traffic.crossing_length_m = 16.5;
    o.traffic.crossing_width_m = 2.55;
    o.traffic.crossing_speed_mps = 3.0;
    o.traffic.crossing_ahead_m = 10.5;
    o.traffic.crossing_reflectivity = 4.0;  // Flat steel sides: a detection on nearly every ray.
    o.traffic.oncoming_reflectivity = 1.2;
    o.traffic.oncoming_kind = "straddle_carrier";
    o.traffic.oncoming_length_m = 9.5;
    o.traffic.oncoming_width_m = 5.0;
    o.traffic.oncoming_per_min = 2.0;
    o.traffic.oncoming_speed_mps = 6.0;
    o.traffic.lead_vehicle = false;
    o.motion.stop_probability = 0.35;
    o.motion.stop_min_s = 8.0;
    o.motion.stop_max_s = 15.0;
    o.gnss.multipath_per_min = 1.5;  // Container stacks reflect as much as houses.
  } else if (scenario == "karlsruhe") {
    o.gnss.multipath_per_min = 0.5;
    o.traffic.oncoming_per_min = 3.0;
  }
  return o;
}

StatusOr<SimulatedDrive> SimulateDrive(World world, const VehicleModel& vehicle, const DriveOptions& o,
                                       const std::function<void(double)>& progress) {
  RL_RETURN_IF_ERROR(o.Validate());
  SimulatedDrive drive;
  // World: prior map and errors first (they change the true world).
  drive.prior_map = ApplyMapErrors(&world, o.map_errors, o.WorldSeed());
  drive.world = std::move(world);
  const World& w = drive.world;

  // Route and ego motion. The route is long enough for the fastest speed over the duration;
  // the trajectory runs 10 s beyond it so that traffic can look ahead.
  double v_max = 0.0;
  for (const auto& r : w.roads) v_max = std::max(v_max, r.speed_limit_mps);
  RouteOptions route_options;
  route_options.seed = o.seed;
  route_options.area_radius_m = o.route_area_radius_m;
  route_options.area_center_m = o.route_area_center_m;
  route_options.min_length_m = (o.duration_s + 20.0) * v_max + 200.0;
  RL_ASSIGN_OR_RETURN(const std::vector<RoutePoint> route, PlanRoute(w, route_options));
  RL_ASSIGN_OR_RETURN(const Trajectory trajectory, PlanTrajectory(route, o.duration_s + 10.0, o.motion, o.seed));
  drive.route_length_m = trajectory.path().length_m();
  const Traffic traffic = Traffic::Plan(trajectory, o.traffic, o.seed);
  drive.num_traffic_actors = traffic.num_actors();

  // drive.json with the nominal mountings.
  drive.info.name = o.name;
  drive.info.origin = w.origin;
  drive.info.vehicle.kind = vehicle.kind;
  drive.info.vehicle.wheelbase_m = vehicle.wheelbase_m;
  drive.info.sensors = vehicle.radars;
  if (o.lidar_enabled) drive.info.sensors.push_back(vehicle.lidar);
  if (o.camera_enabled) drive.info.sensors.push_back(vehicle.camera);
  drive.info.sensors.push_back(vehicle.gnss);
  drive.info.sensors.push_back(vehicle.wheel);
  drive.info.sensors.push_back(vehicle.imu);
  drive.info.map = "map.geojson";
  drive.true_calibration = DrawTrueCalibration(vehicle, o.calibration, o.seed);

  // Truth at 100 Hz.
  for (const auto& s : trajectory.samples()) {
    if (s.t_s > o.duration_s + 1e-9) break;
    drive.truth.push_back({Timestamp(s.t_s), s.T_map_vehicle, s.vx_mps, s.vy_mps, s.yaw_rate_radps});
  }
  drive.distance_driven_m = trajectory.At(o.duration_s).s_m;

  // Sensor events in time order: each radar on its own clock, lidar and camera frames.
  struct Event {
    double t_s;
    int source;  // 0..R-1 radar, R lidar, R+1 camera.
  };
  const int num_radars = static_cast<int>(vehicle.radars.size());
  std::vector<Event> events;
  std::vector<Rng> rngs;
  for (int j = 0; j < num_radars + 2; ++j) rngs.emplace_back(o.seed, 100 + j);
  for (int j = 0; j < num_radars; ++j) {
    Rng clock(o.seed, 200 + j);
    const double rate = clock.Uniform(vehicle.radar_spec.min_rate_hz, vehicle.radar_spec.max_rate_hz);
    const double phase = clock.Uniform(0.0, 1.0 / rate);
    for (int k = 0;; ++k) {
      const double t = Round(phase + k / rate + clock.Normal(0.0, o.scan_jitter_s), 1e-6);
      if (t > o.duration_s) break;
      if (t >= 0.0) events.push_back({t, j});
    }
  }
  if (o.lidar_enabled) {
    for (int k = 0; k / o.lidar.rate_hz <= o.duration_s; ++k) events.push_back({Round(k / o.lidar.rate_hz + 0.013, 1e-6), num_radars});
  }
  if (o.camera_enabled) {
    for (int k = 0; k / o.camera.rate_hz <= o.duration_s; ++k) events.push_back({Round(k / o.camera.rate_hz + 0.041, 1e-6), num_radars + 1});
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.source < b.source);
  });

  Scene scene(w);
  std::vector<MovingBox> movers;
  const size_t report_every = std::max<size_t>(1, events.size() / 50);
  for (size_t e = 0; e < events.size(); ++e) {
    const Event& ev = events[e];
    if (ev.t_s > o.duration_s) continue;
    if (progress && e % report_every == 0) progress(static_cast<double>(e) / events.size());
    const VehicleState state = trajectory.At(ev.t_s);
    traffic.At(ev.t_s, &movers);
    scene.SetMovers(movers);
    if (ev.source < num_radars) {
      SimulatedScan s = SimulateRadarScan(scene, state, vehicle.radars[ev.source], drive.true_calibration[ev.source],
                                          vehicle.radar_spec, o.radar, &rngs[ev.source]);
      Quantise(&s.scan);
      drive.radar.push_back(std::move(s.scan));
    } else if (ev.source == num_radars) {
      const size_t first = drive.landmarks.size();
      SimulateLidarFrame(scene, state, vehicle.lidar, vehicle.lidar_max_range_m, o.lidar, &rngs[ev.source], &drive.landmarks);
      for (size_t i = first; i < drive.landmarks.size(); ++i) QuantiseObservation(&drive.landmarks[i]);
    } else {
      const size_t first = drive.landmarks.size();
      SimulateCameraFrame(w, state, vehicle.camera, vehicle.camera_max_range_m, vehicle.camera_fov_rad, o.camera,
                          &rngs[ev.source], &drive.landmarks);
      for (size_t i = first; i < drive.landmarks.size(); ++i) QuantiseObservation(&drive.landmarks[i]);
    }
  }
  SimulateOdometry(trajectory, o.duration_s, o.odometry, o.seed, &drive.wheel, &drive.imu);
  for (auto& wsm : drive.wheel) wsm.speed_mps = Round(wsm.speed_mps, 1e-4);
  for (auto& m : drive.imu) {
    m.yaw_rate_radps = Round(m.yaw_rate_radps, 1e-6);
    m.ax_mps2 = Round(*m.ax_mps2, 1e-4);
    m.ay_mps2 = Round(*m.ay_mps2, 1e-4);
  }
  drive.gnss = SimulateGnss(trajectory, o.duration_s, vehicle.gnss, o.gnss, o.seed);
  if (progress) progress(1.0);
  return drive;
}

}  // namespace rl::sim
