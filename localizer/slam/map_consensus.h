#pragma once

// Consensus test of map associations (paper Sec. III-A, step 2: map association, and the test
// against wrong associations). Each candidate pair (landmark state -> map landmark) passes the
// individual Mahalanobis gate with the absolute pose uncertainty; with radar alone that
// uncertainty grows to metres between map matches, and the gate then admits many wrong map
// landmarks. Here the pairs of one update, together with the associations the window already
// holds (anchors), must agree on one rigid correction of the window's landmark states in m:
// the correction supported by the most distinct landmarks wins when at least min_support of
// them agree and no clearly different correction is nearly as well supported (a row of
// identical poles, a parked car next to a pole). Only the pairs consistent with that
// correction, with the pose uncertainty no longer in their gate, are associated.
//
// Hypotheses: no correction; the translation of each point pair; the rigid transform of two
// point pairs; a point pair with the rotation of a line pair. Lines (walls, curbs) score by
// their end points' distances across the map line and their angle, so a wall constrains the
// correction across itself and in rotation.

#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/se2.h"
#include "common/segment.h"
#include "common/status.h"

namespace rl::slam {

struct MapConsensusOptions {
  // Distinct landmark states (new pairs and anchors) that must agree on the correction. More:
  // fewer wrong matches, fewer (and later) map matches where the map is sparse.
  int min_support = 3;
  // Added in quadrature to each pair's sigma after the correction: the error of a correction
  // computed from one or two pairs, and the map's model error at long range.
  double slack_m = 0.3;
  double gate_chi2 = 9.21;               // chi2(2 dof) 99 %, after the correction.
  double ambiguity_margin_chi2 = 4.0;    // A query's runner-up map landmark must be this much worse.
  // Best support / support of the best competing correction (one that shares fewer than half
  // of its agreeing pairs, state -> map landmark, with the best), at least. 1.01 refuses ties only: with the
  // few features of a radar window, a competitor with 2 of 3 is common in a street of building
  // corners, and 1.5 refused most updates (slam README).
  double ambiguity_ratio = 1.01;
  double max_length_mismatch_m = 1.0;    // Two-point hypotheses: |map distance - state distance|.
  double line_max_angle_rad = 0.1;       // After the correction.
  double min_point_separation_m = 2.0;   // Two-point hypotheses need their points this far apart.
  int max_seed_pairs = 30;               // Pairs (lowest gate chi2 first) that seed hypotheses.
  Status Validate() const;
};

// A candidate pair in m. Points: a == b for both geometries. Lines: the state's extent end
// points and the map segment.
struct ConsensusPair {
  int query = -1;                        // The caller's landmark state index.
  int target = -1;                       // The caller's map landmark index.
  bool anchor = false;                   // Already associated: supports, is not decided again.
  ObservationKind kind = ObservationKind::kPoint;
  Segment2 state_in_map;
  Segment2 map_geometry;
  double sigma_m = 0.3;                  // State + map, without the pose.
  double gate_chi2 = 0.0;                // The individual gate's, orders the seeds.
};

struct MapConsensus {
  enum class Outcome { kAccepted, kNoCandidates, kTooFewSupport, kAmbiguous };
  Outcome outcome = Outcome::kNoCandidates;
  SE2 correction;                        // p_corrected_in_map = correction * p_in_map.
  int support = 0;                       // Distinct landmark states agreeing (anchors included).
  int runner_up = 0;                     // Support of the best distinct correction.
  // Accepted: one pair index per associated (non-anchor) query, its best consistent target.
  std::vector<int> associated_pairs;
  std::vector<double> associated_chi2;   // After the correction.
};

// max_yaw_rad: corrections rotating more than this are not considered (3 sigma of the heading).
MapConsensus FindMapConsensus(const std::vector<ConsensusPair>& pairs, double max_yaw_rad,
                              const MapConsensusOptions& options);

}  // namespace rl::slam
