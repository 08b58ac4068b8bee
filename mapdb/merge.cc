// The fleet merge's driver (mapdb/MERGE.md, "Data flow", "When merging runs"): RunMerge's short
// transactions over the fleet database, the cursors, the change rows (Save, PendingFor) and the
// record helpers shared by the merge's parts (merge_internal.h).

#include "mapdb/merge.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Dense>

#include "mapdb/merge_internal.h"
#include "mapdb/review_rows.h"
#include "mapdb/sqlite_db.h"

namespace rl::mapdb {
namespace merge_internal {

using sqlite::Connection;
using sqlite::Statement;

Eigen::Matrix2d Cov(const Statement* s, int col) {
  Eigen::Matrix2d c;
  c << s->Double(col), s->Double(col + 1), s->Double(col + 1), s->Double(col + 2);
  return c;
}

Eigen::Matrix2d RecordCov(const Statement* s, int col, double model_sigma_m) {
  return Cov(s, col) + model_sigma_m * model_sigma_m * Eigen::Matrix2d::Identity();
}

Eigen::Matrix2d Floor(const Eigen::Matrix2d& cov, double min_sigma_m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  Eigen::Vector2d ev = es.eigenvalues().cwiseMax(min_sigma_m * min_sigma_m);
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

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

std::pair<Eigen::Vector2d, Eigen::Matrix2d> FuseWithPrior(const Eigen::Matrix2d& prior_cov,
                                                          const Eigen::Vector2d& fleet_en_m,
                                                          const Eigen::Matrix2d& fleet_cov) {
  const Eigen::Matrix2d info_fleet = fleet_cov.inverse();
  const Eigen::Matrix2d cov = (prior_cov.inverse() + info_fleet).inverse();
  return {cov * info_fleet * fleet_en_m, cov};
}

MemberFusion FuseMembers(const LocalEnFrame& frame, const std::vector<const ObsRow*>& members,
                         const FusionOptions& options) {
  std::vector<PointObservation> obs;
  for (const ObsRow* m : members) obs.push_back({frame.ToEn(m->position), m->cov});
  MemberFusion out{FusePoints(obs, std::nullopt, options), {}};
  for (size_t i = 0; i < members.size(); ++i) {
    if (out.fused.weights[i] > 0) out.inliers.push_back(members[i]);
  }
  return out;
}

void AddEvidence(const std::vector<const ObsRow*>& inliers, Landmark* after) {
  std::set<std::string> drives(after->provenance.drive_ids.begin(), after->provenance.drive_ids.end());
  for (const ObsRow* r : inliers) {
    after->evidence.observation_count += r->detections;
    if (after->evidence.first_seen.seconds == 0 || r->first_seen < after->evidence.first_seen.seconds) {
      after->evidence.first_seen.seconds = r->first_seen;
    }
    after->evidence.last_seen.seconds = std::max(after->evidence.last_seen.seconds, r->last_seen);
    if (drives.insert(r->drive_id).second) after->provenance.drive_ids.push_back(r->drive_id);
  }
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

StatusOr<std::pair<int64_t, int64_t>> Merger::Cursors() {
  RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
      "SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = 'last_batch_seq'), 0), "
      "coalesce((SELECT value FROM fleet_merge_state WHERE key = 'expanded_batch_seq'), 0)"));
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  RL_CHECK(row);
  const std::pair<int64_t, int64_t> out{s->Int(0), s->Int(1)};
  s->Reset();
  return out;
}

StatusOr<std::vector<int64_t>> Merger::Touched(int64_t cursor, int64_t last) {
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

Status Merger::MergeLandmarks(const std::vector<int64_t>& ids, std::vector<int64_t>* auto_apply) {
  for (int64_t id : ids) RL_RETURN_IF_ERROR(MergeLandmark(id, auto_apply));
  return Status::Ok();
}

Status Merger::Finish(int64_t last) {
  RL_RETURN_IF_ERROR(MergeCandidates());
  RL_ASSIGN_OR_RETURN(Statement * w, c_->Prepare(
      "INSERT INTO fleet_merge_state (key, value) VALUES ('last_batch_seq', ?1) "
      "ON CONFLICT(key) DO UPDATE SET value = excluded.value"));
  w->Bind(1, last);
  return w->Run();
}

StatusOr<std::pair<int64_t, int>> Merger::PendingFor(int64_t landmark_id, bool retire) {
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

StatusOr<int64_t> Merger::Save(int64_t existing_id, proto::v1::Change change,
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

}  // namespace merge_internal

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
  using merge_internal::Merger;
  using sqlite::Connection;
  using sqlite::Transaction;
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
