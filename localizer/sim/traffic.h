#pragma once

// Moving traffic around the ego vehicle, planned against the ego trajectory so that it is
// consistent with it (no collisions with the ego): a lead car that follows the ego's own speed
// profile a little earlier (stop-and-go), oncoming vehicles in the opposite lane, a vehicle
// alongside on wide roads, and vehicles (tractor-trailers in the terminal) that cross directly
// in front of the ego while it waits at a junction (the paper's breakdown case, Sec. IV-D).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/se2.h"
#include "localizer/sim/trajectory.h"

namespace rl::sim {

// A moving box at one time: pose of its centre, velocity in frame m, footprint.
struct MovingBox {
  std::string id;
  std::string kind;                // "car", "truck", "tractor_trailer", "straddle_carrier".
  SE2 T_map_box;
  Eigen::Vector2d velocity_m = Eigen::Vector2d::Zero();
  double length_m = 4.5, width_m = 1.8;
  double reflectivity = 0.8;       // Radar detection probability scale of its faces.
};

struct TrafficOptions {
  bool lead_vehicle = true;        // A car ahead in the ego lane, following the ego's profile.
  double lead_time_s = 1.6;        // The lead is where the ego will be this much later...
  double lead_gap_m = 8.5;         // ...plus this gap (centre ahead of the ego rear axle).
  double oncoming_per_min = 5.0;   // Oncoming vehicles per minute.
  double oncoming_speed_mps = 9.0;
  std::string oncoming_kind = "car";
  double oncoming_length_m = 4.5, oncoming_width_m = 1.8;
  double alongside_min_road_width_m = 12.0;  // A vehicle alongside only on wide roads.
  double crossing_probability = 0.3;   // Per ego stop of at least min_stop_s.
  double min_stop_s = 6.0;
  std::string crossing_kind = "car";
  double crossing_length_m = 4.5, crossing_width_m = 1.8, crossing_speed_mps = 5.0;
  double crossing_ahead_m = 9.0;   // Distance of the crossing line ahead of the ego rear axle.
  double crossing_reflectivity = 0.8;  // A tractor-trailer's flat sides reflect more than a car.
  double oncoming_reflectivity = 0.8;
};

class Traffic {
 public:
  static Traffic Plan(const Trajectory& ego, const TrafficOptions& options, uint64_t seed);
  // The vehicles present at time t.
  void At(double t_s, std::vector<MovingBox>* out) const;
  int num_actors() const { return static_cast<int>(actors_.size()); }

 private:
  enum class Mode { kLead, kOncoming, kAlongside, kCrossing };
  struct Actor {
    Mode mode;
    std::string id, kind;
    double length_m, width_m;
    double t_begin_s, t_end_s;
    double s0_m = 0.0, speed_mps = 0.0, lateral_m = 0.0, t0_s = 0.0, phase = 0.0;
    Eigen::Vector2d point_m = Eigen::Vector2d::Zero(), direction_m = Eigen::Vector2d::UnitX();
  };
  const Trajectory* ego_ = nullptr;
  TrafficOptions options_;
  std::vector<Actor> actors_;
};

}  // namespace rl::sim
