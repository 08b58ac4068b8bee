#include "localizer/sim/trajectory.h"

#include <algorithm>
#include <cmath>

#include "localizer/sim/rng.h"

namespace rl::sim {
namespace {

// Resamples a polyline every `step` metres; attributes come from the vertex that starts the
// segment.
std::vector<PathPoint> Resample(const std::vector<RoutePoint>& route, double step,
                                std::vector<double>* junction_s) {
  std::vector<PathPoint> out;
  double s = 0.0, next_sample = 0.0;
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    const Eigen::Vector2d a = route[i].position_m, b = route[i + 1].position_m;
    const double len = (b - a).norm();
    if (route[i].junction && junction_s != nullptr) junction_s->push_back(s);
    while (next_sample <= s + len) {
      const double f = len > 0 ? (next_sample - s) / len : 0.0;
      PathPoint p;
      p.position_m = a + f * (b - a);
      p.speed_limit_mps = route[i].speed_limit_mps;
      p.lane_offset_m = route[i].lane_offset_m;
      p.road_width_m = route[i].road_width_m;
      p.lane_markings = route[i].lane_markings;
      p.road = route[i].road;
      out.push_back(p);
      next_sample += step;
    }
    s += len;
  }
  return out;
}

void ComputeGeometry(std::vector<PathPoint>* pts) {
  auto& p = *pts;
  const size_t n = p.size();
  if (n < 2) return;
  p[0].s_m = 0.0;
  for (size_t i = 1; i < n; ++i) p[i].s_m = p[i - 1].s_m + (p[i].position_m - p[i - 1].position_m).norm();
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    const Eigen::Vector2d d = p[b].position_m - p[a].position_m;
    p[i].heading_rad = std::atan2(d.y(), d.x());
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    const double ds = p[b].s_m - p[a].s_m;
    p[i].curvature_1pm = ds > 1e-6 ? WrapAngle(p[b].heading_rad - p[a].heading_rad) / ds : 0.0;
  }
  // Light smoothing of the curvature (finite differences of a 1 m polyline are noisy).
  std::vector<double> k(n);
  for (size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    int cnt = 0;
    for (int d = -2; d <= 2; ++d) {
      const long j = static_cast<long>(i) + d;
      if (j < 0 || j >= static_cast<long>(n)) continue;
      sum += p[j].curvature_1pm;
      ++cnt;
    }
    k[i] = sum / cnt;
  }
  for (size_t i = 0; i < n; ++i) p[i].curvature_1pm = k[i];
}

}  // namespace

Status MotionOptions::Validate() const {
  if (!(accel_mps2 > 0 && decel_mps2 > 0 && lateral_accel_mps2 > 0)) {
    return InvalidArgumentError("motion: acceleration limits must be positive");
  }
  if (!(stop_probability >= 0 && stop_probability <= 1)) {
    return InvalidArgumentError("motion: stop_probability must be in [0, 1]");
  }
  if (!(stop_min_s >= 0 && stop_max_s >= stop_min_s)) {
    return InvalidArgumentError("motion: need 0 <= stop_min_s <= stop_max_s");
  }
  if (!(sample_rate_hz >= 10 && sample_rate_hz <= 1000)) {
    return InvalidArgumentError("motion: sample_rate_hz must be in [10, 1000]");
  }
  return Status::Ok();
}

PathPoint LanePath::At(double s_m) const {
  if (points_.empty()) return PathPoint{};
  if (s_m <= 0.0) return points_.front();
  if (s_m >= points_.back().s_m) return points_.back();
  // Points are about kPathStepM apart: start from the estimate and walk.
  size_t i = std::min(points_.size() - 2, static_cast<size_t>(s_m / kPathStepM));
  while (i > 0 && points_[i].s_m > s_m) --i;
  while (i + 2 < points_.size() && points_[i + 1].s_m < s_m) ++i;
  const PathPoint& a = points_[i];
  const PathPoint& b = points_[i + 1];
  const double f = (b.s_m - a.s_m) > 1e-9 ? (s_m - a.s_m) / (b.s_m - a.s_m) : 0.0;
  PathPoint p = a;
  p.s_m = s_m;
  p.position_m = a.position_m + f * (b.position_m - a.position_m);
  p.heading_rad = a.heading_rad + f * WrapAngle(b.heading_rad - a.heading_rad);
  p.curvature_1pm = a.curvature_1pm + f * (b.curvature_1pm - a.curvature_1pm);
  return p;
}

Eigen::Vector2d LanePath::Offset(double s_m, double left_m) const {
  const PathPoint p = At(s_m);
  return p.position_m + left_m * Eigen::Vector2d(-std::sin(p.heading_rad), std::cos(p.heading_rad));
}

// Drops repeated vertices and vertices where the polyline doubles back on itself (map seams,
// lanelets that meet at an angle): a vehicle cannot follow a cusp.
std::vector<RoutePoint> RemoveCusps(std::vector<RoutePoint> r) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<RoutePoint> out;
    for (size_t i = 0; i < r.size(); ++i) {
      if (!out.empty() && (r[i].position_m - out.back().position_m).norm() < 0.05) continue;
      if (out.size() >= 1 && i + 1 < r.size()) {
        const Eigen::Vector2d in = r[i].position_m - out.back().position_m;
        const Eigen::Vector2d next = r[i + 1].position_m - r[i].position_m;
        if (in.dot(next) < -0.2 * in.norm() * next.norm()) {
          changed = true;
          continue;
        }
      }
      out.push_back(r[i]);
    }
    r = std::move(out);
  }
  return r;
}

LanePath BuildLanePath(const std::vector<RoutePoint>& raw_route, double smoothing_m,
                       std::vector<double>* junction_s_m) {
  const std::vector<RoutePoint> route = RemoveCusps(raw_route);
  std::vector<PathPoint> pts = Resample(route, LanePath::kPathStepM, junction_s_m);
  ComputeGeometry(&pts);
  // Lane offset: keep right of the centreline.
  for (auto& p : pts) {
    const Eigen::Vector2d left(-std::sin(p.heading_rad), std::cos(p.heading_rad));
    p.position_m -= p.lane_offset_m * left;
  }
  // Corner rounding: three passes of a moving average (about a Gaussian of 1.5 * window).
  const int w = std::max(1, static_cast<int>(std::lround(smoothing_m / LanePath::kPathStepM)));
  const long n = static_cast<long>(pts.size());
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<Eigen::Vector2d> smoothed(pts.size());
    for (long i = 0; i < n; ++i) {
      const long half = std::min<long>({w, i, n - 1 - i});
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (long j = i - half; j <= i + half; ++j) sum += pts[j].position_m;
      smoothed[i] = sum / static_cast<double>(2 * half + 1);
    }
    for (long i = 0; i < n; ++i) pts[i].position_m = smoothed[i];
  }
  ComputeGeometry(&pts);
  return LanePath(std::move(pts));
}

VehicleState Trajectory::At(double t_s) const {
  if (samples_.empty()) return VehicleState{};
  if (t_s <= samples_.front().t_s) return samples_.front();
  if (t_s >= samples_.back().t_s) return samples_.back();
  const double dt = samples_[1].t_s - samples_[0].t_s;
  size_t i = std::min(samples_.size() - 2, static_cast<size_t>((t_s - samples_[0].t_s) / dt));
  while (i > 0 && samples_[i].t_s > t_s) --i;
  while (i + 2 < samples_.size() && samples_[i + 1].t_s <= t_s) ++i;
  const VehicleState& a = samples_[i];
  const VehicleState& b = samples_[i + 1];
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  VehicleState s;
  s.t_s = t_s;
  s.T_map_vehicle = Interpolate(a.T_map_vehicle, b.T_map_vehicle, f);
  auto lerp = [f](double x, double y) { return x + f * (y - x); };
  s.vx_mps = lerp(a.vx_mps, b.vx_mps);
  s.vy_mps = lerp(a.vy_mps, b.vy_mps);
  s.yaw_rate_radps = lerp(a.yaw_rate_radps, b.yaw_rate_radps);
  s.ax_mps2 = lerp(a.ax_mps2, b.ax_mps2);
  s.ay_mps2 = lerp(a.ay_mps2, b.ay_mps2);
  s.s_m = lerp(a.s_m, b.s_m);
  s.speed_mps = lerp(a.speed_mps, b.speed_mps);
  return s;
}

StatusOr<Trajectory> PlanTrajectory(const std::vector<RoutePoint>& route, double duration_s,
                                    const MotionOptions& options, uint64_t seed) {
  RL_RETURN_IF_ERROR(options.Validate());
  if (route.size() < 2) return FailedPreconditionError("route has fewer than two points");
  Trajectory traj;
  std::vector<double> junction_s;
  traj.path_ = BuildLanePath(route, options.corner_smoothing_m, &junction_s);
  const auto& pts = traj.path_.points();
  const size_t n = pts.size();
  if (n < 3) return FailedPreconditionError("route is shorter than 3 m");
  Rng rng(seed, 0x6d6f7469ull);

  // Speed limit per path node: road limit, curvature limit, stop-and-go stretches, stops.
  std::vector<double> v_lim(n), dwell(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double k = std::abs(pts[i].curvature_1pm);
    v_lim[i] = std::min(pts[i].speed_limit_mps, k > 1e-6 ? std::sqrt(options.lateral_accel_mps2 / k) : 1e9);
  }
  const double length = pts.back().s_m;
  const int stretches = rng.Poisson(options.slow_stretch_per_km * length / 1000.0);
  for (int k = 0; k < stretches; ++k) {
    const double s0 = rng.Uniform(50.0, std::max(60.0, length)), len = rng.Uniform(40.0, 120.0);
    const double v = rng.Uniform(2.0, 4.0);
    for (size_t i = 0; i < n; ++i) {
      if (pts[i].s_m >= s0 && pts[i].s_m <= s0 + len) v_lim[i] = std::min(v_lim[i], v);
    }
  }
  double last_stop_s = -1e9;
  for (double js : junction_s) {
    if (!rng.Bernoulli(options.stop_probability)) continue;
    const double stop_s = js - 8.0;  // Stop line before the junction.
    if (stop_s < 20.0 || stop_s - last_stop_s < options.min_stop_spacing_m) continue;
    last_stop_s = stop_s;
    const size_t i = std::min(n - 1, static_cast<size_t>(stop_s / LanePath::kPathStepM));
    v_lim[i] = 0.0;
    dwell[i] = rng.Uniform(options.stop_min_s, options.stop_max_s);
  }
  v_lim[0] = 0.0;

  // Forward (acceleration) and backward (braking) passes.
  std::vector<double> v = v_lim;
  for (size_t i = 0; i + 1 < n; ++i) {
    const double ds = pts[i + 1].s_m - pts[i].s_m;
    v[i + 1] = std::min(v[i + 1], std::sqrt(v[i] * v[i] + 2.0 * options.accel_mps2 * ds));
  }
  for (size_t i = n - 1; i > 0; --i) {
    const double ds = pts[i].s_m - pts[i - 1].s_m;
    v[i - 1] = std::min(v[i - 1], std::sqrt(v[i] * v[i] + 2.0 * options.decel_mps2 * ds));
  }
  // Node times: arrival and departure (after a dwell).
  std::vector<double> depart(n);
  double t = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double ds = pts[i].s_m - pts[i - 1].s_m;
      const double vm = 0.5 * (v[i] + v[i - 1]);
      t += vm > 1e-6 ? ds / vm : 0.0;
    }
    if (v[i] < 1e-6) t += dwell[i];
    depart[i] = t;
  }

  // 100 Hz samples of s and speed (constant acceleration between nodes); then the pose.
  const double dt = 1.0 / options.sample_rate_hz;
  const size_t num = static_cast<size_t>(std::floor(duration_s * options.sample_rate_hz + 1e-9)) + 1;
  traj.samples_.reserve(num);
  size_t seg = 0;
  for (size_t k = 0; k < num; ++k) {
    const double tk = static_cast<double>(k) * dt;
    while (seg + 1 < n && depart[seg] + (pts[seg + 1].s_m - pts[seg].s_m) /
                                            std::max(1e-6, 0.5 * (v[seg] + v[seg + 1])) <= tk) {
      ++seg;
    }
    VehicleState st;
    st.t_s = tk;
    if (seg + 1 >= n) {
      st.s_m = pts.back().s_m;  // End of the route: stand still.
    } else if (tk <= depart[seg]) {
      st.s_m = pts[seg].s_m;
      st.speed_mps = v[seg];
    } else {
      const double ds = pts[seg + 1].s_m - pts[seg].s_m;
      const double a = (v[seg + 1] * v[seg + 1] - v[seg] * v[seg]) / (2.0 * ds);
      const double tau = tk - depart[seg];
      st.s_m = std::min(pts[seg + 1].s_m, pts[seg].s_m + v[seg] * tau + 0.5 * a * tau * tau);
      st.speed_mps = std::max(0.0, v[seg] + a * tau);
      st.ax_mps2 = a;
    }
    const PathPoint p = traj.path_.At(st.s_m);
    st.ay_mps2 = st.speed_mps * st.speed_mps * p.curvature_1pm;
    st.vy_mps = -options.slip_gain_s * st.ay_mps2;
    st.vy_mps = std::clamp(st.vy_mps, -0.5 * st.speed_mps, 0.5 * st.speed_mps);
    const double beta = std::atan2(st.vy_mps, std::max(1e-9, st.speed_mps));
    st.vx_mps = std::sqrt(std::max(0.0, st.speed_mps * st.speed_mps - st.vy_mps * st.vy_mps));
    st.T_map_vehicle = SE2(p.position_m, p.heading_rad - (st.speed_mps > 1e-6 ? beta : 0.0));
    traj.samples_.push_back(st);
  }
  // Yaw rate: derivative of the sampled yaw (central differences), consistent with the poses.
  auto& sm = traj.samples_;
  for (size_t k = 0; k < sm.size(); ++k) {
    const size_t a = k == 0 ? 0 : k - 1, b = k + 1 == sm.size() ? k : k + 1;
    if (a == b) continue;
    sm[k].yaw_rate_radps = WrapAngle(sm[b].T_map_vehicle.yaw() - sm[a].T_map_vehicle.yaw()) /
                           (sm[b].t_s - sm[a].t_s);
  }
  return traj;
}

}  // namespace rl::sim
