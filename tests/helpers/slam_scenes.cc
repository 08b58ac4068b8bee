#include "tests/helpers/slam_scenes.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace rl::testing {
namespace {

// Yaw rate of the stadium loop at arc length s (straight, half turn, straight, half turn).
double YawRateAt(double s, const SlamSceneOptions& o) {
  const double turn = M_PI * o.turn_radius_m;
  const double lap = 2.0 * (o.straight_m + turn);
  const double u = std::fmod(s, lap);
  const bool turning = (u >= o.straight_m && u < o.straight_m + turn) || u >= 2.0 * o.straight_m + turn;
  return turning ? o.speed_mps / o.turn_radius_m : 0.0;
}

}  // namespace

SlamScene MakeStadiumScene(const SlamSceneOptions& o) {
  SlamScene scene;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);

  // Truth at 100 Hz: the loop starts at the origin heading east; a left-turning loop.
  const double dt = 0.01;
  SE2 T(0.0, 0.0, 0.0);
  double s = 0.0;
  bool jumped = false;
  for (double t = 0.0; t <= o.duration_s + 1e-9; t += dt) {
    TruthSample ts;
    ts.t = Timestamp(t);
    if (o.jump_at_s && !jumped && t >= *o.jump_at_s) {
      T = SE2(T.translation() + o.jump_m, T.yaw());
      jumped = true;
    }
    ts.T_map_vehicle = T;
    ts.vx_mps = o.speed_mps;
    ts.vy_mps = 0.0;
    ts.yaw_rate_radps = YawRateAt(s, o);
    scene.truth.push_back(ts);
    T = T * SE2::FromTwist(o.speed_mps, 0.0, *ts.yaw_rate_radps, dt);
    s += o.speed_mps * dt;
  }

  // Landmarks: pole rows on both sides of one noise-free lap, walls along the straights.
  const double turn = M_PI * o.turn_radius_m;
  const double lap = 2.0 * (o.straight_m + turn);
  SE2 P(0.0, 0.0, 0.0);
  int pole_id = 0;
  std::mt19937 jitter_rng(o.seed + 1000);  // Apart from `rng`: jitter leaves the noise draws as they were.
  std::uniform_real_distribution<double> jitter(-o.pole_jitter_m, o.pole_jitter_m);
  for (double a = 0.0; a < lap; a += 0.5) {
    if (std::fmod(a, o.pole_spacing_m) < 0.5) {
      for (double side : {-1.0, 1.0}) {
        if (side > 0 && std::fmod(a, 2 * o.pole_spacing_m) < 0.5) continue;  // Fewer inside the loop.
        LocalMapLandmark lm;
        lm.id = "pole_" + std::to_string(pole_id++);
        lm.landmark_class = LandmarkClass::kPole;
        Eigen::Vector2d offset(0.0, side * o.pole_offset_m);
        if (o.pole_jitter_m > 0.0) offset += Eigen::Vector2d(jitter(jitter_rng), jitter(jitter_rng));
        lm.points_m = {P * offset};
        lm.sigma_m = 0.05;
        scene.map.push_back(lm);
      }
    }
    P = P * SE2::FromTwist(1.0, 0.0, YawRateAt(a, o) / o.speed_mps, 0.5);
  }
  if (o.with_lines) {
    const double h = 2.0 * o.turn_radius_m;  // The far straight is at y = 2R.
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls = {
        {{10.0, -o.wall_offset_m}, {o.straight_m - 10.0, -o.wall_offset_m}},
        {{10.0, h + o.wall_offset_m}, {o.straight_m - 10.0, h + o.wall_offset_m}}};
    int k = 0;
    for (const auto& [a, b] : walls) {
      LocalMapLandmark lm;
      lm.id = "wall_" + std::to_string(k++);
      lm.landmark_class = LandmarkClass::kWall;
      lm.points_m = {a, b};
      lm.sigma_m = 0.05;
      scene.map.push_back(lm);
    }
  }

  // Wheel speed (scale error + noise) and IMU yaw rate (bias + noise).
  const int truth_step_wheel = std::max(1, static_cast<int>(std::lround(1.0 / (o.wheel_rate_hz * dt))));
  for (size_t i = 0; i < scene.truth.size(); i += truth_step_wheel) {
    const TruthSample& ts = scene.truth[i];
    slam::TwistSample w;
    w.t = ts.t;
    w.source = slam::MeasurementSource::kWheel;
    w.vx_mps = *ts.vx_mps * (1.0 + o.wheel_scale_error) + o.wheel_sigma_mps * n01(rng);
    scene.twists.push_back(w);
    slam::TwistSample g;
    g.t = ts.t;
    g.source = slam::MeasurementSource::kImu;
    g.yaw_rate_radps = *ts.yaw_rate_radps + o.imu_bias_radps + o.imu_sigma_radps * n01(rng);
    scene.twists.push_back(g);
  }

  // GNSS.
  const int step_gnss = std::max(1, static_cast<int>(std::lround(1.0 / (o.gnss_rate_hz * dt))));
  for (size_t i = 0; i < scene.truth.size(); i += step_gnss) {
    slam::GnssMeasurement g;
    g.t = scene.truth[i].t;
    g.position_in_map = scene.truth[i].T_map_vehicle.translation() +
                        o.gnss_sigma_m * Eigen::Vector2d(n01(rng), n01(rng));
    g.sigma_m = o.gnss_sigma_m;
    scene.gnss.push_back(g);
  }

  // Radar-like observations in the vehicle frame: poles as points, walls as the visible part.
  const int step_obs = std::max(1, static_cast<int>(std::lround(1.0 / (o.observation_rate_hz * dt))));
  for (size_t i = step_obs; i < scene.truth.size(); i += step_obs) {
    const SE2 T_vehicle_map = scene.truth[i].T_map_vehicle.Inverse();
    slam::ObservationBatch batch;
    batch.t = scene.truth[i].t;
    batch.source = slam::MeasurementSource::kRadar;
    for (const LocalMapLandmark& lm : scene.map) {
      if (u01(rng) > o.detection_probability) continue;
      if (lm.points_m.size() == 1) {
        const Eigen::Vector2d p = T_vehicle_map * lm.points_m[0];
        if (p.norm() > o.sensor_range_m) continue;
        slam::Observation obs;
        obs.kind = ObservationKind::kPoint;
        obs.p0_in_vehicle = p + o.point_sigma_m * Eigen::Vector2d(n01(rng), n01(rng));
        obs.sigma_m = o.point_sigma_m;
        batch.observations.push_back(obs);
      } else {
        // Visible part: the wall sampled, points within range.
        const Eigen::Vector2d a = T_vehicle_map * lm.points_m[0], b = T_vehicle_map * lm.points_m[1];
        std::vector<Eigen::Vector2d> visible;
        for (double f = 0.0; f <= 1.0; f += 0.01) {
          const Eigen::Vector2d p = a + f * (b - a);
          if (p.norm() <= 0.75 * o.sensor_range_m) visible.push_back(p);
        }
        if (visible.size() < 5) continue;
        const Eigen::Vector2d nrm = Segment2{a, b}.Normal();
        slam::Observation obs;
        obs.kind = ObservationKind::kLine;
        obs.p0_in_vehicle = visible.front() + o.line_sigma_m * n01(rng) * nrm;
        obs.p1_in_vehicle = visible.back() + o.line_sigma_m * n01(rng) * nrm;
        obs.sigma_m = o.line_sigma_m;
        batch.observations.push_back(obs);
      }
    }
    scene.observations.push_back(batch);
  }
  return scene;
}

SE2 TruthAt(const SlamScene& scene, Timestamp t) {
  const auto& tr = scene.truth;
  if (t <= tr.front().t) return tr.front().T_map_vehicle;
  if (t >= tr.back().t) return tr.back().T_map_vehicle;
  auto it = std::lower_bound(tr.begin(), tr.end(), t, [](const TruthSample& s, Timestamp x) { return s.t < x; });
  const TruthSample& b = *it;
  const TruthSample& a = *(it - 1);
  return Interpolate(a.T_map_vehicle, b.T_map_vehicle, (t - a.t) / (b.t - a.t));
}

SceneRunResult RunScene(const SlamScene& scene, slam::GraphLocalizer* localizer, bool use_gnss,
                        bool use_observations, bool use_twists, double update_rate_hz) {
  // Merge the streams by time; update after each observation batch and on a fixed tick.
  struct Event {
    double t;
    int kind;  // 0 twist, 1 gnss, 2 observations, 3 tick
    size_t index;
  };
  std::vector<Event> events;
  if (use_twists) {
    for (size_t i = 0; i < scene.twists.size(); ++i) events.push_back({scene.twists[i].t.seconds, 0, i});
  }
  if (use_gnss) {
    for (size_t i = 0; i < scene.gnss.size(); ++i) events.push_back({scene.gnss[i].t.seconds, 1, i});
  }
  if (use_observations) {
    for (size_t i = 0; i < scene.observations.size(); ++i) events.push_back({scene.observations[i].t.seconds, 2, i});
  }
  const double t_end = scene.truth.back().t.seconds;
  for (double t = 0.0; t <= t_end; t += 1.0 / update_rate_hz) events.push_back({t + 1e-6, 3, 0});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  SceneRunResult result;
  for (const Event& e : events) {
    if (e.kind == 0) localizer->AddTwist(scene.twists[e.index]);
    if (e.kind == 1) localizer->AddGnss(scene.gnss[e.index]);
    if (e.kind == 2) localizer->AddObservations(scene.observations[e.index]);
    if (e.kind == 3) {
      auto out = localizer->Update(Timestamp(e.t));
      if (!out) continue;
      result.poses.push_back(out->pose);
      result.position_errors_m.push_back(
          (out->pose.T_map_vehicle.translation() - TruthAt(scene, out->pose.t).translation()).norm());
    }
  }
  if (!result.position_errors_m.empty()) {
    std::vector<double> e = result.position_errors_m;
    std::sort(e.begin(), e.end());
    result.max_error_m = e.back();
    result.median_error_m = e[e.size() / 2];
    result.p68_error_m = e[static_cast<size_t>(0.682 * (e.size() - 1))];
  }
  return result;
}

slam::TwistSample StandingStillTwist(Timestamp t) {
  slam::TwistSample w;
  w.t = t;
  w.source = slam::MeasurementSource::kWheel;
  w.vx_mps = 0.0;
  w.yaw_rate_radps = 0.0;
  return w;
}

}  // namespace rl::testing
