#pragma once

// Internal to mapdb's fleet merge (not installed, not included outside mapdb/merge*.cc): the
// record rows, the helpers shared by the merge's parts and the Merger that runs one transaction's
// worth of a pass (mapdb/MERGE.md, "Data flow"). Its members are defined by part:
//   merge.cc             cursors, the change rows (Save, PendingFor), RunMerge's driver
//   merge_landmarks.cc   fusion of associated observations, persistence, moves
//   merge_candidates.cc  candidate classes, absorption, clustering into additions
//   merge_queries.cc     the spatial and class queries against the map

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/status.h"
#include "mapdb/map_store.h"
#include "mapdb/merge.h"
#include "mapdb/merge_math.h"
#include "mapdb/sqlite_db.h"
#include "proto/review.pb.h"

namespace rl::mapdb::merge_internal {

constexpr int64_t kAbsorbed = -1;      // Candidate matched an existing landmark.
constexpr int64_t kNotSupported = -2;  // Candidate of a linear class (not proposed, see README).

// One fleet record as the merge uses it: an associated observation, a negative-evidence row or
// a candidate, with the drive and vehicle of its batch.
struct ObsRow {
  int64_t id = 0;
  int64_t batch_seq = 0;
  LatLon position;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  int64_t detections = 0;
  double first_seen = 0, last_seen = 0;
  std::string drive_id, vehicle_id;
  int landmark_class = 0;  // Candidates only.
};

// The 2x2 covariance stored in columns col, col + 1, col + 2 (ee, en, nn; m^2).
Eigen::Matrix2d Cov(const sqlite::Statement* s, int col);

// A record's covariance as the fusion uses it: the reported one (estimate + pose) plus the model
// error of its class that the vehicles' estimates do not state (MergeOptions::model_error).
Eigen::Matrix2d RecordCov(const sqlite::Statement* s, int col, double model_sigma_m);

// `cov` with its eigenvalues raised to at least min_sigma_m^2.
Eigen::Matrix2d Floor(const Eigen::Matrix2d& cov, double min_sigma_m);

// What the fleet knows of a point at most, whatever the number of records (mapdb/MERGE.md, "Drives,
// not records"): the records of one drive share its pose error and the bias of its localization
// against the map, so n records of a drive carry no more of that than one. The floor is the mean
// covariance of the inlier records over the number of distinct drives behind them.
Eigen::Matrix2d DriveLimited(const Eigen::Matrix2d& fused, const std::vector<const ObsRow*>& inliers,
                             bool enabled);

// The prior (map position at the frame's origin, covariance `prior_cov`) fused in information
// form with the fleet's estimate `fleet_en_m` of covariance `fleet_cov`: the refined position.
std::pair<Eigen::Vector2d, Eigen::Matrix2d> FuseWithPrior(const Eigen::Matrix2d& prior_cov,
                                                          const Eigen::Vector2d& fleet_en_m,
                                                          const Eigen::Matrix2d& fleet_cov);

// The robust fusion of `members` (no prior) in `frame`, and the members it kept (weight > 0).
struct MemberFusion {
  FusionResult fused;
  std::vector<const ObsRow*> inliers;
};
MemberFusion FuseMembers(const LocalEnFrame& frame, const std::vector<const ObsRow*>& members,
                         const FusionOptions& options);

// Adds the inliers' detections, times and drives to `after`'s evidence and provenance.
void AddEvidence(const std::vector<const ObsRow*>& inliers, Landmark* after);

// The first column of the rows of `sql` with ?1 bound to `a`.
StatusOr<std::vector<int64_t>> Ints(sqlite::Connection* c, const std::string& sql, int64_t a);

// Links the rows `row_ids` of `table` to change `change_id` (or kAbsorbed, kNotSupported).
Status SetChangeId(sqlite::Connection* c, const char* table, const std::vector<int64_t>& row_ids,
                   int64_t change_id);

void FillEvidence(const std::vector<const ObsRow*>& rows, double offset_m,
                  proto::v1::ChangeEvidence* e);

int DistinctDrives(const std::vector<const ObsRow*>& rows);

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b);

// The steps of one merge pass over one open write transaction of the fleet database `c`;
// RunMerge (merge.cc) makes one per transaction. Map positions WGS84, local work in LocalEnFrame
// (east/north, m), times Unix s.
class Merger {
 public:
  Merger(MapStore& map, sqlite::Connection* c, const MergeOptions& o, double now,
         MergeReport* report)
      : map_(map), c_(c), o_(o), now_(now), report_(report) {}

  // (batches merged so far, batches split into rows so far).
  StatusOr<std::pair<int64_t, int64_t>> Cursors();

  // The landmarks with observations or negative evidence in batches (cursor, last].
  StatusOr<std::vector<int64_t>> Touched(int64_t cursor, int64_t last);

  // Step 1a: open point candidates of unknown class (radar) take the class of the nearest active
  // pole, tree or corner within existing_landmark_radius_m, else of the nearest classified point
  // candidate (open or behind a change) within candidate_cluster_radius_m (MergeOptions,
  // "Point candidates of unknown class"). Returns how many were resolved.
  StatusOr<int64_t> ResolveCandidateClasses();

  // Step 1b: open pole and tree candidates within existing_landmark_radius_m of an active landmark
  // of their class are that landmark, seen by a vehicle that did not associate it (a landmark
  // moved by about a metre lies at the edge of the vehicles' association gate): each becomes an
  // observation of the nearest such landmark (a fleet_observations row with the candidate's
  // batch, position, covariance and detections), so that fusion sees it (move or refine). The
  // candidate is marked absorbed. Corners are only marked: building outlines have vertices closer
  // than the radius, so a corner candidate there may be a vertex the map lacks. Returns the
  // landmarks that got observations.
  StatusOr<std::vector<int64_t>> AbsorbCandidates();

  // MergeLandmark for each of `ids`; refinements to apply without review go to `auto_apply`.
  Status MergeLandmarks(const std::vector<int64_t>& ids, std::vector<int64_t>* auto_apply);

  // Candidates, then the cursor: batches up to `last` are merged.
  Status Finish(int64_t last);

 private:
  // merge.cc: the change rows.

  // Pending change of a landmark of the given kinds, 0 for none.
  StatusOr<std::pair<int64_t, int>> PendingFor(int64_t landmark_id, bool retire);

  // Creates or rewrites change `existing_id` (0: new) and links its batches.
  StatusOr<int64_t> Save(int64_t existing_id, proto::v1::Change change,
                         const std::vector<int64_t>& batch_seqs);

  // merge_landmarks.cc: fusion of associated observations, persistence, moves.

  // Fusion, then persistence, of active landmark `landmark_id`.
  Status MergeLandmark(int64_t landmark_id, std::vector<int64_t>* auto_apply);

  // Its observations not yet used by a change other than `pending_id` (its pending geometry
  // change), with the model error of `cls`.
  StatusOr<std::vector<ObsRow>> LoadObservations(int64_t landmark_id, LandmarkClass cls,
                                                 int64_t pending_id);

  // The observations `rows` fused into a move (the map position is wrong) or a refinement (pending,
  // or approved for `auto_apply` when small), rewriting the pending change `pending_id` if any.
  Status FuseLandmark(const Landmark& lm, const std::vector<ObsRow>& rows, int64_t pending_id,
                      std::vector<int64_t>* auto_apply);

  // The misses since `last_positive` evaluated into a retirement, or a pending one withdrawn.
  Status Persistence(const Landmark& lm, double last_positive);

  // The latest time the fleet or the map's own evidence saw landmark `lm`.
  StatusOr<double> LastPositive(const Landmark& lm);

  // A move of `lm` to the fused position of the candidate cluster `members` (pending review);
  // a pending retirement of `lm` is withdrawn in its favour.
  Status ProposeMoveTo(const Landmark& lm, const std::vector<const ObsRow*>& members,
                       const std::vector<int64_t>& seqs, const std::vector<int64_t>& candidate_ids);

  // Rejects pending retirement `change_id` with `comment` (seen again, or moved).
  Status WithdrawRetirement(int64_t change_id, const std::string& comment);

  // merge_candidates.cc: clustering of open candidates into additions.

  // Open candidates: absorbed by a landmark of their class, attached to a pending addition, or
  // clustered; a cluster seen by enough drives becomes a new addition.
  Status MergeCandidates();

  // Open candidates `rows` of point class `cls`: absorbed, attached to a pending addition, or
  // clustered.
  Status MergeCandidatesOfClass(LandmarkClass cls, const std::vector<ObsRow>& rows);

  // The addition of a `cls` landmark at the fused position of `members` (after and evidence).
  Status FillAddition(LandmarkClass cls, const std::vector<const ObsRow*>& members,
                      proto::v1::Change* change);

  // Change `change_id` rewritten from all the candidates now linked to it.
  Status RebuildAddition(LandmarkClass cls, int64_t change_id);

  // Open point candidates of unknown class that step 1a could not resolve: clustered; a cluster
  // next to a pole or tree drives missed moves it, else (infer_class_from_map) a cluster seen by
  // min_unknown_class_drives drives is an addition of the class the map around it suggests.
  Status MergeUnknownCandidates(const std::vector<ObsRow>& rows);

  // Stores class `cls` (an rl::LandmarkClass) on the candidates.
  Status SetClass(const std::vector<int64_t>& candidate_ids, int cls);

  // merge_queries.cc: the spatial and class queries against the map.

  // The nearest active point landmark of class `cls` within moved_search_radius_m of `p` that
  // drives missed since it was last seen and that has no pending geometry change: where a new
  // cluster stands next to it, it was moved (MergeOptions::moved_search_radius_m).
  StatusOr<std::optional<Landmark>> MissedLandmarkNear(LandmarkClass cls, const LatLon& p,
                                                       const std::set<std::string>& cluster_drives);

  // The map around `p` as InferPointClassFromMap reads it: wall vertices and poles and trees.
  StatusOr<PointClassInference> InferClassAt(const LatLon& p);

  // The nearest active pole, tree or corner within `r_m` of `p`.
  StatusOr<std::optional<Landmark>> NearestActivePointOfAnyClass(const LatLon& p, double r_m);

  // The landmarks of class `cls` in the box of half-width `r_m` around the frame's origin (at most
  // 64; callers test the exact distance).
  StatusOr<LandmarkList> QueryAround(LandmarkClass cls, const LocalEnFrame& frame, double r_m);

  // The nearest active point landmark of class `cls` within `r_m` of `p`.
  StatusOr<std::optional<Landmark>> NearestActivePoint(LandmarkClass cls, const LatLon& p, double r_m);

  // Whether a landmark of class `cls` (point or polyline) lies within existing_landmark_radius_m
  // of `p`, distances in `frame`.
  StatusOr<bool> NearActiveLandmark(LandmarkClass cls, const LatLon& p, const LocalEnFrame& frame);

  std::set<int64_t> moved_this_pass_;  // Landmarks given a move from candidates in this pass.
  MapStore& map_;
  sqlite::Connection* c_;
  const MergeOptions& o_;
  const double now_;
  MergeReport* report_;
};

}  // namespace rl::mapdb::merge_internal
