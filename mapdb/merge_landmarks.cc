// The fleet merge's landmark steps (mapdb/MERGE.md, "Fusion of associated observations (refine,
// move)", "Moved landmarks from candidates (move)", "Removal from negative evidence (retire)"):
// fusion of a landmark's associated observations into a refinement or move, the persistence of
// landmarks with negative evidence into retirements, and moves proposed from candidate clusters.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "mapdb/landmark_proto.h"
#include "mapdb/merge_internal.h"
#include "mapdb/review_rows.h"
#include "mapdb/sqlite_db.h"

namespace rl::mapdb::merge_internal {

using sqlite::Statement;

Status Merger::MergeLandmark(int64_t landmark_id, std::vector<int64_t>* auto_apply) {
  const StatusOr<Landmark> found = map_.GetLandmark(LandmarkId(landmark_id));
  if (!found.ok() || found->state != LandmarkState::kActive) return Status::Ok();
  const Landmark& lm = *found;
  ++report_->landmarks_examined;
  RL_ASSIGN_OR_RETURN(const auto pending_geom, PendingFor(landmark_id, false));
  RL_ASSIGN_OR_RETURN(std::vector<ObsRow> rows, LoadObservations(landmark_id, lm.landmark_class, pending_geom.first));
  RL_ASSIGN_OR_RETURN(const double last_positive, LastPositive(lm));
  if (!rows.empty() && !IsLinearClass(lm.landmark_class)) {
    RL_RETURN_IF_ERROR(FuseLandmark(lm, rows, pending_geom.first, auto_apply));
  }
  return Persistence(lm, last_positive);
}

StatusOr<std::vector<ObsRow>> Merger::LoadObservations(int64_t landmark_id, LandmarkClass cls,
                                                         int64_t pending_id) {
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT o.id, o.batch_seq, o.lat_deg, o.lon_deg, o.cov_ee_m2, o.cov_en_m2, o.cov_nn_m2, "
      "o.num_detections, o.first_seen_unix_s, o.last_seen_unix_s, b.drive_id, b.vehicle_id "
      "FROM fleet_observations o JOIN observation_batches b ON b.rowid = o.batch_seq "
      "WHERE o.landmark_id = ?1 AND (o.change_id IS NULL OR o.change_id = ?2) ORDER BY o.id"));
  s->Bind(1, landmark_id).Bind(2, pending_id);
  std::vector<ObsRow> rows;
  RL_RETURN_IF_ERROR(s->ForEachRow([&] {
    ObsRow o;
    o.id = s->Int(0);
    o.batch_seq = s->Int(1);
    o.position = LatLon{s->Double(2), s->Double(3)};
    o.cov = RecordCov(s, 4, o_.model_error.ForStoredClass(static_cast<int>(cls)));
    o.detections = s->Int(7);
    o.first_seen = s->Double(8);
    o.last_seen = s->Double(9);
    o.drive_id = std::string(s->Text(10));
    o.vehicle_id = std::string(s->Text(11));
    rows.push_back(std::move(o));
  }));
  return rows;
}

Status Merger::FuseLandmark(const Landmark& lm, const std::vector<ObsRow>& rows, int64_t pending_id,
                            std::vector<int64_t>* auto_apply) {
  const LocalEnFrame frame(lm.geometry_wgs84[0]);
  std::vector<PointObservation> obs;
  for (const ObsRow& r : rows) obs.push_back({frame.ToEn(r.position), r.cov});
  const FusionResult fleet_only = FusePoints(obs, std::nullopt, o_.fusion);
  std::vector<const ObsRow*> inliers;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (fleet_only.weights[i] > 0) inliers.push_back(&rows[i]);
  }
  if (inliers.empty()) return Status::Ok();
  const Eigen::Matrix2d fleet_cov = DriveLimited(fleet_only.cov_en_m2, inliers, o_.count_drives_not_records);
  const double d2 = MahalanobisSquared(fleet_only.mean_en_m, fleet_cov, Eigen::Vector2d::Zero(),
                                       lm.covariance_en_m2);
  const double fleet_offset_m = fleet_only.mean_en_m.norm();
  proto::v1::Change change;
  Eigen::Vector2d proposed;
  Eigen::Matrix2d proposed_cov;
  if (fleet_offset_m >= o_.move_min_offset_m && d2 > o_.move_gate_chi2 &&
      DistinctDrives(inliers) >= o_.min_move_drives) {
    // The map's position is wrong: the fleet's estimate replaces it (the prior is discarded).
    change.set_kind(proto::v1::CHANGE_KIND_MOVE);
    proposed = fleet_only.mean_en_m;
    proposed_cov = fleet_cov;
  } else if (static_cast<int>(inliers.size()) >= o_.min_refine_observations) {
    change.set_kind(proto::v1::CHANGE_KIND_REFINE);
    if (o_.count_drives_not_records) {
      // Two stages: the robust fleet estimate with what its drives know, then the prior.
      std::tie(proposed, proposed_cov) = FuseWithPrior(lm.covariance_en_m2, fleet_only.mean_en_m, fleet_cov);
    } else {
      const FusionResult fused =
          FusePoints(obs, PointObservation{Eigen::Vector2d::Zero(), lm.covariance_en_m2}, o_.fusion);
      proposed = fused.mean_en_m;
      proposed_cov = fused.cov_en_m2;
    }
  } else {
    return Status::Ok();  // Wait for more evidence.
  }
  Landmark after = lm;
  after.geometry_wgs84 = {frame.ToLatLon(proposed)};
  after.covariance_en_m2 = Floor(proposed_cov, o_.min_sigma_m);
  AddEvidence(inliers, &after);
  const double offset_m = proposed.norm();
  change.set_landmark_id(lm.id.value());
  ToProto(lm, change.mutable_before());
  ToProto(after, change.mutable_after());
  FillEvidence(inliers, offset_m, change.mutable_evidence());
  const bool automatic = change.kind() == proto::v1::CHANGE_KIND_REFINE &&
                         offset_m <= o_.auto_apply_max_offset_m;
  change.set_status(automatic ? proto::v1::CHANGE_STATUS_APPROVED
                              : proto::v1::CHANGE_STATUS_PENDING);
  std::vector<int64_t> seqs, row_ids;
  for (const ObsRow& r : rows) {
    seqs.push_back(r.batch_seq);
    row_ids.push_back(r.id);
  }
  RL_ASSIGN_OR_RETURN(const int64_t id, Save(pending_id, change, seqs));
  RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_observations", row_ids, id));
  if (automatic) {
    char comment[128];
    std::snprintf(comment, sizeof(comment), "automatic: refinement of %.3f m <= %.3f m",
                  offset_m, o_.auto_apply_max_offset_m);
    RL_RETURN_IF_ERROR(review_rows::InsertDecision(c_, id, proto::v1::VERDICT_APPROVE,
                                                   o_.author, comment, now_, 0));
    auto_apply->push_back(id);
  }
  return Status::Ok();
}

Status Merger::Persistence(const Landmark& lm, double last_positive) {
  RL_ASSIGN_OR_RETURN(const auto pending, PendingFor(lm.id.value(), true));
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT n.id, n.batch_seq, n.expected_detections, n.last_checked_unix_s, b.drive_id, "
      "b.vehicle_id FROM fleet_negative n JOIN observation_batches b ON b.rowid = n.batch_seq "
      "WHERE n.landmark_id = ?1 AND (n.change_id IS NULL OR n.change_id = ?2) ORDER BY n.id"));
  s->Bind(1, lm.id.value()).Bind(2, pending.first);
  std::vector<MissRecord> misses;
  std::vector<ObsRow> rows;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    if (!r) break;
    if (s->Double(3) <= last_positive) continue;  // Seen since: the miss no longer counts.
    misses.push_back({std::string(s->Text(4)), s->Double(3), s->Double(2)});
    ObsRow row;
    row.id = s->Int(0);
    row.batch_seq = s->Int(1);
    row.first_seen = row.last_seen = s->Double(3);
    row.drive_id = std::string(s->Text(4));
    row.vehicle_id = std::string(s->Text(5));
    rows.push_back(std::move(row));
  }
  const PersistenceResult p = EvaluatePersistence(last_positive, misses, o_.persistence);
  const bool retire = p.p_exists < o_.retire_below_probability &&
                      p.negative_drives >= o_.min_negative_drives &&
                      p.unseen_span_s >= o_.min_unseen_span_s;
  if (!retire) {
    if (pending.first != 0 && p.p_exists >= o_.retire_below_probability) {
      // Seen again: the pending retirement is withdrawn.
      char comment[128];
      std::snprintf(comment, sizeof(comment), "withdrawn: seen again, P(exists) = %.3f",
                    p.p_exists);
      RL_RETURN_IF_ERROR(WithdrawRetirement(pending.first, comment));
    }
    return Status::Ok();
  }
  proto::v1::Change change;
  change.set_kind(proto::v1::CHANGE_KIND_RETIRE);
  change.set_status(proto::v1::CHANGE_STATUS_PENDING);
  change.set_landmark_id(lm.id.value());
  ToProto(lm, change.mutable_before());
  std::vector<const ObsRow*> ptrs;
  std::vector<int64_t> seqs, ids;
  for (const ObsRow& r : rows) {
    ptrs.push_back(&r);
    seqs.push_back(r.batch_seq);
    ids.push_back(r.id);
  }
  FillEvidence(ptrs, 0.0, change.mutable_evidence());
  RL_ASSIGN_OR_RETURN(const int64_t id, Save(pending.first, change, seqs));
  return SetChangeId(c_, "fleet_negative", ids, id);
}

StatusOr<double> Merger::LastPositive(const Landmark& lm) {
  double last = lm.evidence.last_seen.seconds;
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT coalesce(max(last_seen_unix_s), 0) FROM fleet_observations WHERE landmark_id = ?1"));
  s->Bind(1, lm.id.value());
  RL_ASSIGN_OR_RETURN(const bool r, s->Step());
  if (r) last = std::max(last, s->Double(0));
  s->Reset();
  return last;
}

Status Merger::ProposeMoveTo(const Landmark& lm, const std::vector<const ObsRow*>& members,
                             const std::vector<int64_t>& seqs, const std::vector<int64_t>& candidate_ids) {
  const LocalEnFrame frame(lm.geometry_wgs84[0]);
  const auto [fused, inliers] = FuseMembers(frame, members, o_.fusion);
  Landmark after = lm;
  after.geometry_wgs84 = {frame.ToLatLon(fused.mean_en_m)};
  after.covariance_en_m2 =
      Floor(DriveLimited(fused.cov_en_m2, inliers, o_.count_drives_not_records), o_.min_sigma_m);
  // Not AddEvidence: first_seen stays as the map has it.
  std::set<std::string> drives(after.provenance.drive_ids.begin(), after.provenance.drive_ids.end());
  for (const ObsRow* m : inliers) {
    after.evidence.observation_count += m->detections;
    after.evidence.last_seen.seconds = std::max(after.evidence.last_seen.seconds, m->last_seen);
    if (drives.insert(m->drive_id).second) after.provenance.drive_ids.push_back(m->drive_id);
  }
  proto::v1::Change change;
  change.set_kind(proto::v1::CHANGE_KIND_MOVE);
  change.set_status(proto::v1::CHANGE_STATUS_PENDING);
  change.set_landmark_id(lm.id.value());
  ToProto(lm, change.mutable_before());
  ToProto(after, change.mutable_after());
  FillEvidence(inliers, fused.mean_en_m.norm(), change.mutable_evidence());
  RL_ASSIGN_OR_RETURN(const int64_t id, Save(0, change, seqs));
  RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", candidate_ids, id));
  moved_this_pass_.insert(lm.id.value());
  // The misses at the old place are the move's evidence; they do not count against the
  // landmark at its new place.
  RL_ASSIGN_OR_RETURN(const auto retire, PendingFor(lm.id.value(), true));
  {
    RL_ASSIGN_OR_RETURN(Statement * u, c_->Prepare(
        "UPDATE fleet_negative SET change_id = ?1 WHERE landmark_id = ?2 AND "
        "(change_id IS NULL OR change_id = ?3)"));
    u->Reset().Bind(1, id).Bind(2, lm.id.value()).Bind(3, retire.first);
    RL_RETURN_IF_ERROR(u->Run());
  }
  if (retire.first == 0) return Status::Ok();
  return WithdrawRetirement(retire.first, "withdrawn: moved (change " + std::to_string(id) + ")");
}

Status Merger::WithdrawRetirement(int64_t change_id, const std::string& comment) {
  RL_ASSIGN_OR_RETURN(proto::v1::Change change, review_rows::Load(c_, change_id));
  change.set_status(proto::v1::CHANGE_STATUS_REJECTED);
  RL_RETURN_IF_ERROR(review_rows::Update(c_, change, {}));
  RL_RETURN_IF_ERROR(review_rows::InsertDecision(c_, change_id, proto::v1::VERDICT_REJECT, o_.author,
                                                 comment, now_, 0));
  ++report_->proposals_withdrawn;
  return Status::Ok();
}

}  // namespace rl::mapdb::merge_internal
