#pragma once

// Ego motion: the route becomes a smooth lane path (lane offset, corner rounding), a speed
// profile along it (speed limits, curvature-limited speed a_lat = v^2 * kappa, acceleration
// and deceleration limits, stops at some junctions, slow stop-and-go stretches), and the 100 Hz
// reference motion of the rear-axle origin with a small side slip.

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/se2.h"
#include "localizer/sim/route.h"

namespace rl::sim {

struct PathPoint {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double s_m = 0.0;                // Arc length from the start.
  double heading_rad = 0.0;        // Tangent direction in frame m.
  double curvature_1pm = 0.0;
  double speed_limit_mps = 13.9;
  double lane_offset_m = 0.0;
  double road_width_m = 7.0;
  bool lane_markings = false;
  int road = -1;
};

// A lane path sampled every kPathStepM metres.
class LanePath {
 public:
  static constexpr double kPathStepM = 1.0;
  LanePath() = default;
  explicit LanePath(std::vector<PathPoint> points) : points_(std::move(points)) {}
  const std::vector<PathPoint>& points() const { return points_; }
  double length_m() const { return points_.empty() ? 0.0 : points_.back().s_m; }
  // Interpolated point at arc length s (clamped to the path), and a point offset to the left.
  PathPoint At(double s_m) const;
  Eigen::Vector2d Offset(double s_m, double left_m) const;

 private:
  std::vector<PathPoint> points_;
};

struct MotionOptions {
  double accel_mps2 = 1.5;         // Comfortable acceleration limit.
  double decel_mps2 = 2.0;         // Comfortable braking limit.
  double lateral_accel_mps2 = 2.5; // Curvature-limited speed: v <= sqrt(a_lat / |kappa|).
  double stop_probability = 0.3;   // Chance to stop before a junction (traffic light, give way).
  double stop_min_s = 3.0, stop_max_s = 15.0;
  double min_stop_spacing_m = 80.0; // No two stops closer than this along the route.
  double slow_stretch_per_km = 1.0;  // Stop-and-go stretches (2-4 m/s) per km of route.
  // Side slip of the rear axle: vy = -slip_gain_s * a_lat (outward in a curve). RadarScenes
  // seq. 105 shows vy ~ +0.16 m/s at a_lat ~ -3 m/s^2, i.e. about 0.05 s.
  double slip_gain_s = 0.05;
  double corner_smoothing_m = 6.0; // Half window of the corner-rounding moving average.
  double sample_rate_hz = 100.0;   // Truth rate.
  Status Validate() const;
};

// The reference state of the vehicle frame at one time.
struct VehicleState {
  double t_s = 0.0;
  SE2 T_map_vehicle;
  double vx_mps = 0.0, vy_mps = 0.0, yaw_rate_radps = 0.0;  // Motion of v expressed in v.
  double ax_mps2 = 0.0, ay_mps2 = 0.0;                      // In v.
  double s_m = 0.0;                // Position along the lane path.
  double speed_mps = 0.0;          // Path speed ds/dt.
};

class Trajectory {
 public:
  const LanePath& path() const { return path_; }
  const std::vector<VehicleState>& samples() const { return samples_; }
  // Linear interpolation of the samples (pose on the shorter arc), clamped to the time span.
  VehicleState At(double t_s) const;
  // Arc length of the ego at t, also outside the sampled span (clamped).
  double SAt(double t_s) const { return At(t_s).s_m; }
  // Arc length reached at time t + lead_s along the same speed profile (for the lead car).
  double duration_s() const { return samples_.empty() ? 0.0 : samples_.back().t_s; }

  LanePath path_;
  std::vector<VehicleState> samples_;
};

LanePath BuildLanePath(const std::vector<RoutePoint>& route, double smoothing_m,
                       std::vector<double>* junction_s_m);

StatusOr<Trajectory> PlanTrajectory(const std::vector<RoutePoint>& route, double duration_s,
                                    const MotionOptions& options, uint64_t seed);

}  // namespace rl::sim
