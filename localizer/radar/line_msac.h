#pragma once

// Sequential line extraction with MSAC (Torr & Zisserman, "MLESAC: A New Robust Estimator with
// Application to Estimating Image Geometry", CVIU 2000: the M-estimator sample consensus whose
// cost truncates the squared residual at the threshold). Step 3 of the paper's radar feature
// detection (Sec. III-C): line-like features (walls, fences, curbs, guard rails) in the points
// that are left after the point features.
//
// Per line: hypotheses from two points sampled close to each other, MSAC cost over all remaining
// points, total-least-squares refinement on the inliers, segments from the inliers' extent
// along the line split at gaps, line-parameter covariance, removal of the inliers; then the
// next line. Optionally, overlapping collinear segments are merged at the end.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/segment.h"
#include "common/status.h"

namespace rl::radar {

struct LineMsacOptions {
  // Truncation of the residual (m): points closer to the line are inliers and the MSAC cost is
  // sum(min(d^2, T^2)). About 2-3 sigma of the perpendicular scatter of wall points; larger
  // merges parallel structures, smaller splits thick walls.
  double inlier_threshold_m = 0.35;
  // Hypothesis pairs are sampled within this distance of each other (m): a radar wall is a local
  // structure, so local pairs find it with far fewer hypotheses than uniform pairs.
  double sample_radius_m = 3.0;
  // Hypotheses per line. With local sampling and 5 % inliers about 100 give a good pair with
  // probability > 0.99.
  int max_hypotheses = 80;
  // Hypotheses are ranked by their cost on this many points (a fixed random subset), the best
  // few are rescored on all points (preemptive scoring; 0 = score every hypothesis on all points).
  int preemptive_subset = 256;
  int preemptive_keep = 8;
  // Refinement rounds (total least squares on the inliers, then new inliers).
  int refinement_rounds = 2;
  // Inliers split into segments where consecutive projections are farther apart (m).
  double max_gap_m = 2.0;
  // A segment needs this many points and this length (m) to be a line feature.
  // (15 points and 4 m: shorter runs are mostly pieces of parked cars and scatterer rows; measured
  // on the simulated city drives, localizer/radar/README.md.)
  int min_points = 15;
  double min_length_m = 4.0;
  // A segment's points must be spread like a line: the perpendicular RMS residual over the
  // along-line standard deviation at most this ratio.
  double max_thickness_ratio = 0.25;
  // A line stands out from its surroundings: the remaining points in the two bands from
  // inlier_threshold_m to 2 * inlier_threshold_m beside the segment may number at most this share
  // of the segment's points. Rejects "lines" drawn through thick clutter (ground returns, rows of
  // parked cars seen from many angles).
  double max_side_band_share = 0.5;
  // Extraction stops after this many lines, or when the best line has fewer than min_points.
  int max_lines = 12;
  // Floor of the per-point perpendicular sigma (m) in the covariance (the sample residual of a
  // few points can be accidentally tiny).
  double min_point_sigma_m = 0.05;
  // Merge segments whose angles differ by at most merge_angle_rad, whose end points lie within
  // inlier_threshold_m of the other's line, and that overlap or leave a gap below max_gap_m.
  bool merge_collinear = true;
  double merge_angle_rad = 0.0524;  // 3 degrees.
  uint32_t seed = 42;               // Runs are reproducible.

  Status Validate() const;
};

// One line feature. The line is n . p = rho with n = (cos phi, sin phi), in the frame of the
// input points.
struct LineSegmentFit {
  Segment2 segment;                  // End points: extent of the inliers' projections.
  double phi_rad = 0.0;              // Normal angle, in (-pi, pi].
  double rho_m = 0.0;                // Signed distance of the line from the origin.
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // Of (phi_rad, rho_m).
  double rms_residual_m = 0.0;       // Perpendicular RMS of the inliers.
  std::vector<int> point_indices;    // Into the input points.
};

struct LineMsacResult {
  std::vector<LineSegmentFit> lines;
  std::vector<int> unused_indices;   // Points in no line.
  int num_hypotheses = 0;            // Work done.
};

// Extracts line segments from `points`. Only the points listed in `candidate_indices` are used
// (all points when it is empty).
LineMsacResult ExtractLines(const std::vector<Eigen::Vector2d>& points,
                            const std::vector<int>& candidate_indices,
                            const LineMsacOptions& options);

// Total-least-squares line through points[indices] with its segment and covariance (the
// refinement step; exposed for tests and merging). Needs at least two distinct points.
LineSegmentFit FitLineSegment(const std::vector<Eigen::Vector2d>& points,
                              const std::vector<int>& indices, double min_point_sigma_m);

}  // namespace rl::radar
