#pragma once

#include <cstdint>
#include <string>

#include "common/status.h"
#include "mapdb/map_store.h"
#include "mapdb/merge_math.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"

namespace rl::mapdb {

// The error the vehicles' estimates do not state, per axis, m, by class (mapdb/MERGE.md,
// "Covariance honesty"): added in quadrature to the covariance of every associated or candidate
// record before fusion. From the fleet experiment's records against the true world, reported
// sigma 0.030 m per axis and actual rms error per axis 0.084 m (corners), 0.102 m (poles), 0.116 m
// (trees): sqrt(actual^2 - reported^2) = 0.078 / 0.097 / 0.112 m. Without it 28-44 % of the
// records fall outside the 99.9 % gate and the prior map hardly counts. Larger: the prior map and
// the robust loss weigh more; 0: as reported.
struct ModelErrorOptions {
  double pole_m = 0.10;
  double tree_m = 0.11;
  double corner_m = 0.08;
  // Radar point candidates of unknown class: the largest of the point classes.
  double unknown_point_m = 0.11;
  // Walls, fences, curbs, guard rails, lane markings: across the line. Lines are not fused (their
  // records are stored only), so this only enters the candidates' stored covariance; not measured.
  double line_m = 0.08;
  // The same value for every class (the model error before it was set per class: 0.08 m).
  static ModelErrorOptions Uniform(double sigma_m);
  // For a fleet_candidates.class value: an rl::LandmarkClass or kUnknownPointClass.
  double ForStoredClass(int stored_class) const;
};

// Settings of the fleet merge (mapdb/README.md, "Fleet merge").
struct MergeOptions {
  FusionOptions fusion;
  PersistenceOptions persistence;
  // A refinement whose position moves less than this is applied without review.
  double auto_apply_max_offset_m = 0.10;
  // Observations of a landmark (inliers) before a refinement is proposed.
  int min_refine_observations = 2;
  // A landmark is "moved" when the fleet's estimate (observations only) is farther than this
  // from the map position AND inconsistent with it (chi-square gate, 2 dof, 99.9 %).
  double move_min_offset_m = 0.30;
  double move_gate_chi2 = 13.82;
  int min_move_drives = 2;
  // New landmarks: candidates of one class within this radius, from this many distinct drives.
  double candidate_cluster_radius_m = 1.0;
  int min_candidate_drives = 3;
  // A candidate this close to an active landmark of its class is that landmark (an association
  // the vehicle missed), not a new one.
  double existing_landmark_radius_m = 1.0;
  // Such a pole or tree candidate is fused as an observation of that landmark (so that a landmark
  // moved by less than about 1 m, at the edge of the vehicles' association gate, is moved or
  // refined from its candidates). false: it is only marked absorbed.
  bool fuse_absorbed_candidates = true;
  // A new-landmark cluster within this radius of an active landmark of its class that drives
  // missed where the map has it (negative evidence from at least min_moved_negative_drives
  // drives since it was last seen; poles and trees also when none of the cluster's drives
  // associated it) is that landmark moved: a move is proposed instead of an add
  // (and a pending retirement of it withdrawn); such a cluster needs min_move_drives drives, not
  // min_candidate_drives. 0: off. Larger: a truly new landmark next to a vanished one is taken for
  // a move of it.
  double moved_search_radius_m = 3.5;
  int min_moved_negative_drives = 1;
  // Retirement: P(exists) below this, misses from this many drives, spread over this long.
  // min_negative_drives is a floor only: PersistenceOptions::max_drop_per_drive already keeps one
  // drive from retiring anything and sets how many strong-miss drives the probability needs (2).
  double retire_below_probability = 0.05;
  int min_negative_drives = 2;
  double min_unseen_span_s = 3600.0;
  // Model error by class, added in quadrature to every associated and candidate record.
  ModelErrorOptions model_error;
  // Point candidates of unknown class (radar point features, CANDIDATE_KIND_POINT). Each takes
  // the class of the nearest active pole, tree or corner within existing_landmark_radius_m (the
  // map resolves it), else of the nearest classified point candidate within
  // candidate_cluster_radius_m (agreeing lidar or camera candidates); the rest cluster among
  // themselves: a cluster next to a pole or tree that drives missed is a move of it (as for
  // classified candidates; not of corners: building outlines have vertices closer than the search
  // radius, and a radar point on a facade is no move of the nearest one). With
  // infer_class_from_map, a cluster seen by at least min_unknown_class_drives drives is proposed as
  // an addition of the class the map around it suggests (InferPointClassFromMap: a corner at a
  // mapped wall vertex within corner_vertex_radius_m, else the more frequent of pole and tree
  // within class_context_radius_m), named in its properties ("fleet_class"). Off by default: in
  // the fleet experiment 10 of 11 such additions were false, most at parked cars, which radar sees
  // as points as it sees poles (mapdb/MERGE.md); unresolved clusters wait for a classified drive.
  bool infer_class_from_map = false;
  int min_unknown_class_drives = 3;
  double corner_vertex_radius_m = 0.5;
  double class_context_radius_m = 20.0;
  // The fleet's estimate of a point claims at most what its drives know: its covariance is at
  // least the mean record covariance over the number of distinct drives (records of one drive
  // share its pose error and its localization's bias against the map; MRCLAM: 65 records from 5
  // drives claimed 0.02 m and were 0.13 m off), and a refinement fuses the prior map with that
  // estimate (two stages) instead of with every record. false: records count as independent.
  bool count_drives_not_records = true;
  // Floor of a fused landmark's 1-sigma position uncertainty (model error), m.
  double min_sigma_m = 0.02;
  std::string author = "fleet-merge";
  // Transaction sizes of a pass (uploads wait for the fleet connection while one runs).
  int expand_batches_per_transaction = 32;
  int landmarks_per_transaction = 200;
};

struct MergeReport {
  int64_t batches_merged = 0;
  int64_t landmarks_examined = 0;
  int64_t refinements_applied = 0;  // Automatically, below the threshold.
  int64_t proposals_created = 0;    // Pending review.
  int64_t proposals_updated = 0;    // Pending ones that got more evidence.
  int64_t proposals_withdrawn = 0;  // Pending retirements of landmarks seen again.
  int64_t candidates_absorbed = 0;  // Matched an existing landmark.
  int64_t candidates_classified = 0;  // Radar candidates given a class by the map or neighbours.
  int64_t additions_class_inferred = 0;  // Additions whose class the map around them suggested.
  int64_t approved_applied = 0;     // Approved earlier, applied now (recovery).
  Revision revision;                // The map revision after the merge.
};

// One merge pass over the batches stored since the last pass: fuses associated observations
// into refinements or moves, clusters candidates into additions, evaluates the persistence of
// landmarks with negative evidence into retirements; applies small refinements through `review`
// (one MapStore::Apply, one revision), leaves the rest pending. Also applies changes left
// approved by an interrupted approval. Runs in mapserver every --merge-interval-s, or as
// `mapctl merge --db DB`. Not to be run by two processes on one database at once.
StatusOr<MergeReport> RunMerge(MapStore& map, ObservationStore& fleet, ReviewStore& review,
                               const MergeOptions& options, double now_unix_s);

}  // namespace rl::mapdb
