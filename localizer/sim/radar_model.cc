#include "localizer/sim/radar_model.h"

#include <algorithm>
#include <cmath>

namespace rl::sim {
namespace {

// A detection candidate before measurement noise.
struct Target {
  Eigen::Vector2d p_map;
  Eigen::Vector2d velocity_map = Eigen::Vector2d::Zero();
  double rcs_dbsm = 0.0;
  bool clutter = false;
};

double RangeFactor(double r, const RadarModelOptions& o) {
  const double q = r / o.range_scale_m;
  return 1.0 / (1.0 + q * q);
}

double Beam(double az, const RadarModelOptions& o) {
  const double q = az / o.beam_sigma_rad;
  return std::exp(-0.5 * q * q);
}

int Binomial(int n, double p, Rng* rng) {
  int k = 0;
  for (int i = 0; i < n; ++i) k += rng->Bernoulli(p) ? 1 : 0;
  return k;
}

Eigen::Vector2d Mirror(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d q = a + (p - a).dot(d) * d;
  return 2.0 * q - p;
}

}  // namespace

Status RadarModelOptions::Validate() const {
  if (!(fan_step_rad > 1e-4 && fan_step_rad < 0.1)) return InvalidArgumentError("radar: fan_step_rad out of range");
  if (!(range_scale_m > 0)) return InvalidArgumentError("radar: range_scale_m must be positive");
  if (!(clutter_per_scan >= 0 && ghost_probability >= 0 && ghost_probability <= 1)) {
    return InvalidArgumentError("radar: clutter/ghost rates must be non-negative");
  }
  return Status::Ok();
}

Eigen::Vector2d SensorVelocity(double vx_mps, double vy_mps, double yaw_rate_radps,
                               const SE2& T_vehicle_sensor) {
  const Eigen::Vector2d v_vehicle(vx_mps - yaw_rate_radps * T_vehicle_sensor.y(),
                                  vy_mps + yaw_rate_radps * T_vehicle_sensor.x());
  return Rotation2(-T_vehicle_sensor.yaw()) * v_vehicle;
}

double AzimuthSigma(double azimuth_rad, const RadarSpec& spec) {
  const double q = std::min(1.0, std::abs(azimuth_rad) / (0.5 * spec.fov_rad));
  return spec.sigma_azimuth_boresight_rad + (spec.sigma_azimuth_edge_rad - spec.sigma_azimuth_boresight_rad) * q * q;
}

SimulatedScan SimulateRadarScan(const Scene& scene, const VehicleState& state,
                                const SensorInfo& nominal, const RadarCalibration& truth,
                                const RadarSpec& spec, const RadarModelOptions& o, Rng* rng) {
  SimulatedScan out;
  out.scan.t = Timestamp(state.t_s);
  out.scan.sensor = nominal.id;
  const double half_fov = 0.5 * nominal.fov_rad.value_or(spec.fov_rad);
  const double max_range = nominal.max_range_m.value_or(spec.max_range_m);
  // Step 1: true sensor pose and velocity.
  const SE2 T_map_sensor = state.T_map_vehicle * truth.T_vehicle_sensor;
  const Eigen::Vector2d origin = T_map_sensor.translation();
  const double sensor_yaw = T_map_sensor.yaw();
  const Eigen::Vector2d v_sensor = SensorVelocity(state.vx_mps, state.vy_mps, state.yaw_rate_radps, truth.T_vehicle_sensor);
  const Eigen::Vector2d v_sensor_map = Rotation2(sensor_yaw) * v_sensor;

  std::vector<Target> targets;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls_seen;  // For ghosts.

  // Step 2: extended surfaces by a ray fan.
  std::vector<RayHit> hits;
  const int num_rays = static_cast<int>(std::floor(2.0 * half_fov / o.fan_step_rad));
  for (int k = 0; k <= num_rays; ++k) {
    const double az = -half_fov + (k + rng->Uniform()) * o.fan_step_rad;
    if (az > half_fov) break;
    const Eigen::Vector2d dir(std::cos(sensor_yaw + az), std::sin(sensor_yaw + az));
    scene.CastThrough(origin, dir, max_range, 3, &hits);
    for (const RayHit& h : hits) {
      if (h.distance_m < o.min_range_m) continue;
      const double c = h.cos_incidence;
      const double p = o.surface_p * h.info->reflectivity *
                       (o.surface_grazing + (1.0 - o.surface_grazing) * std::pow(c, o.surface_incidence_exponent)) *
                       RangeFactor(h.distance_m, o) * Beam(az, o);
      if (!rng->Bernoulli(std::min(1.0, p))) continue;
      Target t;
      t.p_map = h.point_m;
      t.rcs_dbsm = h.info->rcs_dbsm + rng->Normal(0.0, 3.0);
      if (h.surface < 0) t.velocity_map = scene.movers()[-(h.surface + 1)].velocity_m;
      targets.push_back(t);
      if (h.info->kind == SurfaceInfo::Kind::kLandmarkLine && h.info->landmark_class == LandmarkClass::kWall &&
          walls_seen.size() < 64) {
        const auto& line = scene.world().lines[h.info->index].points_m;
        // The segment of the polyline nearest to the hit.
        size_t best = 1;
        double best_d = 1e18;
        for (size_t i = 1; i < line.size(); ++i) {
          const Eigen::Vector2d d = line[i] - line[i - 1];
          const double f = std::clamp((h.point_m - line[i - 1]).dot(d) / std::max(1e-12, d.squaredNorm()), 0.0, 1.0);
          const double dist = (line[i - 1] + f * d - h.point_m).norm();
          if (dist < best_d) {
            best_d = dist;
            best = i;
          }
        }
        walls_seen.emplace_back(line[best - 1], line[best]);
      }
    }
  }

  // Step 3: point landmarks and scatterers with a free line of sight.
  auto in_fov = [&](const Eigen::Vector2d& p, double* range, double* az) {
    const Eigen::Vector2d d = p - origin;
    *range = d.norm();
    *az = WrapAngle(std::atan2(d.y(), d.x()) - sensor_yaw);
    return *range <= max_range && *range >= o.min_range_m && std::abs(*az) <= half_fov;
  };
  std::vector<int> near;
  scene.point_grid().Query(origin, max_range, &near);
  for (int i : near) {
    const PointLandmark& lm = scene.world().points[i];
    double r, az;
    if (!in_fov(lm.position_m, &r, &az)) continue;
    int n_max;
    double p, rcs, spread;
    switch (lm.landmark_class) {
      case LandmarkClass::kTree: n_max = static_cast<int>(o.tree_max_detections); p = o.tree_p; rcs = -5; spread = 0.25; break;
      case LandmarkClass::kCorner: n_max = static_cast<int>(o.corner_max_detections); p = o.corner_p; rcs = 8; spread = 0.05; break;
      default: n_max = static_cast<int>(o.pole_max_detections); p = o.pole_p; rcs = 0; spread = 0.03; break;
    }
    const int n = Binomial(n_max, std::min(1.0, p * RangeFactor(r, o) * Beam(az, o)), rng);
    if (n == 0) continue;
    const Eigen::Vector2d u = (lm.position_m - origin) / r;
    const Eigen::Vector2d surface = lm.position_m - lm.radius_m * u;
    if (scene.Occluded(origin, surface, 0.3)) continue;
    for (int k = 0; k < n; ++k) {
      Target t;
      t.p_map = surface + Eigen::Vector2d(rng->Normal(0.0, spread), rng->Normal(0.0, spread));
      t.rcs_dbsm = rcs + rng->Normal(0.0, 3.0);
      targets.push_back(t);
    }
  }
  scene.scatterer_grid().Query(origin, std::min(max_range, o.scatterer_range_m), &near);
  for (int i : near) {
    const Scatterer& sc = scene.world().scatterers[i];
    double r, az;
    if (!in_fov(sc.position_m, &r, &az)) continue;
    if (!rng->Bernoulli(o.scatterer_p * sc.strength * RangeFactor(r, o) * Beam(az, o))) continue;
    if (scene.Occluded(origin, sc.position_m, 0.2)) continue;
    Target t;
    t.p_map = sc.position_m;
    t.rcs_dbsm = -10.0 + rng->Normal(0.0, 4.0);
    targets.push_back(t);
  }

  // Step 4: multipath ghosts and clutter.
  const size_t num_real = targets.size();
  if (!walls_seen.empty()) {
    for (size_t i = 0; i < num_real; ++i) {
      if (!rng->Bernoulli(o.ghost_probability)) continue;
      const auto& w = walls_seen[rng->UniformInt(static_cast<int>(walls_seen.size()))];
      Target g = targets[i];
      if (g.velocity_map.squaredNorm() > 0) continue;  // Ghosts of static targets only.
      g.p_map = Mirror(g.p_map, w.first, w.second);
      g.rcs_dbsm -= 10.0;
      targets.push_back(g);
    }
  }
  const int num_clutter = rng->Poisson(o.clutter_per_scan);
  for (int k = 0; k < num_clutter; ++k) {
    const double r = o.min_range_m + (max_range - o.min_range_m) * std::pow(rng->Uniform(), 2.0);
    const double az = rng->Uniform(-half_fov, half_fov);
    Target t;
    t.p_map = origin + r * Eigen::Vector2d(std::cos(sensor_yaw + az), std::sin(sensor_yaw + az));
    t.rcs_dbsm = -20.0 + rng->Normal(0.0, 3.0);
    t.clutter = true;
    targets.push_back(t);
  }

  // Step 5: measurement.
  const double speed = v_sensor.norm();
  for (const Target& t : targets) {
    const Eigen::Vector2d d = t.p_map - origin;
    const double r = d.norm();
    const double az_true = WrapAngle(std::atan2(d.y(), d.x()) - sensor_yaw);
    const Eigen::Vector2d u_map = d / std::max(1e-9, r);
    double vr_true = (t.velocity_map - v_sensor_map).dot(u_map);
    if (t.clutter) vr_true = rng->Uniform(-speed - 3.0, speed + 3.0);
    RadarDetection det;
    det.range_m = r + rng->Normal(0.0, spec.sigma_range_m);
    det.azimuth_rad = az_true / truth.azimuth_scale + rng->Normal(0.0, AzimuthSigma(az_true, spec));
    det.doppler_mps = vr_true / truth.doppler_scale + rng->Normal(0.0, spec.sigma_doppler_mps);
    det.rcs_dbsm = std::round(t.rcs_dbsm * 100.0) / 100.0;
    const bool moving = t.clutter || t.velocity_map.norm() > 0.05;
    det.label = moving ? RadarDetection::Label::kMoving : RadarDetection::Label::kStatic;
    // The radar reports only inside its FoV and range.
    if (det.range_m > max_range || det.range_m < o.min_range_m || std::abs(det.azimuth_rad) > half_fov) continue;
    out.scan.detections.push_back(det);
    out.target_in_map.push_back(t.p_map);
    out.clutter.push_back(t.clutter);
  }
  return out;
}

}  // namespace rl::sim
