#pragma once

// Corner point features from the line features (an addition to the paper's Sec. III-C, which
// makes point features from OPTICS clusters and line features from MSAC; a building corner is
// where the two meet):
//  1. where two extracted lines meet at an end point of each, at an angle between min_angle_rad
//     and max_angle_rad, their intersection is a point feature;
//  2. a compact OPTICS cluster that passed every test of a point feature but the isolation test
//     (Step 2) and lies at an end point of a line feature is a point feature at its mean.
//
// Why: a corner's own detections sit at the junction of the two walls' detections, so the
// OPTICS cluster of a corner is never isolated and fails the pole test, and MSAC assigns its
// points to the walls. Two wall lines locate the corner better than its few points (the
// intersection of two lines with covariances of a few centimetres); where only one wall is a line
// (the other seen at a grazing angle, or hidden), the compact cluster at the line's end marks it:
// the isolation test exists to reject pieces of walls, and a compact piece at the wall's end is
// the corner reflection (a dihedral at the end of a facade).
//
// Frames: the vehicle frame at the window end (metres), as the line features.

#include <vector>

#include <Eigen/Core>

#include "common/status.h"

namespace rl::radar {

struct RadarFeature;

struct CornerFeatureOptions {
  bool enabled = true;
  // Angle between the two lines: a corner of a building is a right angle in most cities; 60-120
  // degrees keep the oblique corners of street blocks and reject nearly parallel lines, whose
  // intersection is ill-conditioned (at 30 degrees a 1 cm offset moves it by 4 cm along the line).
  double min_angle_rad = 1.0472;  // 60 degrees.
  double max_angle_rad = 2.0944;  // 120 degrees.
  // The intersection lies within this distance of an end point of each segment (m): walls meet at
  // the corner, so each segment ends there up to the spacing of its last detections; a crossing
  // in the middle of a segment (a T, or a line through a car) is not a corner. Half of the line
  // gap that splits a segment (LineMsacOptions::max_gap_m, 2 m).
  double max_end_gap_m = 1.0;
  // A corner this close to a point feature made already (a cluster at the corner) or to another
  // corner is the same landmark and is not added again (m).
  double min_separation_m = 1.0;
  // Points of the two lines within this distance of the corner are the corner's points (m).
  double points_radius_m = 2.0;
  // Make corners from the clusters that failed only the isolation test (method 2). Off by
  // default: on the simulated city drives (seeds 101-103) these corners match a landmark in only
  // 29-55 % of the cases, about a third of them lie on parked cars, and with them the point
  // precision fell on two of three drives (0.536 -> 0.512, 0.379 -> 0.363; 0.518 -> 0.529) for
  // 0.05-0.08 more recall; the fleet map refinement got worse with them (localizer/radar/
  // README.md). Line-pair corners (method 1) are precise and stay on.
  bool from_clusters = false;
  // Method 2: the cluster mean lies this close to the line (m): a corner is a point of its wall.
  double max_line_offset_m = 0.5;
  // Method 2: the wall ends at its corner. Points within max_line_offset_m of the line, from
  // max_end_gap_m to max_end_gap_m + continuation_length_m beyond the end, may number at most
  // max_continuation_share of the cluster's points: a line that goes on after a short gap is a
  // row of objects (parked cars bumper to bumper, fence posts), and the compact cluster at its
  // interruption is one of the objects.
  double continuation_length_m = 4.0;
  double max_continuation_share = 0.25;
  // Method 2: the cluster is a density peak on the line, not a piece of it: its points number at
  // least min_density_ratio times what the line's mean density (points per metre) puts into the
  // cluster's extent along the line (sqrt(12) times its standard deviation along the line, the
  // extent of a uniform piece). A short piece of a wall is as compact as a pole and fails only
  // the isolation test too, but holds about the line's density (ratio 1); a corner reflection
  // adds its own detections to the wall's.
  double min_density_ratio = 2.0;

  Status Validate() const;
};

// Appends the corner features of the line features in `features` (kLine entries) to it, as
// point features (compatible with corners only): first the intersections of line pairs, then the
// `not_isolated` clusters (point features that failed only the isolation test, most compact
// first) at a line end. positions: the input points that RadarFeature::point_indices index. Only
// corners within max_range_m of the vehicle origin are made; min_sigma_m floors the position
// sigma as for the cluster point features. Returns the number of corners added.
int AppendCornerFeatures(const std::vector<Eigen::Vector2d>& positions,
                         const std::vector<RadarFeature>& not_isolated, const CornerFeatureOptions& options,
                         double max_range_m, double min_sigma_m, std::vector<RadarFeature>* features);

}  // namespace rl::radar
