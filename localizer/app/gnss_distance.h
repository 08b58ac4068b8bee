#pragma once

// Distance of a trajectory to the GNSS fixes of its drive, for drives without truth.csv
// (Victoria Park: GPS only). The GNSS is no reference (metres of noise, multipath), so the
// figures bound the agreement, not the error. Single-fix spikes of the receiver (a fix far off
// the straight line between its neighbours, farther than any vehicle manoeuvre between them
// explains) are counted apart: they say nothing about the trajectory. Frames: fixes and poses
// in the drive's local frame m (m).

#include <vector>

#include <Eigen/Core>

#include "common/time.h"
#include "localizer/app/trajectory_drift.h"

namespace rl::app {

struct GnssFixInMap {
  Timestamp t;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
};

struct GnssDistanceOptions {
  Eigen::Vector2d antenna_in_vehicle_m = Eigen::Vector2d::Zero();  // drive.json's GNSS mounting.
  // Poses further apart than this are a gap: fixes inside it are not compared.
  double max_pose_gap_s = 1.0;
  // Spike test of fix k against the chord between fixes k-1 and k+1 (each at most
  // spike_max_neighbour_gap_s away): a spike lies farther from the chord's point at t_k than
  // spike_min_m + 0.5 * spike_max_accel_mps2 * dt_before * dt_after (the largest deviation from
  // constant velocity that this acceleration allows), and farther than that from both neighbours.
  double spike_min_m = 10.0;
  double spike_max_accel_mps2 = 5.0;
  double spike_max_neighbour_gap_s = 10.0;
};

struct GnssDistanceStats {
  int count = 0;
  double median_m = 0.0, p68_m = 0.0, p95_m = 0.0, max_m = 0.0;  // 50th, 68.2nd, 95.4th percentile.
  double max_at_s = 0.0;
};

struct GnssDistance {
  GnssDistanceStats all;               // Every fix within the trajectory's span.
  GnssDistanceStats without_spikes;    // Spike fixes left out.
  std::vector<Timestamp> spikes;       // Times of the spike fixes (within the span).
  std::vector<double> distance_m;      // Per compared fix, in the order of `times`.
  std::vector<Timestamp> times;
};

// Fixes whose time lies within the trajectory's span (and outside gaps of it) are compared with
// the antenna position of the pose interpolated at the fix time.
GnssDistance EvaluateGnssDistance(const std::vector<TimedPose>& trajectory, const std::vector<GnssFixInMap>& fixes,
                                  const GnssDistanceOptions& options = {});

// Whether fix k is a single-fix spike (above); false for the first and last fix.
bool IsGnssSpike(const std::vector<GnssFixInMap>& fixes, size_t k, const GnssDistanceOptions& options);

}  // namespace rl::app
