#pragma once

// Data association of the graph (paper Sec. III-A, "local association" and "map association"):
// gated by the Mahalanobis distance, and refusing ambiguous matches. A match a -> b is taken
// only when b is a's best candidate inside the gate, the runner-up is clearly worse (chi2
// margin), and no other a' competes for b within that margin (when targets are exclusive).
// This is what keeps a parked car beside a pole, or a container beside a building wall, from
// being matched when the real landmark is also in view; the post-solve consistency check of
// the localizer catches the rest.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "common/segment.h"
#include "common/status.h"
#include "localizer/slam/slam_types.h"

namespace rl::slam {

struct AssociationOptions {
  double gate_chi2 = 9.21;            // chi2(2 dof) 99 %: larger gates find more, risk more.
  double ambiguity_margin_chi2 = 4.0; // Runner-up must be this much worse (chi2 units).
  double line_max_angle_rad = 0.2;    // Lines must be near parallel.
  double line_extent_margin_m = 5.0;  // A line observation must overlap the landmark's extent +- this.
  Status Validate() const;
};

// A candidate pair with its squared Mahalanobis distance.
struct CandidatePair {
  int a = -1;  // Query (observation, or landmark state).
  int b = -1;  // Target (landmark state, or map landmark).
  double chi2 = std::numeric_limits<double>::infinity();
};

enum class AssociationOutcome { kNoCandidate, kAssociated, kAmbiguous };

struct AssociationDecision {
  AssociationOutcome outcome = AssociationOutcome::kNoCandidate;
  int b = -1;
  double chi2 = std::numeric_limits<double>::infinity();
};

// Decides every query 0..num_queries-1 from all candidate pairs (pairs outside the gate are
// ignored). `exclusive_targets`: a target takes at most one query per call.
std::vector<AssociationDecision> Associate(int num_queries, const std::vector<CandidatePair>& pairs,
                                           bool exclusive_targets, const AssociationOptions& options);

// Squared Mahalanobis distance of two uncertain points.
double PointChi2(const Eigen::Vector2d& a, const Eigen::Matrix2d& cov_a, const Eigen::Vector2d& b,
                 const Eigen::Matrix2d& cov_b);

// Squared distance of a segment (in m) to a line landmark, across the line, in units of
// sigma_m; infinity when not near-parallel or not overlapping the landmark's extent.
double SegmentToLineChi2(const Segment2& segment, const LandmarkState& line, double sigma_m,
                         const AssociationOptions& options);

// Squared distance of a line landmark to a map segment, across the line, with the map segment
// clipped to the landmark's extent; infinity when not near-parallel or not overlapping.
double LineToMapSegmentChi2(const LandmarkState& line, const Segment2& map_segment, double sigma_m,
                            const AssociationOptions& options, Segment2* clipped = nullptr);

// The fraction of a line landmark's extent that `segment` and the segments of `others` that
// continue it cover, each extended by `margin_m` at both ends. A segment of `others` continues
// `segment` when both its end points lie within `collinear_m` of the segment's infinite line:
// a facade of several buildings or a row of containers is one straight wall in the map's parts.
double LineCoverage(const LandmarkState& line, const Segment2& segment, const std::vector<Segment2>& others,
                    double margin_m, double collinear_m);

}  // namespace rl::slam
