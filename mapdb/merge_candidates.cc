// The fleet merge's candidate steps (mapdb/MERGE.md, "New landmarks from candidates (add)",
// "Candidates of unknown class (radar)"): the classes of radar point candidates, absorption of
// candidates by the landmarks they are, and clustering of open candidates into additions (or
// moves of landmarks that drives missed).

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

namespace {

// A candidate from a row whose columns 0-10 are c.id, c.batch_seq, c.lat_deg, c.lon_deg,
// c.cov_ee_m2, c.cov_en_m2, c.cov_nn_m2, c.num_detections, c.first_seen_unix_s, b.drive_id,
// b.vehicle_id; its covariance with the model error `model_sigma_m` of its class.
ObsRow CandidateRow(const Statement* s, double model_sigma_m) {
  ObsRow o;
  o.id = s->Int(0);
  o.batch_seq = s->Int(1);
  o.position = LatLon{s->Double(2), s->Double(3)};
  o.cov = RecordCov(s, 4, model_sigma_m);
  o.detections = s->Int(7);
  o.first_seen = o.last_seen = s->Double(8);
  o.drive_id = std::string(s->Text(9));
  o.vehicle_id = std::string(s->Text(10));
  return o;
}

}  // namespace

StatusOr<int64_t> Merger::ResolveCandidateClasses() {
  struct Row {
    int64_t id;
    LatLon position;
    int cls;
  };
  auto load = [&](const char* where) -> StatusOr<std::vector<Row>> {
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        std::string("SELECT id, lat_deg, lon_deg, class FROM fleet_candidates WHERE ") + where +
        " ORDER BY id"));
    std::vector<Row> rows;
    RL_RETURN_IF_ERROR(s->ForEachRow([&] {
      rows.push_back({s->Int(0), LatLon{s->Double(1), s->Double(2)}, static_cast<int>(s->Int(3))});
    }));
    return rows;
  };
  RL_ASSIGN_OR_RETURN(const std::vector<Row> unknown,
                      load("change_id IS NULL AND class = -1"));
  if (unknown.empty()) return int64_t{0};
  RL_ASSIGN_OR_RETURN(const std::vector<Row> classified,
                      load("class IN (0, 1, 2) AND (change_id IS NULL OR change_id > 0)"));
  int64_t resolved = 0;
  for (const Row& r : unknown) {
    RL_ASSIGN_OR_RETURN(const std::optional<Landmark> near,
                        NearestActivePointOfAnyClass(r.position, o_.existing_landmark_radius_m));
    int cls = near ? static_cast<int>(near->landmark_class) : kUnknownPointClass;
    if (!near) {
      const LocalEnFrame frame(r.position);
      double best_m = o_.candidate_cluster_radius_m;
      for (const Row& k : classified) {
        const double d = frame.ToEn(k.position).norm();
        if (d <= best_m) {
          best_m = d;
          cls = k.cls;
        }
      }
    }
    if (cls == kUnknownPointClass) continue;
    RL_RETURN_IF_ERROR(SetClass({r.id}, cls));
    ++resolved;
  }
  report_->candidates_classified += resolved;
  return resolved;
}

StatusOr<std::vector<int64_t>> Merger::AbsorbCandidates() {
  if (!o_.fuse_absorbed_candidates) return std::vector<int64_t>{};
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT id, batch_seq, class, lat_deg, lon_deg, cov_ee_m2, cov_en_m2, cov_nn_m2, "
      "num_detections, first_seen_unix_s FROM fleet_candidates WHERE change_id IS NULL "
      "AND class IN (?1, ?2) ORDER BY id"));
  s->Bind(1, static_cast<int64_t>(LandmarkClass::kPole)).Bind(2, static_cast<int64_t>(LandmarkClass::kTree));
  std::vector<ObsRow> rows;
  RL_RETURN_IF_ERROR(s->ForEachRow([&] {
    ObsRow o;
    o.id = s->Int(0);
    o.batch_seq = s->Int(1);
    o.landmark_class = static_cast<int>(s->Int(2));
    o.position = LatLon{s->Double(3), s->Double(4)};
    o.cov = Cov(s, 5);
    o.detections = s->Int(8);
    o.first_seen = o.last_seen = s->Double(9);
    rows.push_back(std::move(o));
  }));
  RL_ASSIGN_OR_RETURN(Statement * ins, c_->Prepare(
      "INSERT INTO fleet_observations (batch_seq, landmark_id, lat_deg, lon_deg, cov_ee_m2, "
      "cov_en_m2, cov_nn_m2, num_detections, first_seen_unix_s, last_seen_unix_s, change_id) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?9, NULL)"));
  std::set<int64_t> touched;
  std::vector<int64_t> absorbed;
  for (const ObsRow& r : rows) {
    RL_ASSIGN_OR_RETURN(const std::optional<Landmark> near,
                        NearestActivePoint(static_cast<LandmarkClass>(r.landmark_class), r.position,
                                           o_.existing_landmark_radius_m));
    if (!near) continue;
    ins->Reset()
        .Bind(1, r.batch_seq)
        .Bind(2, near->id.value())
        .Bind(3, r.position.lat_deg)
        .Bind(4, r.position.lon_deg)
        .Bind(5, r.cov(0, 0))
        .Bind(6, r.cov(0, 1))
        .Bind(7, r.cov(1, 1))
        .Bind(8, r.detections)
        .Bind(9, r.first_seen);
    RL_RETURN_IF_ERROR(ins->Run());
    absorbed.push_back(r.id);
    touched.insert(near->id.value());
  }
  report_->candidates_absorbed += static_cast<int64_t>(absorbed.size());
  RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", absorbed, kAbsorbed));
  return std::vector<int64_t>(touched.begin(), touched.end());
}

Status Merger::MergeCandidates() {
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT c.id, c.batch_seq, c.lat_deg, c.lon_deg, c.cov_ee_m2, c.cov_en_m2, c.cov_nn_m2, "
      "c.num_detections, c.first_seen_unix_s, b.drive_id, b.vehicle_id, c.class "
      "FROM fleet_candidates c JOIN observation_batches b ON b.rowid = c.batch_seq "
      "WHERE c.change_id IS NULL ORDER BY c.id"));
  std::map<int, std::vector<ObsRow>> by_class;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    if (!r) break;
    const int stored_class = static_cast<int>(s->Int(11));
    ObsRow o = CandidateRow(s, o_.model_error.ForStoredClass(stored_class));
    o.landmark_class = stored_class;
    by_class[o.landmark_class].push_back(std::move(o));
  }
  for (auto& [cls_int, rows] : by_class) {
    if (cls_int == kUnknownPointClass) {
      RL_RETURN_IF_ERROR(MergeUnknownCandidates(rows));
      continue;
    }
    const LandmarkClass cls = static_cast<LandmarkClass>(cls_int);
    if (IsLinearClass(cls)) {
      std::vector<int64_t> ids;
      for (const ObsRow& r : rows) ids.push_back(r.id);
      RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", ids, kNotSupported));
      continue;
    }
    RL_RETURN_IF_ERROR(MergeCandidatesOfClass(cls, rows));
  }
  return Status::Ok();
}

Status Merger::MergeCandidatesOfClass(LandmarkClass cls, const std::vector<ObsRow>& rows) {
  // Pending additions of this class.
  struct PendingAdd {
    int64_t id;
    LatLon position;
  };
  std::vector<PendingAdd> pending;
  {
    RL_ASSIGN_OR_RETURN(const std::vector<int64_t> ids, Ints(c_,
        "SELECT id FROM change_proposals WHERE status = 1 AND kind = ?1 ORDER BY id",
        int64_t{proto::v1::CHANGE_KIND_ADD}));
    for (int64_t id : ids) {
      RL_ASSIGN_OR_RETURN(const proto::v1::Change ch, review_rows::Load(c_, id));
      if (ch.after().landmark_class() != ToProto(cls) || ch.after().geometry_wgs84().empty()) {
        continue;
      }
      pending.push_back({id, LatLon{ch.after().geometry_wgs84(0).lat_deg(),
                                    ch.after().geometry_wgs84(0).lon_deg()}});
    }
  }
  std::vector<const ObsRow*> open;
  std::vector<int64_t> absorbed;
  std::map<int64_t, std::vector<int64_t>> attach;  // pending add id -> candidate row ids
  for (const ObsRow& r : rows) {
    const LocalEnFrame frame(r.position);
    RL_ASSIGN_OR_RETURN(const bool near_existing, NearActiveLandmark(cls, r.position, frame));
    if (near_existing) {
      absorbed.push_back(r.id);
      continue;
    }
    bool attached = false;
    for (const PendingAdd& p : pending) {
      if (frame.ToEn(p.position).norm() <= o_.candidate_cluster_radius_m) {
        attach[p.id].push_back(r.id);
        attached = true;
        break;
      }
    }
    if (!attached) open.push_back(&r);
  }
  report_->candidates_absorbed += static_cast<int64_t>(absorbed.size());
  RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", absorbed, kAbsorbed));
  for (const auto& [id, row_ids] : attach) {
    RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", row_ids, id));
    RL_RETURN_IF_ERROR(RebuildAddition(cls, id));
  }
  if (open.empty()) return Status::Ok();
  const LocalEnFrame frame(open[0]->position);
  std::vector<Eigen::Vector2d> points;
  for (const ObsRow* r : open) points.push_back(frame.ToEn(r->position));
  for (const std::vector<int>& cluster : ClusterPoints(points, o_.candidate_cluster_radius_m)) {
    std::vector<const ObsRow*> members;
    for (int i : cluster) members.push_back(open[i]);
    const int drives = DistinctDrives(members);
    if (drives < std::min(o_.min_candidate_drives, o_.min_move_drives)) continue;
    proto::v1::Change change;
    change.set_kind(proto::v1::CHANGE_KIND_ADD);
    change.set_status(proto::v1::CHANGE_STATUS_PENDING);
    std::vector<int64_t> seqs, ids;
    for (const ObsRow* m : members) {
      seqs.push_back(m->batch_seq);
      ids.push_back(m->id);
    }
    RL_RETURN_IF_ERROR(FillAddition(cls, members, &change));
    const LatLon at{change.after().geometry_wgs84(0).lat_deg(), change.after().geometry_wgs84(0).lon_deg()};
    std::set<std::string> cluster_drives;
    for (const ObsRow* m : members) cluster_drives.insert(m->drive_id);
    RL_ASSIGN_OR_RETURN(const std::optional<Landmark> moved, MissedLandmarkNear(cls, at, cluster_drives));
    if (moved && drives >= o_.min_move_drives) {
      RL_RETURN_IF_ERROR(ProposeMoveTo(*moved, members, seqs, ids));
      continue;
    }
    // A new landmark needs more drives than a move (which the misses at the old place back).
    if (drives < o_.min_candidate_drives) continue;
    RL_ASSIGN_OR_RETURN(const int64_t id, Save(0, change, seqs));
    RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", ids, id));
  }
  return Status::Ok();
}

Status Merger::FillAddition(LandmarkClass cls, const std::vector<const ObsRow*>& members,
                            proto::v1::Change* change) {
  const LocalEnFrame frame(members[0]->position);
  const auto [fused, inliers] = FuseMembers(frame, members, o_.fusion);
  Landmark after;
  after.landmark_class = cls;
  after.geometry_wgs84 = {frame.ToLatLon(fused.mean_en_m)};
  after.covariance_en_m2 =
      Floor(DriveLimited(fused.cov_en_m2, inliers, o_.count_drives_not_records), o_.min_sigma_m);
  after.provenance.source = LandmarkSource::kFleet;
  after.provenance.source_id = "fleet:proposal";
  AddEvidence(inliers, &after);
  after.state = LandmarkState::kProposed;
  ToProto(after, change->mutable_after());
  FillEvidence(inliers, 0.0, change->mutable_evidence());
  return Status::Ok();
}

Status Merger::RebuildAddition(LandmarkClass cls, int64_t change_id) {
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT c.id, c.batch_seq, c.lat_deg, c.lon_deg, c.cov_ee_m2, c.cov_en_m2, c.cov_nn_m2, "
      "c.num_detections, c.first_seen_unix_s, b.drive_id, b.vehicle_id "
      "FROM fleet_candidates c JOIN observation_batches b ON b.rowid = c.batch_seq "
      "WHERE c.change_id = ?1 ORDER BY c.id"));
  s->Bind(1, change_id);
  std::vector<ObsRow> rows;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    if (!r) break;
    rows.push_back(CandidateRow(s, o_.model_error.ForStoredClass(static_cast<int>(cls))));
  }
  if (rows.empty()) return Status::Ok();
  std::vector<const ObsRow*> members;
  std::vector<int64_t> seqs;
  for (const ObsRow& r : rows) {
    members.push_back(&r);
    seqs.push_back(r.batch_seq);
  }
  RL_ASSIGN_OR_RETURN(proto::v1::Change change, review_rows::Load(c_, change_id));
  RL_RETURN_IF_ERROR(FillAddition(cls, members, &change));
  RL_ASSIGN_OR_RETURN(const int64_t id, Save(change_id, change, seqs));
  (void)id;
  return Status::Ok();
}

Status Merger::MergeUnknownCandidates(const std::vector<ObsRow>& rows) {
  const LocalEnFrame frame(rows[0].position);
  std::vector<Eigen::Vector2d> points;
  for (const ObsRow& r : rows) points.push_back(frame.ToEn(r.position));
  const int min_drives = std::min(o_.min_move_drives, o_.min_unknown_class_drives);
  for (const std::vector<int>& cluster : ClusterPoints(points, o_.candidate_cluster_radius_m)) {
    std::vector<const ObsRow*> members;
    std::vector<int64_t> seqs, ids;
    std::set<std::string> cluster_drives;
    for (int i : cluster) {
      members.push_back(&rows[i]);
      seqs.push_back(rows[i].batch_seq);
      ids.push_back(rows[i].id);
      cluster_drives.insert(rows[i].drive_id);
    }
    const int drives = static_cast<int>(cluster_drives.size());
    if (drives < min_drives) continue;
    std::vector<PointObservation> obs;
    for (const ObsRow* m : members) obs.push_back({frame.ToEn(m->position), m->cov});
    const LatLon at = frame.ToLatLon(FusePoints(obs, std::nullopt, o_.fusion).mean_en_m);
    std::optional<Landmark> moved;
    double moved_m = 0.0;
    for (LandmarkClass cls : {LandmarkClass::kPole, LandmarkClass::kTree}) {  // Not corners.
      RL_ASSIGN_OR_RETURN(const std::optional<Landmark> l, MissedLandmarkNear(cls, at, cluster_drives));
      if (!l) continue;
      const double d = LocalEnFrame(at).ToEn(l->geometry_wgs84[0]).norm();
      if (!moved || d < moved_m) {
        moved = l;
        moved_m = d;
      }
    }
    if (moved && drives >= o_.min_move_drives) {
      RL_RETURN_IF_ERROR(SetClass(ids, static_cast<int>(moved->landmark_class)));
      RL_RETURN_IF_ERROR(ProposeMoveTo(*moved, members, seqs, ids));
      continue;
    }
    if (!o_.infer_class_from_map || drives < o_.min_unknown_class_drives) continue;
    RL_ASSIGN_OR_RETURN(const PointClassInference inferred, InferClassAt(at));
    if (!inferred.landmark_class) continue;
    proto::v1::Change change;
    change.set_kind(proto::v1::CHANGE_KIND_ADD);
    change.set_status(proto::v1::CHANGE_STATUS_PENDING);
    RL_RETURN_IF_ERROR(FillAddition(*inferred.landmark_class, members, &change));
    change.mutable_after()->set_properties_json("{\"fleet_class\": \"" + inferred.reason + "\"}");
    RL_ASSIGN_OR_RETURN(const int64_t id, Save(0, change, seqs));
    // Its members now carry the class, so later candidates join the addition as classified ones.
    RL_RETURN_IF_ERROR(SetClass(ids, static_cast<int>(*inferred.landmark_class)));
    RL_RETURN_IF_ERROR(SetChangeId(c_, "fleet_candidates", ids, id));
    ++report_->additions_class_inferred;
  }
  return Status::Ok();
}

Status Merger::SetClass(const std::vector<int64_t>& candidate_ids, int cls) {
  RL_ASSIGN_OR_RETURN(Statement * u, c_->Prepare("UPDATE fleet_candidates SET class = ?2 WHERE id = ?1"));
  for (int64_t id : candidate_ids) {
    u->Reset().Bind(1, id).Bind(2, int64_t{cls});
    RL_RETURN_IF_ERROR(u->Run());
  }
  return Status::Ok();
}

}  // namespace rl::mapdb::merge_internal
