#pragma once

// Global alignment of point observations to the prior map near a position prior: the pose
// T_map_odom that brings the most observations onto map landmarks of their class, with the
// heading unknown. Initialises the localizer from the first GNSS fix while the vehicle is
// still standing (GNSS alone gives no heading before it has travelled), so that the run is
// covered from its start.
//
// Method: a generalised Hough transform over the heading (yaw_step_rad steps over a full turn)
// and the translation (bins of bin_m): every (observation, map landmark of a matching class
// within the prior radius) pair votes for one translation per heading; a vote counts once per
// map landmark and bin. The best few peaks are refined by iterated nearest-neighbour pairs and
// AlignRigid2D; the best must explain min_inliers distinct map landmarks within
// inlier_distance_m and clearly more than any pose that differs from it (ambiguity_ratio), or
// there is no result (a row of identical poles, a parking lot of containers).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/landmark_class.h"
#include "common/se2.h"
#include "localizer/slam/map_index.h"

namespace rl::slam {

struct MapAlignmentOptions {
  double yaw_step_rad = M_PI / 180.0;        // Finer: slower; coarser: peaks smeared at long range.
  double bin_m = 1.0;                        // Translation bin of the vote.
  double max_range_m = 50.0;                 // Farther observations are left out (yaw step x range).
  double inlier_distance_m = 0.5;
  int min_inliers = 6;                       // Distinct map landmarks explained by the best pose.
  double ambiguity_ratio = 1.5;              // Best / best of the poses farther than below.
  double distinct_distance_m = 2.0;          // Poses this far apart (or distinct_yaw_rad) compete.
  double distinct_yaw_rad = 5.0 * M_PI / 180.0;
  int refine_peaks = 8;
};

// A point observation in the dead-reckoning frame odom, with the map classes it may match.
struct AlignmentObservation {
  Eigen::Vector2d p_in_odom = Eigen::Vector2d::Zero();
  std::vector<LandmarkClass> classes;
};

struct MapAlignment {
  SE2 T_map_odom;
  int inliers = 0;          // Distinct map landmarks within inlier_distance_m.
  int runner_up = 0;        // Inliers of the best pose that differs from it.
  double rms_m = 0.0;       // Of the inlier pairs.
};

// Why an alignment did or did not take (for the run summary).
struct MapAlignmentReport {
  enum class Outcome { kAligned, kTooFewObservations, kNoPeak, kTooFewInliers, kAmbiguous, kOutsidePrior };
  Outcome outcome = Outcome::kTooFewObservations;
  int observations = 0;     // Within max_range_m, with a class.
  int inliers = 0;          // Of the best refined pose (0 before refinement).
  int runner_up = 0;
};
const char* MapAlignmentOutcomeName(MapAlignmentReport::Outcome outcome);

// The vehicle at `vehicle_in_odom` is within prior_radius_m of prior_in_map (e.g. a GNSS fix).
std::optional<MapAlignment> AlignToMap(const std::vector<AlignmentObservation>& observations,
                                       const SE2& vehicle_in_odom, const Eigen::Vector2d& prior_in_map,
                                       double prior_radius_m, const MapIndex& map,
                                       const MapAlignmentOptions& options = {},
                                       MapAlignmentReport* report = nullptr);

}  // namespace rl::slam
