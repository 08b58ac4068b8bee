#include "localizer/sim/other_sensors.h"

#include <algorithm>
#include <cmath>

namespace rl::sim {
namespace {

Eigen::Vector2d Noisy(const Eigen::Vector2d& p, double sigma, Rng* rng) {
  return p + Eigen::Vector2d(rng->Normal(0.0, sigma), rng->Normal(0.0, sigma));
}

// Clips segment a-b to the convex polygon (counter-clockwise) by Cyrus-Beck. False if empty.
bool ClipToConvex(const std::vector<Eigen::Vector2d>& poly, Eigen::Vector2d* a, Eigen::Vector2d* b) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = *b - *a;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    const Eigen::Vector2d n(-e.y(), e.x());  // Inward normal for a CCW polygon.
    const double num = n.dot(*a - poly[i]);
    const double den = n.dot(d);
    if (std::abs(den) < 1e-12) {
      if (num < 0) return false;
      continue;
    }
    const double t = -num / den;
    if (den > 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const Eigen::Vector2d a0 = *a;
  *a = a0 + t0 * d;
  *b = a0 + t1 * d;
  return true;
}

}  // namespace

void SimulateLidarFrame(const Scene& scene, const VehicleState& state, const SensorInfo& lidar,
                        double max_range_m, const LidarOptions& o, Rng* rng,
                        std::vector<LandmarkObservation>* out) {
  const SE2 T_map_lidar = state.T_map_vehicle * lidar.T_vehicle_sensor;
  const SE2 T_vehicle_map = state.T_map_vehicle.Inverse();
  const Eigen::Vector2d origin = T_map_lidar.translation();
  // Points: centre of the landmark, when its facing surface is visible.
  std::vector<int> near;
  scene.point_grid().Query(origin, max_range_m, &near);
  for (int i : near) {
    const PointLandmark& lm = scene.world().points[i];
    const double r = (lm.position_m - origin).norm();
    if (r < 0.5 || !rng->Bernoulli(o.point_detection_p)) continue;
    const Eigen::Vector2d surface = lm.position_m - lm.radius_m * (lm.position_m - origin) / r;
    if (scene.Occluded(origin, surface, 0.3)) continue;
    LandmarkObservation& obs = out->emplace_back();
    obs.t = Timestamp(state.t_s);
    obs.sensor = lidar.id;
    obs.kind = ObservationKind::kPoint;
    obs.p0_in_vehicle = Noisy(T_vehicle_map * lm.position_m, o.sigma_point_m, rng);
    obs.sigma_m = o.sigma_point_m;
    obs.landmark_class = lm.landmark_class;
  }
  // Lines: runs of consecutive rays that hit the same landmark line.
  const int num_rays = static_cast<int>(std::round(2.0 * M_PI / o.fan_step_rad));
  std::vector<RayHit> hits;
  int run_surface = -1, run_count = 0;
  Eigen::Vector2d run_first = Eigen::Vector2d::Zero(), run_last = Eigen::Vector2d::Zero();
  auto flush = [&]() {
    if (run_surface >= 0 && run_count >= o.min_line_rays) {
      const SurfaceInfo& info = scene.surfaces()[run_surface];
      LandmarkObservation& obs = out->emplace_back();
      obs.t = Timestamp(state.t_s);
      obs.sensor = lidar.id;
      obs.kind = ObservationKind::kLine;
      obs.p0_in_vehicle = Noisy(T_vehicle_map * run_first, o.sigma_line_m, rng);
      obs.p1_in_vehicle = Noisy(T_vehicle_map * run_last, o.sigma_line_m, rng);
      obs.sigma_m = o.sigma_line_m;
      obs.landmark_class = info.landmark_class;
    }
    run_surface = -1;
    run_count = 0;
  };
  for (int k = 0; k < num_rays; ++k) {
    const double ang = T_map_lidar.yaw() + k * o.fan_step_rad;
    scene.CastThrough(origin, Eigen::Vector2d(std::cos(ang), std::sin(ang)), max_range_m, 1, &hits);
    int surface = -1;
    if (!hits.empty() && hits[0].surface >= 0 &&
        hits[0].info->kind == SurfaceInfo::Kind::kLandmarkLine) {
      surface = hits[0].surface;
    }
    if (surface != run_surface) {
      flush();
      if (surface >= 0) {
        run_surface = surface;
        run_first = hits[0].point_m;
      }
    }
    if (surface >= 0) {
      run_last = hits[0].point_m;
      ++run_count;
    }
  }
  flush();
}

void SimulateCameraFrame(const World& world, const VehicleState& state, const SensorInfo& camera,
                         double max_range_m, double fov_rad, const CameraOptions& o, Rng* rng,
                         std::vector<LandmarkObservation>* out) {
  const SE2 T_map_camera = state.T_map_vehicle * camera.T_vehicle_sensor;
  const SE2 T_vehicle_map = state.T_map_vehicle.Inverse();
  const double h = 0.5 * fov_rad;
  // The camera's ground view: a triangle from 2 m ahead to max range (counter-clockwise).
  const double far_half = max_range_m * std::tan(h);
  const std::vector<Eigen::Vector2d> view = {
      T_map_camera * Eigen::Vector2d(2.0, -2.0 * std::tan(h)), T_map_camera * Eigen::Vector2d(max_range_m, -far_half),
      T_map_camera * Eigen::Vector2d(max_range_m, far_half), T_map_camera * Eigen::Vector2d(2.0, 2.0 * std::tan(h))};
  const Eigen::Vector2d c = T_map_camera.translation();
  for (const auto& line : world.lines) {
    if (line.landmark_class != LandmarkClass::kLaneMarking) continue;
    for (size_t i = 1; i < line.points_m.size(); ++i) {
      Eigen::Vector2d a = line.points_m[i - 1], b = line.points_m[i];
      if ((a - c).norm() > max_range_m + (b - a).norm() && (b - c).norm() > max_range_m + (b - a).norm()) continue;
      if (!ClipToConvex(view, &a, &b) || (b - a).norm() < o.min_segment_m) continue;
      LandmarkObservation& obs = out->emplace_back();
      obs.t = Timestamp(state.t_s);
      obs.sensor = camera.id;
      obs.kind = ObservationKind::kLine;
      obs.p0_in_vehicle = Noisy(T_vehicle_map * a, o.sigma_m, rng);
      obs.p1_in_vehicle = Noisy(T_vehicle_map * b, o.sigma_m, rng);
      obs.sigma_m = o.sigma_m;
      obs.landmark_class = LandmarkClass::kLaneMarking;
    }
  }
}

void SimulateOdometry(const Trajectory& traj, double duration_s, const OdometryOptions& o,
                      uint64_t seed, std::vector<WheelSample>* wheel, std::vector<ImuSample>* imu) {
  Rng rng(seed, 0x6f646f6dull);
  const double scale = 1.0 + (rng.Bernoulli(0.5) ? 1.0 : -1.0) * o.wheel_scale_error * rng.Uniform(0.5, 1.0);
  const int nw = static_cast<int>(std::floor(duration_s * o.wheel_rate_hz + 1e-9));
  for (int k = 0; k <= nw; ++k) {
    const double t = k / o.wheel_rate_hz;
    const VehicleState s = traj.At(t);
    WheelSample w;
    w.t = Timestamp(t);
    w.speed_mps = s.speed_mps < 1e-3 ? 0.0 : std::max(0.0, scale * s.vx_mps + rng.Normal(0.0, o.wheel_sigma_mps));
    wheel->push_back(w);
  }
  const double bias0 = (rng.Bernoulli(0.5) ? 1.0 : -1.0) * o.gyro_bias_radps;
  GaussMarkov walk(o.gyro_bias_walk_sigma_radps, o.gyro_bias_tau_s);
  walk.Start(&rng);
  const int ni = static_cast<int>(std::floor(duration_s * o.imu_rate_hz + 1e-9));
  for (int k = 0; k <= ni; ++k) {
    const double t = k / o.imu_rate_hz;
    const VehicleState s = traj.At(t);
    ImuSample m;
    m.t = Timestamp(t);
    m.yaw_rate_radps = s.yaw_rate_radps + bias0 + walk.Step(1.0 / o.imu_rate_hz, &rng) +
                       rng.Normal(0.0, o.gyro_sigma_radps);
    m.ax_mps2 = s.ax_mps2 + rng.Normal(0.0, o.accel_sigma_mps2);
    m.ay_mps2 = s.ay_mps2 + rng.Normal(0.0, o.accel_sigma_mps2);
    imu->push_back(m);
  }
}

std::vector<GnssFixLocal> SimulateGnss(const Trajectory& traj, double duration_s,
                                       const SensorInfo& antenna, const GnssOptions& o, uint64_t seed) {
  Rng rng(seed, 0x676e7373ull);
  GaussMarkov ex(o.error_sigma_m, o.error_tau_s), ey(o.error_sigma_m, o.error_tau_s);
  ex.Start(&rng);
  ey.Start(&rng);
  // Multipath episodes: Poisson in time.
  struct Episode { double t0, t1; Eigen::Vector2d offset; };
  std::vector<Episode> episodes;
  if (o.multipath_per_min > 0) {
    double t = rng.Uniform(0.0, 60.0 / o.multipath_per_min);
    while (t < duration_s) {
      const double len = rng.Uniform(o.multipath_min_s, o.multipath_max_s);
      const double mag = rng.Uniform(o.multipath_min_m, o.multipath_max_m), dir = rng.Uniform(-M_PI, M_PI);
      episodes.push_back({t, t + len, mag * Eigen::Vector2d(std::cos(dir), std::sin(dir))});
      t += len - std::log(std::max(1e-12, rng.Uniform())) * 60.0 / o.multipath_per_min;
    }
  }
  std::vector<GnssFixLocal> out;
  const int n = static_cast<int>(std::floor(duration_s * o.rate_hz + 1e-9));
  for (int k = 0; k <= n; ++k) {
    const double t = k / o.rate_hz;
    const VehicleState s = traj.At(t);
    GnssFixLocal f;
    f.t_s = t;
    f.position_m = s.T_map_vehicle * antenna.T_vehicle_sensor.translation() +
                   Eigen::Vector2d(ex.Step(1.0 / o.rate_hz, &rng), ey.Step(1.0 / o.rate_hz, &rng)) +
                   Eigen::Vector2d(rng.Normal(0.0, o.white_sigma_m), rng.Normal(0.0, o.white_sigma_m));
    for (const auto& e : episodes) {
      if (t >= e.t0 && t <= e.t1) f.position_m += e.offset;
    }
    f.sigma_h_m = std::round((o.claimed_sigma_m * rng.Uniform(0.8, 1.2)) * 100.0) / 100.0;
    out.push_back(f);
  }
  return out;
}

}  // namespace rl::sim
