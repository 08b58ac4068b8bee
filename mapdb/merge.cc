#include "mapdb/merge.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include <Eigen/Dense>

#include "mapdb/landmark_proto.h"
#include "mapdb/review_rows.h"
#include "mapdb/sqlite_db.h"

namespace rl::mapdb {
namespace {

using sqlite::Connection;
using sqlite::Statement;
using sqlite::Transaction;

constexpr int64_t kAbsorbed = -1;      // Candidate matched an existing landmark.
constexpr int64_t kNotSupported = -2;  // Candidate of a linear class (not proposed, see README).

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

Eigen::Matrix2d Cov(const Statement* s, int col) {
  Eigen::Matrix2d c;
  c << s->Double(col), s->Double(col + 1), s->Double(col + 1), s->Double(col + 2);
  return c;
}

// A record's covariance as the fusion uses it: the reported one (estimate + pose) plus the model
// error of its class that the vehicles' estimates do not state (MergeOptions::model_error).
Eigen::Matrix2d RecordCov(const Statement* s, int col, double model_sigma_m) {
  return Cov(s, col) + model_sigma_m * model_sigma_m * Eigen::Matrix2d::Identity();
}

Eigen::Matrix2d Floor(const Eigen::Matrix2d& cov, double min_sigma_m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  Eigen::Vector2d ev = es.eigenvalues().cwiseMax(min_sigma_m * min_sigma_m);
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

// What the fleet knows of a point at most, whatever the number of records (mapdb/MERGE.md, "Drives,
// not records"): the records of one drive share its pose error and the bias of its localization
// against the map, so n records of a drive carry no more of that than one. The floor is the mean
// covariance of the inlier records over the number of distinct drives behind them.
Eigen::Matrix2d DriveLimited(const Eigen::Matrix2d& fused, const std::vector<const ObsRow*>& inliers,
                             bool enabled) {
  if (!enabled || inliers.empty()) return fused;
  Eigen::Matrix2d mean = Eigen::Matrix2d::Zero();
  std::set<std::string> drives;
  for (const ObsRow* r : inliers) {
    mean += r->cov;
    drives.insert(r->drive_id);
  }
  const Eigen::Matrix2d floor = mean / static_cast<double>(inliers.size()) /
                                static_cast<double>(drives.size());
  // The larger of the two in the Loewner order's sense: whiten by the floor, clamp eigenvalues
  // at 1, transform back.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> fes(floor);
  if (fes.eigenvalues().minCoeff() <= 0.0) return fused;
  const Eigen::Matrix2d half = fes.eigenvectors() * fes.eigenvalues().cwiseSqrt().asDiagonal() *
                               fes.eigenvectors().transpose();
  const Eigen::Matrix2d inv_half = half.inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(inv_half * fused * inv_half);
  const Eigen::Matrix2d clamped = es.eigenvectors() * es.eigenvalues().cwiseMax(1.0).asDiagonal() *
                                  es.eigenvectors().transpose();
  return half * clamped * half;
}

// The prior (map position at the frame's origin, covariance `prior_cov`) fused in information
// form with the fleet's estimate `fleet_en_m` of covariance `fleet_cov`: the refined position.
std::pair<Eigen::Vector2d, Eigen::Matrix2d> FuseWithPrior(const Eigen::Matrix2d& prior_cov,
                                                          const Eigen::Vector2d& fleet_en_m,
                                                          const Eigen::Matrix2d& fleet_cov) {
  const Eigen::Matrix2d info_fleet = fleet_cov.inverse();
  const Eigen::Matrix2d cov = (prior_cov.inverse() + info_fleet).inverse();
  return {cov * info_fleet * fleet_en_m, cov};
}

StatusOr<std::vector<int64_t>> Ints(Connection* c, const std::string& sql, int64_t a) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare(sql));
  s->Bind(1, a);
  std::vector<int64_t> out;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    if (!r) break;
    out.push_back(s->Int(0));
  }
  return out;
}

Status SetChangeId(Connection* c, const char* table, const std::vector<int64_t>& row_ids,
                   int64_t change_id) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare(std::string("UPDATE ") + table +
                                                " SET change_id = ?2 WHERE id = ?1"));
  for (int64_t id : row_ids) {
    s->Reset().Bind(1, id).Bind(2, change_id);
    RL_RETURN_IF_ERROR(s->Run());
  }
  return Status::Ok();
}

void FillEvidence(const std::vector<const ObsRow*>& rows, double offset_m,
                  proto::v1::ChangeEvidence* e) {
  std::set<std::string> drives, vehicles;
  double first = 0, last = 0;
  for (const ObsRow* r : rows) {
    drives.insert(r->drive_id);
    vehicles.insert(r->vehicle_id);
    first = first == 0 ? r->first_seen : std::min(first, r->first_seen);
    last = std::max(last, r->last_seen);
  }
  e->set_observation_count(static_cast<int64_t>(rows.size()));
  e->set_drive_count(static_cast<int>(drives.size()));
  e->set_vehicle_count(static_cast<int>(vehicles.size()));
  e->set_offset_m(offset_m);
  e->set_first_seen_unix_s(first);
  e->set_last_seen_unix_s(last);
}

int DistinctDrives(const std::vector<const ObsRow*>& rows) {
  std::set<std::string> d;
  for (const ObsRow* r : rows) d.insert(r->drive_id);
  return static_cast<int>(d.size());
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

class Merger {
 public:
  Merger(MapStore& map, Connection* c, const MergeOptions& o, double now, MergeReport* report)
      : map_(map), c_(c), o_(o), now_(now), report_(report) {}

  // (batches merged so far, batches split into rows so far).
  StatusOr<std::pair<int64_t, int64_t>> Cursors() {
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        "SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = 'last_batch_seq'), 0), "
        "coalesce((SELECT value FROM fleet_merge_state WHERE key = 'expanded_batch_seq'), 0)"));
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    RL_CHECK(row);
    const std::pair<int64_t, int64_t> out{s->Int(0), s->Int(1)};
    s->Reset();
    return out;
  }

  StatusOr<std::vector<int64_t>> Touched(int64_t cursor, int64_t last) {
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        "SELECT landmark_id FROM fleet_observations WHERE batch_seq > ?1 AND batch_seq <= ?2 "
        "UNION SELECT landmark_id FROM fleet_negative WHERE batch_seq > ?1 AND batch_seq <= ?2 "
        "ORDER BY 1"));
    s->Bind(1, cursor).Bind(2, last);
    std::vector<int64_t> out;
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool r, s->Step());
      if (!r) break;
      out.push_back(s->Int(0));
    }
    return out;
  }

  // Step 1a: open point candidates of unknown class (radar) take the class of the nearest active
  // pole, tree or corner within existing_landmark_radius_m, else of the nearest classified point
  // candidate (open or behind a change) within candidate_cluster_radius_m (MergeOptions,
  // "Point candidates of unknown class"). Returns how many were resolved.
  StatusOr<int64_t> ResolveCandidateClasses() {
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
    RL_ASSIGN_OR_RETURN(Statement * u, c_->Prepare("UPDATE fleet_candidates SET class = ?2 WHERE id = ?1"));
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
      u->Reset().Bind(1, r.id).Bind(2, int64_t{cls});
      RL_RETURN_IF_ERROR(u->Run());
      ++resolved;
    }
    report_->candidates_classified += resolved;
    return resolved;
  }

  // Step 1b: open pole and tree candidates within existing_landmark_radius_m of an active landmark
  // of their class are that landmark, seen by a vehicle that did not associate it (a landmark
  // moved by about a metre lies at the edge of the vehicles' association gate): each becomes an
  // observation of the nearest such landmark (a fleet_observations row with the candidate's
  // batch, position, covariance and detections), so that fusion sees it (move or refine). The
  // candidate is marked absorbed. Corners are only marked: building outlines have vertices closer
  // than the radius, so a corner candidate there may be a vertex the map lacks. Returns the
  // landmarks that got observations.
  StatusOr<std::vector<int64_t>> AbsorbCandidates() {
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

  Status MergeLandmarks(const std::vector<int64_t>& ids, std::vector<int64_t>* auto_apply) {
    for (int64_t id : ids) RL_RETURN_IF_ERROR(MergeLandmark(id, auto_apply));
    return Status::Ok();
  }

  // Candidates, then the cursor: batches up to `last` are merged.
  Status Finish(int64_t last) {
    RL_RETURN_IF_ERROR(MergeCandidates());
    RL_ASSIGN_OR_RETURN(Statement * w, c_->Prepare(
        "INSERT INTO fleet_merge_state (key, value) VALUES ('last_batch_seq', ?1) "
        "ON CONFLICT(key) DO UPDATE SET value = excluded.value"));
    w->Bind(1, last);
    return w->Run();
  }

 private:
  StatusOr<std::vector<ObsRow>> LoadObservations(int64_t landmark_id, LandmarkClass cls, int64_t pending_id) {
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

  // Pending change of a landmark of the given kinds, 0 for none.
  StatusOr<std::pair<int64_t, int>> PendingFor(int64_t landmark_id, bool retire) {
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        "SELECT id, kind FROM change_proposals WHERE landmark_id = ?1 AND status = 1 "
        "AND (kind = 3) = (?2 = 1) ORDER BY id LIMIT 1"));
    s->Bind(1, landmark_id).Bind(2, int64_t{retire ? 1 : 0});
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    std::pair<int64_t, int> out{0, 0};
    if (r) out = {s->Int(0), static_cast<int>(s->Int(1))};
    s->Reset();
    return out;
  }

  // Creates or rewrites change `existing_id` (0: new) and links its batches.
  StatusOr<int64_t> Save(int64_t existing_id, proto::v1::Change change,
                         const std::vector<int64_t>& batch_seqs) {
    if (existing_id != 0) {
      RL_ASSIGN_OR_RETURN(const proto::v1::Change old, review_rows::Load(c_, existing_id));
      change.set_id(existing_id);
      change.set_created_unix_s(old.created_unix_s());
      RL_RETURN_IF_ERROR(review_rows::Update(c_, change, batch_seqs));
      ++report_->proposals_updated;
      return existing_id;
    }
    change.set_created_unix_s(now_);
    RL_ASSIGN_OR_RETURN(const int64_t id, review_rows::Insert(c_, change, batch_seqs));
    if (change.status() == proto::v1::CHANGE_STATUS_PENDING) ++report_->proposals_created;
    return id;
  }

  Status MergeLandmark(int64_t landmark_id, std::vector<int64_t>* auto_apply) {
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

  Status FuseLandmark(const Landmark& lm, const std::vector<ObsRow>& rows, int64_t pending_id,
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
    std::set<std::string> drives(after.provenance.drive_ids.begin(), after.provenance.drive_ids.end());
    for (const ObsRow* r : inliers) {
      after.evidence.observation_count += r->detections;
      if (after.evidence.first_seen.seconds == 0 || r->first_seen < after.evidence.first_seen.seconds) {
        after.evidence.first_seen.seconds = r->first_seen;
      }
      after.evidence.last_seen.seconds = std::max(after.evidence.last_seen.seconds, r->last_seen);
      if (drives.insert(r->drive_id).second) after.provenance.drive_ids.push_back(r->drive_id);
    }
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

  Status Persistence(const Landmark& lm, double last_positive) {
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
        RL_ASSIGN_OR_RETURN(proto::v1::Change change, review_rows::Load(c_, pending.first));
        change.set_status(proto::v1::CHANGE_STATUS_REJECTED);
        RL_RETURN_IF_ERROR(review_rows::Update(c_, change, {}));
        char comment[128];
        std::snprintf(comment, sizeof(comment), "withdrawn: seen again, P(exists) = %.3f",
                      p.p_exists);
        RL_RETURN_IF_ERROR(review_rows::InsertDecision(c_, pending.first,
                                                       proto::v1::VERDICT_REJECT, o_.author,
                                                       comment, now_, 0));
        ++report_->proposals_withdrawn;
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

  // Open candidates: absorbed by a landmark of their class, attached to a pending addition, or
  // clustered; a cluster seen by enough drives becomes a new addition.
  Status MergeCandidates() {
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        "SELECT c.id, c.batch_seq, c.lat_deg, c.lon_deg, c.cov_ee_m2, c.cov_en_m2, c.cov_nn_m2, "
        "c.num_detections, c.first_seen_unix_s, b.drive_id, b.vehicle_id, c.class "
        "FROM fleet_candidates c JOIN observation_batches b ON b.rowid = c.batch_seq "
        "WHERE c.change_id IS NULL ORDER BY c.id"));
    std::map<int, std::vector<ObsRow>> by_class;
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool r, s->Step());
      if (!r) break;
      ObsRow o;
      o.id = s->Int(0);
      o.batch_seq = s->Int(1);
      o.position = LatLon{s->Double(2), s->Double(3)};
      o.landmark_class = static_cast<int>(s->Int(11));
      o.cov = RecordCov(s, 4, o_.model_error.ForStoredClass(o.landmark_class));
      o.detections = s->Int(7);
      o.first_seen = o.last_seen = s->Double(8);
      o.drive_id = std::string(s->Text(9));
      o.vehicle_id = std::string(s->Text(10));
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

  Status MergeCandidatesOfClass(LandmarkClass cls, const std::vector<ObsRow>& rows) {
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

  // The latest time the fleet or the map's own evidence saw landmark `lm`.
  StatusOr<double> LastPositive(const Landmark& lm) {
    double last = lm.evidence.last_seen.seconds;
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        "SELECT coalesce(max(last_seen_unix_s), 0) FROM fleet_observations WHERE landmark_id = ?1"));
    s->Bind(1, lm.id.value());
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    if (r) last = std::max(last, s->Double(0));
    s->Reset();
    return last;
  }

  // The nearest active point landmark of class `cls` within moved_search_radius_m of `p` that
  // drives missed since it was last seen and that has no pending geometry change: where a new
  // cluster stands next to it, it was moved (MergeOptions::moved_search_radius_m).
  StatusOr<std::optional<Landmark>> MissedLandmarkNear(LandmarkClass cls, const LatLon& p,
                                                       const std::set<std::string>& cluster_drives) {
    const double r = o_.moved_search_radius_m;
    if (!(r > 0.0)) return std::optional<Landmark>();
    const LocalEnFrame frame(p);
    RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, r));
    std::optional<Landmark> best;
    double best_m = r;
    for (const Landmark& l : list.landmarks) {
      if (l.geometry_wgs84.size() != 1 || l.state != LandmarkState::kActive || moved_this_pass_.count(l.id.value())) {
        continue;
      }
      const double d = frame.ToEn(l.geometry_wgs84[0]).norm();
      if (d > best_m) continue;
      RL_ASSIGN_OR_RETURN(const auto pending_geom, PendingFor(l.id.value(), false));
      if (pending_geom.first != 0) continue;
      RL_ASSIGN_OR_RETURN(const double last_positive, LastPositive(l));
      RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
          "SELECT count(DISTINCT b.drive_id) FROM fleet_negative n JOIN observation_batches b "
          "ON b.rowid = n.batch_seq WHERE n.landmark_id = ?1 AND n.last_checked_unix_s > ?2"));
      s->Bind(1, l.id.value()).Bind(2, last_positive);
      RL_ASSIGN_OR_RETURN(const bool row, s->Step());
      const int64_t drives = row ? s->Int(0) : 0;
      s->Reset();
      if (drives < o_.min_moved_negative_drives) {
        // Or: none of the drives that saw the cluster associated it (a landmark moved by about
        // a metre is "seen" through the detections at its new place, so it gets no misses).
        // Not for corners: building outlines have vertices closer than the search radius, and a
        // missing vertex next to an unassociated one is no move.
        if (cls == LandmarkClass::kCorner) continue;
        RL_ASSIGN_OR_RETURN(Statement * a, c_->Prepare(
            "SELECT DISTINCT b.drive_id FROM fleet_observations o JOIN observation_batches b "
            "ON b.rowid = o.batch_seq WHERE o.landmark_id = ?1"));
        a->Bind(1, l.id.value());
        bool associated = false;
        while (true) {
          RL_ASSIGN_OR_RETURN(const bool r, a->Step());
          if (!r) break;
          associated = associated || cluster_drives.count(std::string(a->Text(0))) > 0;
        }
        a->Reset();
        if (associated) continue;
      }
      best = l;
      best_m = d;
    }
    return best;
  }

  // A move of `lm` to the fused position of the candidate cluster `members` (pending review);
  // a pending retirement of `lm` is withdrawn in its favour.
  Status ProposeMoveTo(const Landmark& lm, const std::vector<const ObsRow*>& members,
                       const std::vector<int64_t>& seqs, const std::vector<int64_t>& candidate_ids) {
    const LocalEnFrame frame(lm.geometry_wgs84[0]);
    std::vector<PointObservation> obs;
    for (const ObsRow* m : members) obs.push_back({frame.ToEn(m->position), m->cov});
    const FusionResult fused = FusePoints(obs, std::nullopt, o_.fusion);
    std::vector<const ObsRow*> inliers;
    for (size_t i = 0; i < members.size(); ++i) {
      if (fused.weights[i] > 0) inliers.push_back(members[i]);
    }
    Landmark after = lm;
    after.geometry_wgs84 = {frame.ToLatLon(fused.mean_en_m)};
    after.covariance_en_m2 =
        Floor(DriveLimited(fused.cov_en_m2, inliers, o_.count_drives_not_records), o_.min_sigma_m);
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
    RL_ASSIGN_OR_RETURN(proto::v1::Change r, review_rows::Load(c_, retire.first));
    r.set_status(proto::v1::CHANGE_STATUS_REJECTED);
    RL_RETURN_IF_ERROR(review_rows::Update(c_, r, {}));
    const std::string comment = "withdrawn: moved (change " + std::to_string(id) + ")";
    RL_RETURN_IF_ERROR(review_rows::InsertDecision(c_, retire.first, proto::v1::VERDICT_REJECT, o_.author,
                                                   comment, now_, 0));
    ++report_->proposals_withdrawn;
    return Status::Ok();
  }

  Status FillAddition(LandmarkClass cls, const std::vector<const ObsRow*>& members,
                      proto::v1::Change* change) {
    const LocalEnFrame frame(members[0]->position);
    std::vector<PointObservation> obs;
    for (const ObsRow* m : members) obs.push_back({frame.ToEn(m->position), m->cov});
    const FusionResult fused = FusePoints(obs, std::nullopt, o_.fusion);
    std::vector<const ObsRow*> inliers;
    for (size_t i = 0; i < members.size(); ++i) {
      if (fused.weights[i] > 0) inliers.push_back(members[i]);
    }
    Landmark after;
    after.landmark_class = cls;
    after.geometry_wgs84 = {frame.ToLatLon(fused.mean_en_m)};
    after.covariance_en_m2 =
        Floor(DriveLimited(fused.cov_en_m2, inliers, o_.count_drives_not_records), o_.min_sigma_m);
    after.provenance.source = LandmarkSource::kFleet;
    after.provenance.source_id = "fleet:proposal";
    std::set<std::string> drives;
    for (const ObsRow* m : inliers) {
      after.evidence.observation_count += m->detections;
      if (after.evidence.first_seen.seconds == 0 || m->first_seen < after.evidence.first_seen.seconds) {
        after.evidence.first_seen.seconds = m->first_seen;
      }
      after.evidence.last_seen.seconds = std::max(after.evidence.last_seen.seconds, m->last_seen);
      if (drives.insert(m->drive_id).second) after.provenance.drive_ids.push_back(m->drive_id);
    }
    after.state = LandmarkState::kProposed;
    ToProto(after, change->mutable_after());
    FillEvidence(inliers, 0.0, change->mutable_evidence());
    return Status::Ok();
  }

  Status RebuildAddition(LandmarkClass cls, int64_t change_id) {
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
      ObsRow o;
      o.id = s->Int(0);
      o.batch_seq = s->Int(1);
      o.position = LatLon{s->Double(2), s->Double(3)};
      o.cov = RecordCov(s, 4, o_.model_error.ForStoredClass(static_cast<int>(cls)));
      o.detections = s->Int(7);
      o.first_seen = o.last_seen = s->Double(8);
      o.drive_id = std::string(s->Text(9));
      o.vehicle_id = std::string(s->Text(10));
      rows.push_back(std::move(o));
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

  // Open point candidates of unknown class that step 1a could not resolve: clustered; a cluster
  // next to a pole or tree drives missed moves it, else (infer_class_from_map) a cluster seen by
  // min_unknown_class_drives drives is an addition of the class the map around it suggests.
  Status MergeUnknownCandidates(const std::vector<ObsRow>& rows) {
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

  Status SetClass(const std::vector<int64_t>& candidate_ids, int cls) {
    RL_ASSIGN_OR_RETURN(Statement * u, c_->Prepare("UPDATE fleet_candidates SET class = ?2 WHERE id = ?1"));
    for (int64_t id : candidate_ids) {
      u->Reset().Bind(1, id).Bind(2, int64_t{cls});
      RL_RETURN_IF_ERROR(u->Run());
    }
    return Status::Ok();
  }

  // The map around `p` as InferPointClassFromMap reads it: wall vertices and poles and trees.
  StatusOr<PointClassInference> InferClassAt(const LatLon& p) {
    const LocalEnFrame frame(p);
    PointClassContext context;
    RL_ASSIGN_OR_RETURN(const LandmarkList walls,
                        QueryAround(LandmarkClass::kWall, frame, o_.corner_vertex_radius_m + 0.5));
    for (const Landmark& w : walls.landmarks) {
      if (w.state != LandmarkState::kActive) continue;
      for (const LatLon& v : w.geometry_wgs84) context.wall_vertices_en_m.push_back(frame.ToEn(v));
    }
    for (LandmarkClass cls : {LandmarkClass::kPole, LandmarkClass::kTree}) {
      RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, o_.class_context_radius_m));
      for (const Landmark& l : list.landmarks) {
        if (l.state != LandmarkState::kActive || l.geometry_wgs84.size() != 1) continue;
        context.points_en_m.push_back({cls, frame.ToEn(l.geometry_wgs84[0])});
      }
    }
    return InferPointClassFromMap(Eigen::Vector2d::Zero(), context, o_.corner_vertex_radius_m,
                                  o_.class_context_radius_m);
  }

  // The nearest active pole, tree or corner within `r_m` of `p`.
  StatusOr<std::optional<Landmark>> NearestActivePointOfAnyClass(const LatLon& p, double r_m) {
    std::optional<Landmark> best;
    double best_m = r_m;
    const LocalEnFrame frame(p);
    for (LandmarkClass cls : {LandmarkClass::kPole, LandmarkClass::kTree, LandmarkClass::kCorner}) {
      RL_ASSIGN_OR_RETURN(const std::optional<Landmark> l, NearestActivePoint(cls, p, r_m));
      if (!l) continue;
      const double d = frame.ToEn(l->geometry_wgs84[0]).norm();
      if (d <= best_m) {
        best = l;
        best_m = d;
      }
    }
    return best;
  }

  // The landmarks of class `cls` in the box of half-width `r_m` around the frame's origin (at most
  // 64; callers test the exact distance).
  StatusOr<LandmarkList> QueryAround(LandmarkClass cls, const LocalEnFrame& frame, double r_m) {
    const LatLon lo = frame.ToLatLon(Eigen::Vector2d(-r_m, -r_m));
    const LatLon hi = frame.ToLatLon(Eigen::Vector2d(r_m, r_m));
    LandmarkQuery q;
    q.bbox = GeoBox{lo.lon_deg, lo.lat_deg, hi.lon_deg, hi.lat_deg};
    q.classes = {cls};
    q.max_results = 64;
    return map_.QueryLandmarks(q);
  }

  // The nearest active point landmark of class `cls` within `r_m` of `p`.
  StatusOr<std::optional<Landmark>> NearestActivePoint(LandmarkClass cls, const LatLon& p, double r_m) {
    const LocalEnFrame frame(p);
    RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, r_m));
    std::optional<Landmark> best;
    double best_m = r_m;
    for (const Landmark& l : list.landmarks) {
      if (l.geometry_wgs84.size() != 1 || l.state != LandmarkState::kActive) continue;
      const double d = frame.ToEn(l.geometry_wgs84[0]).norm();
      if (d <= best_m) {
        best = l;
        best_m = d;
      }
    }
    return best;
  }

  StatusOr<bool> NearActiveLandmark(LandmarkClass cls, const LatLon& p, const LocalEnFrame& frame) {
    const double r = o_.existing_landmark_radius_m;
    RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, r));
    const Eigen::Vector2d origin = frame.ToEn(p);
    for (const Landmark& l : list.landmarks) {
      if (l.geometry_wgs84.size() == 1) {
        if ((frame.ToEn(l.geometry_wgs84[0]) - origin).norm() <= r) return true;
        continue;
      }
      for (size_t i = 0; i + 1 < l.geometry_wgs84.size(); ++i) {
        if (PointSegmentDistance(origin, frame.ToEn(l.geometry_wgs84[i]),
                                 frame.ToEn(l.geometry_wgs84[i + 1])) <= r) {
          return true;
        }
      }
    }
    return false;
  }

  std::set<int64_t> moved_this_pass_;  // Landmarks given a move from candidates in this pass.
  MapStore& map_;
  Connection* c_;
  const MergeOptions& o_;
  const double now_;
  MergeReport* report_;
};

}  // namespace

ModelErrorOptions ModelErrorOptions::Uniform(double sigma_m) {
  ModelErrorOptions o;
  o.pole_m = o.tree_m = o.corner_m = o.unknown_point_m = o.line_m = sigma_m;
  return o;
}

double ModelErrorOptions::ForStoredClass(int stored_class) const {
  if (stored_class == kUnknownPointClass) return unknown_point_m;
  switch (static_cast<LandmarkClass>(stored_class)) {
    case LandmarkClass::kPole: return pole_m;
    case LandmarkClass::kTree: return tree_m;
    case LandmarkClass::kCorner: return corner_m;
    default: return line_m;
  }
}

StatusOr<MergeReport> RunMerge(MapStore& map, ObservationStore& fleet, ReviewStore& review,
                               const MergeOptions& options, double now_unix_s) {
  MergeReport report;
  // Changes left approved by an interrupted approval or merge.
  RL_ASSIGN_OR_RETURN(const std::vector<int64_t> left_approved,
                      fleet.WithConnection([](Connection* c) {
                        return review_rows::IdsWithStatus(c, proto::v1::CHANGE_STATUS_APPROVED);
                      }));
  if (!left_approved.empty()) {
    RL_RETURN_IF_ERROR(review
                           .ApplyApproved(left_approved, options.author,
                                          "apply " + std::to_string(left_approved.size()) +
                                              " approved changes")
                           .status());
    report.approved_applied = static_cast<int64_t>(left_approved.size());
  }
  // Short transactions, so that uploads (which wait for the fleet connection) go on between
  // them: split new batches into rows, then merge the touched landmarks in chunks. A pass cut
  // short leaves the cursor where it was; the next pass re-examines the chunks already done,
  // whose rows are then used (change_id set), so nothing is proposed twice.
  auto in_transaction = [&](auto&& body) -> Status {
    return fleet.WithConnection([&](Connection* c) -> Status {
      RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
      Merger merger(map, c, options, now_unix_s, &report);
      RL_RETURN_IF_ERROR(body(c, merger));
      return tx->Commit();
    });
  };
  bool more = true;
  while (more) {
    RL_RETURN_IF_ERROR(in_transaction([&](Connection* c, Merger&) -> Status {
      RL_ASSIGN_OR_RETURN(more, ExpandObservationBatches(c, options.expand_batches_per_transaction));
      return Status::Ok();
    }));
  }
  std::pair<int64_t, int64_t> cursors;
  std::vector<int64_t> touched;
  RL_RETURN_IF_ERROR(in_transaction([&](Connection*, Merger& m) -> Status {
    RL_ASSIGN_OR_RETURN(cursors, m.Cursors());
    if (cursors.second <= cursors.first) return Status::Ok();
    RL_ASSIGN_OR_RETURN(const int64_t classified, m.ResolveCandidateClasses());
    (void)classified;
    RL_ASSIGN_OR_RETURN(const std::vector<int64_t> absorbed_into, m.AbsorbCandidates());
    RL_ASSIGN_OR_RETURN(touched, m.Touched(cursors.first, cursors.second));
    touched.insert(touched.end(), absorbed_into.begin(), absorbed_into.end());
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    return Status::Ok();
  }));
  std::vector<int64_t> auto_apply;
  if (cursors.second > cursors.first) {
    report.batches_merged = cursors.second - cursors.first;
    const size_t chunk = static_cast<size_t>(std::max(1, options.landmarks_per_transaction));
    for (size_t begin = 0; begin < touched.size(); begin += chunk) {
      const std::vector<int64_t> ids(touched.begin() + static_cast<long>(begin),
                                     touched.begin() + static_cast<long>(std::min(touched.size(), begin + chunk)));
      RL_RETURN_IF_ERROR(in_transaction([&](Connection*, Merger& m) {
        return m.MergeLandmarks(ids, &auto_apply);
      }));
    }
    RL_RETURN_IF_ERROR(in_transaction([&](Connection*, Merger& m) { return m.Finish(cursors.second); }));
  }
  if (!auto_apply.empty()) {
    RL_ASSIGN_OR_RETURN(const Revision r,
                        review.ApplyApproved(auto_apply, options.author,
                                             "fleet merge: " + std::to_string(auto_apply.size()) +
                                                 " automatic refinements"));
    (void)r;
    report.refinements_applied = static_cast<int64_t>(auto_apply.size());
  }
  RL_ASSIGN_OR_RETURN(report.revision, map.GetRevision());
  return report;
}

}  // namespace rl::mapdb
