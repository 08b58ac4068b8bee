#include "localizer/sim/traffic.h"

#include <algorithm>
#include <cmath>

#include "localizer/sim/rng.h"

namespace rl::sim {

Traffic Traffic::Plan(const Trajectory& ego, const TrafficOptions& options, uint64_t seed) {
  Traffic traffic;
  traffic.ego_ = &ego;
  traffic.options_ = options;
  Rng rng(seed, 0x74726166ull);
  const double duration = ego.duration_s();
  const double length = ego.path().length_m();
  int next_id = 1;
  auto new_id = [&next_id](const std::string& kind) { return kind + "_" + std::to_string(next_id++); };

  if (options.lead_vehicle) {
    // Present in alternating windows: it turns off and a new one pulls in later.
    double t = rng.Uniform(0.0, 20.0);
    while (t < duration) {
      Actor a{Mode::kLead, new_id("car"), "car", 4.5, 1.8, t, t + rng.Uniform(30.0, 90.0)};
      traffic.actors_.push_back(a);
      t = a.t_end_s + rng.Uniform(30.0, 90.0);
    }
  }
  if (options.oncoming_per_min > 0.0) {
    double t = rng.Uniform(0.0, 10.0);
    while (t < duration) {
      Actor a{Mode::kOncoming, new_id(options.oncoming_kind), options.oncoming_kind,
              options.oncoming_length_m, options.oncoming_width_m, t, 0.0};
      a.speed_mps = options.oncoming_speed_mps * rng.Uniform(0.7, 1.3);
      a.s0_m = ego.SAt(t) + 120.0;
      a.t0_s = t;
      a.t_end_s = t + 240.0 / a.speed_mps;
      traffic.actors_.push_back(a);
      t += rng.Uniform(0.3, 1.7) * 60.0 / options.oncoming_per_min;
    }
  }
  {
    Actor a{Mode::kAlongside, new_id("car"), "car", 4.6, 1.8, 0.0, duration};
    a.phase = rng.Uniform(0.0, 2.0 * M_PI);
    traffic.actors_.push_back(a);
  }
  // Crossings during long ego stops.
  const auto& sm = ego.samples();
  for (size_t k = 0; k < sm.size();) {
    if (sm[k].speed_mps > 1e-3) {
      ++k;
      continue;
    }
    size_t e = k;
    while (e < sm.size() && sm[e].speed_mps <= 1e-3) ++e;
    const double t0 = sm[k].t_s, t1 = sm[e - 1].t_s;
    if (t1 - t0 >= options.min_stop_s && sm[k].s_m > 10.0 && rng.Bernoulli(options.crossing_probability)) {
      Actor a{Mode::kCrossing, new_id(options.crossing_kind), options.crossing_kind,
              options.crossing_length_m, options.crossing_width_m, t0, t1};
      const PathPoint p = ego.path().At(std::min(length, sm[k].s_m + options.crossing_ahead_m + 0.5 * options.crossing_width_m));
      a.point_m = p.position_m;
      const double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
      a.direction_m = side * Eigen::Vector2d(-std::sin(p.heading_rad), std::cos(p.heading_rad));
      a.speed_mps = options.crossing_speed_mps;
      // The middle of the vehicle passes the ego lane at the middle of the stop; it is present
      // while within 30 m of the lane.
      a.t0_s = 0.5 * (t0 + t1);
      const double half = (30.0 + 0.5 * a.length_m) / a.speed_mps;
      a.t_begin_s = a.t0_s - half;
      a.t_end_s = a.t0_s + half;
      traffic.actors_.push_back(a);
    }
    k = e;
  }
  return traffic;
}

void Traffic::At(double t, std::vector<MovingBox>* out) const {
  out->clear();
  const LanePath& path = ego_->path();
  const double length = path.length_m();
  for (const Actor& a : actors_) {
    if (t < a.t_begin_s || t > a.t_end_s) continue;
    MovingBox box;
    box.id = a.id;
    box.kind = a.kind;
    box.length_m = a.length_m;
    box.width_m = a.width_m;
    box.reflectivity = a.mode == Mode::kCrossing   ? options_.crossing_reflectivity
                       : a.mode == Mode::kOncoming ? options_.oncoming_reflectivity
                                                   : 0.8;
    switch (a.mode) {
      case Mode::kLead: {
        const VehicleState future = ego_->At(t + options_.lead_time_s);
        const double s = future.s_m + options_.lead_gap_m;
        if (s >= length) continue;
        const PathPoint p = path.At(s);
        box.T_map_box = SE2(p.position_m, p.heading_rad);
        box.velocity_m = future.speed_mps * Eigen::Vector2d(std::cos(p.heading_rad), std::sin(p.heading_rad));
        break;
      }
      case Mode::kOncoming: {
        const double s = a.s0_m - a.speed_mps * (t - a.t0_s);
        if (s <= 0.0 || s >= length) continue;
        const PathPoint p = path.At(s);
        // Opposite lane, with room for wide vehicles (straddle carriers) next to the ego.
        const double left = std::max({3.0, 2.0 * p.lane_offset_m, 0.5 * a.width_m + 2.1});
        box.T_map_box = SE2(path.Offset(s, left), p.heading_rad + M_PI);
        box.velocity_m = -a.speed_mps * Eigen::Vector2d(std::cos(p.heading_rad), std::sin(p.heading_rad));
        break;
      }
      case Mode::kAlongside: {
        const VehicleState ego = ego_->At(t);
        const double s = ego.s_m + 12.0 * std::sin(2.0 * M_PI * t / 50.0 + a.phase);
        if (s <= 0.0 || s >= length) continue;
        const PathPoint p = path.At(s);
        if (p.road_width_m < options_.alongside_min_road_width_m) continue;
        const double ds_dt = ego.speed_mps + 12.0 * 2.0 * M_PI / 50.0 * std::cos(2.0 * M_PI * t / 50.0 + a.phase);
        if (ds_dt < 0.0) continue;  // Would drive backwards: leave the scene instead.
        box.T_map_box = SE2(path.Offset(s, 3.3), p.heading_rad);
        box.velocity_m = ds_dt * Eigen::Vector2d(std::cos(p.heading_rad), std::sin(p.heading_rad));
        break;
      }
      case Mode::kCrossing: {
        const Eigen::Vector2d c = a.point_m + a.speed_mps * (t - a.t0_s) * a.direction_m;
        box.T_map_box = SE2(c, std::atan2(a.direction_m.y(), a.direction_m.x()));
        box.velocity_m = a.speed_mps * a.direction_m;
        break;
      }
    }
    out->push_back(box);
  }
}

}  // namespace rl::sim
