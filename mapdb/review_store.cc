#include "mapdb/review_store.h"

#include <algorithm>
#include <set>

#include "mapdb/landmark_proto.h"
#include "mapdb/review_rows.h"
#include "mapdb/sqlite_db.h"

namespace rl::mapdb {
namespace {

using sqlite::Connection;
using sqlite::Statement;
using sqlite::Transaction;

bool InBox(const proto::v1::Landmark& l, const GeoBox& box) {
  for (const proto::v1::LatLon& p : l.geometry_wgs84()) {
    if (p.lat_deg() >= box.min_lat_deg && p.lat_deg() <= box.max_lat_deg &&
        p.lon_deg() >= box.min_lon_deg && p.lon_deg() <= box.max_lon_deg) {
      return true;
    }
  }
  return false;
}

const char* KindName(proto::v1::ChangeKind k) {
  switch (k) {
    case proto::v1::CHANGE_KIND_ADD: return "add";
    case proto::v1::CHANGE_KIND_MOVE: return "move";
    case proto::v1::CHANGE_KIND_RETIRE: return "retire";
    case proto::v1::CHANGE_KIND_REFINE: return "refine";
    default: return "unspecified";
  }
}

}  // namespace

StatusOr<proto::v1::ChangeList> ReviewStore::List(const ChangeFilter& filter) {
  return fleet_.WithConnection([&](Connection* c) -> StatusOr<proto::v1::ChangeList> {
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
    std::vector<int64_t> ids;
    {
      RL_ASSIGN_OR_RETURN(
          Statement * s,
          c->Prepare("SELECT id FROM change_proposals WHERE (?1 < 0 OR status = ?1) ORDER BY id"));
      s->Bind(1, filter.status ? int64_t{*filter.status} : int64_t{-1});
      while (true) {
        RL_ASSIGN_OR_RETURN(const bool r, s->Step());
        if (!r) break;
        ids.push_back(s->Int(0));
      }
    }
    proto::v1::ChangeList list;
    for (int64_t id : ids) {
      RL_ASSIGN_OR_RETURN(proto::v1::Change change, review_rows::Load(c, id));
      const proto::v1::Landmark& ref = change.has_after() ? change.after() : change.before();
      if (!filter.classes.empty()) {
        const StatusOr<LandmarkClass> cls = FromProto(ref.landmark_class());
        if (!cls.ok() || std::find(filter.classes.begin(), filter.classes.end(), *cls) ==
                             filter.classes.end()) {
          continue;
        }
      }
      if (filter.bbox && !InBox(change.after(), *filter.bbox) &&
          !InBox(change.before(), *filter.bbox)) {
        continue;
      }
      if (static_cast<size_t>(list.changes_size()) >= filter.limit) {
        list.set_truncated(true);
        break;
      }
      *list.add_changes() = std::move(change);
    }
    return list;
  });
}

StatusOr<proto::v1::Change> ReviewStore::Get(int64_t change_id) {
  return fleet_.WithConnection([&](Connection* c) { return review_rows::Load(c, change_id); });
}

StatusOr<EditBatch> ReviewStore::BuildEdit(const std::vector<proto::v1::Change>& changes,
                                           const std::string& author,
                                           const std::string& comment) {
  EditBatch batch;
  batch.author = author;
  batch.comment = comment;
  for (const proto::v1::Change& change : changes) {
    const std::string what = "change " + std::to_string(change.id());
    const std::string dataset = "fleet change " + std::to_string(change.id());
    std::vector<std::string> drives(change.drive_ids().begin(), change.drive_ids().end());
    switch (change.kind()) {
      case proto::v1::CHANGE_KIND_ADD: {
        RL_ASSIGN_OR_RETURN(Landmark added, FromProto(change.after()));
        added.id = LandmarkId(0);
        added.provenance.source = LandmarkSource::kFleet;
        added.provenance.source_id = "fleet:change/" + std::to_string(change.id());
        added.provenance.dataset = dataset;
        added.provenance.drive_ids = drives;
        added.state = LandmarkState::kActive;
        RL_RETURN_IF_ERROR(ValidateLandmark(added).WithContext(what));
        batch.upserts.push_back(std::move(added));
        break;
      }
      case proto::v1::CHANGE_KIND_MOVE:
      case proto::v1::CHANGE_KIND_REFINE: {
        RL_ASSIGN_OR_RETURN(Landmark current, map_.GetLandmark(LandmarkId(change.landmark_id())));
        if (current.state != LandmarkState::kActive) {
          return FailedPreconditionError(what + ": landmark " +
                                         std::to_string(change.landmark_id()) +
                                         " is no longer active");
        }
        if (change.before().revision() != 0 &&
            current.revision.value() != change.before().revision()) {
          return FailedPreconditionError(
              what + ": landmark " + std::to_string(change.landmark_id()) +
              " changed since the proposal (revision " + std::to_string(current.revision.value()) +
              ", proposal made at " + std::to_string(change.before().revision()) +
              "); reject it, the next merge proposes again");
        }
        RL_ASSIGN_OR_RETURN(const Landmark proposed, FromProto(change.after()));
        current.geometry_wgs84 = proposed.geometry_wgs84;
        current.covariance_en_m2 = proposed.covariance_en_m2;
        current.evidence = proposed.evidence;
        current.provenance.dataset = dataset;
        std::set<std::string> all(current.provenance.drive_ids.begin(),
                                  current.provenance.drive_ids.end());
        for (const std::string& d : drives) {
          if (all.insert(d).second) current.provenance.drive_ids.push_back(d);
        }
        RL_RETURN_IF_ERROR(ValidateLandmark(current).WithContext(what));
        batch.upserts.push_back(std::move(current));
        break;
      }
      case proto::v1::CHANGE_KIND_RETIRE: {
        RL_ASSIGN_OR_RETURN(const Landmark current,
                            map_.GetLandmark(LandmarkId(change.landmark_id())));
        if (current.state != LandmarkState::kActive) {
          return FailedPreconditionError(what + ": landmark " +
                                         std::to_string(change.landmark_id()) +
                                         " is not active");
        }
        batch.retirements.push_back(current.id);
        break;
      }
      default:
        return DataLossError(what + " has no kind");
    }
  }
  return batch;
}

Status ReviewStore::MarkApplied(const std::vector<proto::v1::Change>& changes,
                                const EditResult& result) {
  return fleet_.WithConnection([&](Connection* c) -> Status {
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
    size_t upsert = 0;
    for (proto::v1::Change change : changes) {
      if (change.kind() != proto::v1::CHANGE_KIND_RETIRE) {
        if (upsert < result.upsert_ids.size()) {
          change.set_landmark_id(result.upsert_ids[upsert].value());
        }
        ++upsert;
      }
      change.set_status(proto::v1::CHANGE_STATUS_APPLIED);
      change.set_applied_revision(result.revision.value());
      RL_RETURN_IF_ERROR(review_rows::Update(c, change, {}));
      RL_ASSIGN_OR_RETURN(Statement * s,
                          c->Prepare("UPDATE decisions SET revision = ?2 WHERE proposal_id = ?1 "
                                     "AND verdict = 1 AND revision IS NULL"));
      s->Bind(1, int64_t{change.id()}).Bind(2, result.revision.value());
      RL_RETURN_IF_ERROR(s->Run());
    }
    return tx->Commit();
  });
}

StatusOr<Revision> ReviewStore::ApplyApproved(const std::vector<int64_t>& ids,
                                              const std::string& author,
                                              const std::string& comment) {
  std::lock_guard<std::mutex> lock(apply_mu_);
  RL_ASSIGN_OR_RETURN(const Revision current, map_.GetRevision());
  if (ids.empty()) return current;
  std::vector<proto::v1::Change> changes;
  for (int64_t id : ids) {
    RL_ASSIGN_OR_RETURN(proto::v1::Change change, Get(id));
    if (change.status() != proto::v1::CHANGE_STATUS_APPROVED) {
      return FailedPreconditionError("change " + std::to_string(id) + " is not approved");
    }
    changes.push_back(std::move(change));
  }
  RL_ASSIGN_OR_RETURN(const EditBatch batch, BuildEdit(changes, author, comment));
  RL_ASSIGN_OR_RETURN(const EditResult result, map_.Apply(batch));
  RL_RETURN_IF_ERROR(MarkApplied(changes, result));
  return result.revision;
}

StatusOr<proto::v1::Change> ReviewStore::Approve(int64_t change_id,
                                                 const std::string& operator_name,
                                                 const std::string& comment,
                                                 double now_unix_s) {
  std::lock_guard<std::mutex> lock(apply_mu_);
  RL_ASSIGN_OR_RETURN(proto::v1::Change change, Get(change_id));
  if (change.status() != proto::v1::CHANGE_STATUS_PENDING &&
      change.status() != proto::v1::CHANGE_STATUS_APPROVED) {
    return FailedPreconditionError("change " + std::to_string(change_id) + " is " +
                                   proto::v1::ChangeStatus_Name(change.status()) +
                                   ", not pending");
  }
  // Build the edit first: a change that no longer fits the map is refused before any decision.
  RL_ASSIGN_OR_RETURN(const EditBatch batch,
                      BuildEdit({change}, operator_name,
                                std::string("approve ") + KindName(change.kind()) + " change " +
                                    std::to_string(change_id) +
                                    (comment.empty() ? "" : ": " + comment)));
  RL_RETURN_IF_ERROR(fleet_.WithConnection([&](Connection* c) -> Status {
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
    change.set_status(proto::v1::CHANGE_STATUS_APPROVED);
    RL_RETURN_IF_ERROR(review_rows::Update(c, change, {}));
    RL_RETURN_IF_ERROR(review_rows::InsertDecision(c, change_id, proto::v1::VERDICT_APPROVE,
                                                   operator_name, comment, now_unix_s, 0));
    return tx->Commit();
  }));
  // Approved and recorded; a crash from here on leaves it approved, and the next merge run
  // applies approved changes (Apply of the same content is a no-op, so nothing counts twice).
  RL_ASSIGN_OR_RETURN(const EditResult result, map_.Apply(batch));
  RL_RETURN_IF_ERROR(MarkApplied({change}, result));
  return Get(change_id);
}

StatusOr<proto::v1::Change> ReviewStore::Reject(int64_t change_id,
                                                const std::string& operator_name,
                                                const std::string& comment, double now_unix_s) {
  std::lock_guard<std::mutex> lock(apply_mu_);
  RL_RETURN_IF_ERROR(fleet_.WithConnection([&](Connection* c) -> Status {
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
    RL_ASSIGN_OR_RETURN(proto::v1::Change change, review_rows::Load(c, change_id));
    if (change.status() != proto::v1::CHANGE_STATUS_PENDING) {
      return FailedPreconditionError("change " + std::to_string(change_id) + " is " +
                                     proto::v1::ChangeStatus_Name(change.status()) +
                                     ", not pending");
    }
    change.set_status(proto::v1::CHANGE_STATUS_REJECTED);
    RL_RETURN_IF_ERROR(review_rows::Update(c, change, {}));
    RL_RETURN_IF_ERROR(review_rows::InsertDecision(c, change_id, proto::v1::VERDICT_REJECT,
                                                   operator_name, comment, now_unix_s, 0));
    return tx->Commit();
  }));
  return Get(change_id);
}

StatusOr<proto::v1::RevertResult> ReviewStore::Revert(Revision to,
                                                      const std::string& operator_name,
                                                      const std::string& comment,
                                                      double now_unix_s) {
  std::lock_guard<std::mutex> lock(apply_mu_);
  RL_ASSIGN_OR_RETURN(const Revision current, map_.GetRevision());
  if (to.value() < 0 || to >= current) {
    return OutOfRangeError("revert target " + std::to_string(to.value()) +
                           " must be 0..current revision - 1 (" +
                           std::to_string(current.value() - 1) + ")");
  }
  // The first change after `to` of each landmark holds its content at `to` (old_content).
  struct Restore {
    int64_t landmark_id;
    bool existed;
    std::string old_content;
  };
  std::vector<Restore> restores;
  RL_RETURN_IF_ERROR(fleet_.WithConnection([&](Connection* c) -> Status {
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
    RL_ASSIGN_OR_RETURN(
        Statement * s,
        c->Prepare("SELECT landmark_id, old_content FROM change_log WHERE revision > ?1 "
                   "ORDER BY landmark_id, revision"));
    s->Bind(1, to.value());
    int64_t last = -1;
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool r, s->Step());
      if (!r) break;
      const int64_t id = s->Int(0);
      if (id == last) continue;
      last = id;
      restores.push_back({id, !s->IsNull(1), s->IsNull(1) ? std::string() : std::string(s->Blob(1))});
    }
    return Status::Ok();
  }));
  EditBatch batch;
  batch.author = operator_name;
  batch.comment = "revert to revision " + std::to_string(to.value()) +
                  (comment.empty() ? "" : ": " + comment);
  for (const Restore& r : restores) {
    RL_ASSIGN_OR_RETURN(const Landmark now, map_.GetLandmark(LandmarkId(r.landmark_id)));
    if (!r.existed) {
      if (now.state != LandmarkState::kRetired) batch.retirements.push_back(now.id);
      continue;
    }
    proto::v1::Landmark old_proto;
    if (!old_proto.ParseFromString(r.old_content)) {
      return DataLossError("change_log content of landmark " + std::to_string(r.landmark_id) +
                           " does not parse");
    }
    RL_ASSIGN_OR_RETURN(Landmark old, FromProto(old_proto));
    batch.upserts.push_back(std::move(old));
  }
  RL_ASSIGN_OR_RETURN(const EditResult result, map_.Apply(batch));
  proto::v1::RevertResult out;
  out.set_to_revision(to.value());
  out.set_new_revision(result.revision.value());
  out.set_landmarks_restored(result.added + result.modified + result.retired);
  RL_RETURN_IF_ERROR(fleet_.WithConnection([&](Connection* c) -> Status {
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
    RL_ASSIGN_OR_RETURN(
        Statement * s,
        c->Prepare("SELECT id FROM change_proposals WHERE status = ?1 AND applied_revision > ?2 "
                   "ORDER BY id"));
    s->Bind(1, int64_t{proto::v1::CHANGE_STATUS_APPLIED}).Bind(2, to.value());
    std::vector<int64_t> ids;
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool r, s->Step());
      if (!r) break;
      ids.push_back(s->Int(0));
    }
    for (int64_t id : ids) {
      RL_ASSIGN_OR_RETURN(proto::v1::Change change, review_rows::Load(c, id));
      change.set_status(proto::v1::CHANGE_STATUS_REVERTED);
      change.set_reverted_revision(result.revision.value());
      RL_RETURN_IF_ERROR(review_rows::Update(c, change, {}));
      RL_RETURN_IF_ERROR(review_rows::InsertDecision(c, id, proto::v1::VERDICT_REVERT,
                                                     operator_name, batch.comment, now_unix_s,
                                                     result.revision.value()));
      out.add_reverted_change_ids(id);
    }
    if (ids.empty()) {
      // The audit log records the revert even when no fleet change was involved.
      RL_RETURN_IF_ERROR(review_rows::InsertDecision(c, 0, proto::v1::VERDICT_REVERT,
                                                     operator_name, batch.comment, now_unix_s,
                                                     result.revision.value()));
    }
    return tx->Commit();
  }));
  return out;
}

StatusOr<proto::v1::AuditLog> ReviewStore::Audit(size_t limit) {
  return fleet_.WithConnection([&](Connection* c) -> StatusOr<proto::v1::AuditLog> {
    RL_ASSIGN_OR_RETURN(
        Statement * s,
        c->Prepare("SELECT d.proposal_id, d.verdict, d.operator, d.comment, d.decided_unix_s, "
                   "d.revision, p.kind, p.landmark_id FROM decisions d "
                   "LEFT JOIN change_proposals p ON p.id = d.proposal_id "
                   "ORDER BY d.id DESC LIMIT ?1"));
    s->Bind(1, static_cast<int64_t>(limit) + 1);
    proto::v1::AuditLog log;
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool r, s->Step());
      if (!r) break;
      if (static_cast<size_t>(log.entries_size()) == limit) {
        log.set_truncated(true);
        break;
      }
      proto::v1::AuditEntry* e = log.add_entries();
      e->mutable_decision()->set_change_id(s->Int(0));
      e->mutable_decision()->set_verdict(static_cast<proto::v1::Verdict>(s->Int(1)));
      e->mutable_decision()->set_operator_(std::string(s->Text(2)));
      e->mutable_decision()->set_comment(std::string(s->Text(3)));
      e->mutable_decision()->set_decided_unix_s(s->Double(4));
      e->set_revision(s->IsNull(5) ? 0 : s->Int(5));
      e->set_kind(s->IsNull(6) ? proto::v1::CHANGE_KIND_UNSPECIFIED
                               : static_cast<proto::v1::ChangeKind>(s->Int(6)));
      e->set_landmark_id(s->IsNull(7) ? 0 : s->Int(7));
    }
    c->ResetAll();
    return log;
  });
}

}  // namespace rl::mapdb
