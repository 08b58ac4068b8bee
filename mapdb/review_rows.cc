#include "mapdb/review_rows.h"

#include <set>

namespace rl::mapdb::review_rows {
namespace {

using sqlite::Connection;
using sqlite::Statement;

void BindMessage(Statement* s, int index, bool present, const google::protobuf::Message& m) {
  if (!present) {
    s->BindNull(index);
    return;
  }
  const std::string bytes = m.SerializeAsString();
  s->BindBlob(index, bytes.data(), bytes.size());
}

Status Link(Connection* c, int64_t id, const std::vector<int64_t>& batch_seqs) {
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("INSERT OR IGNORE INTO proposal_batches (proposal_id, batch_id) "
                                 "SELECT ?1, batch_id FROM observation_batches WHERE rowid = ?2"));
  for (int64_t seq : std::set<int64_t>(batch_seqs.begin(), batch_seqs.end())) {
    s->Reset().Bind(1, id).Bind(2, seq);
    RL_RETURN_IF_ERROR(s->Run());
  }
  return Status::Ok();
}

}  // namespace

StatusOr<proto::v1::Change> Load(Connection* c, int64_t id) {
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare("SELECT kind, status, landmark_id, before, after, evidence, created_unix_s, "
                 "applied_revision, reverted_revision FROM change_proposals WHERE id = ?1"));
  s->Bind(1, id);
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return NotFoundError("change " + std::to_string(id) + " does not exist");
  proto::v1::Change change;
  change.set_id(id);
  change.set_kind(static_cast<proto::v1::ChangeKind>(s->Int(0)));
  change.set_status(static_cast<proto::v1::ChangeStatus>(s->Int(1)));
  change.set_landmark_id(s->IsNull(2) ? 0 : s->Int(2));
  if (!s->IsNull(3)) {
    const std::string_view b = s->Blob(3);
    if (!change.mutable_before()->ParseFromArray(b.data(), static_cast<int>(b.size()))) {
      return DataLossError("change " + std::to_string(id) + ": 'before' does not parse");
    }
  }
  if (!s->IsNull(4)) {
    const std::string_view b = s->Blob(4);
    if (!change.mutable_after()->ParseFromArray(b.data(), static_cast<int>(b.size()))) {
      return DataLossError("change " + std::to_string(id) + ": 'after' does not parse");
    }
  }
  {
    const std::string_view b = s->Blob(5);
    if (!change.mutable_evidence()->ParseFromArray(b.data(), static_cast<int>(b.size()))) {
      return DataLossError("change " + std::to_string(id) + ": 'evidence' does not parse");
    }
  }
  change.set_created_unix_s(s->Double(6));
  change.set_applied_revision(s->IsNull(7) ? 0 : s->Int(7));
  change.set_reverted_revision(s->IsNull(8) ? 0 : s->Int(8));
  s->Reset();
  RL_ASSIGN_OR_RETURN(
      Statement * d,
      c->Prepare("SELECT DISTINCT b.drive_id, p.batch_id FROM proposal_batches p "
                 "JOIN observation_batches b ON b.batch_id = p.batch_id "
                 "WHERE p.proposal_id = ?1 ORDER BY b.drive_id, p.batch_id"));
  d->Bind(1, id);
  std::set<std::string> drives;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, d->Step());
    if (!r) break;
    const std::string drive(d->Text(0));
    if (drives.insert(drive).second) change.add_drive_ids(drive);
    change.add_batch_ids(std::string(d->Text(1)));
  }
  RL_ASSIGN_OR_RETURN(
      Statement * q,
      c->Prepare("SELECT verdict, operator, comment, decided_unix_s FROM decisions "
                 "WHERE proposal_id = ?1 ORDER BY id"));
  q->Bind(1, id);
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, q->Step());
    if (!r) break;
    proto::v1::Decision* decision = change.add_decisions();
    decision->set_change_id(id);
    decision->set_verdict(static_cast<proto::v1::Verdict>(q->Int(0)));
    decision->set_operator_(std::string(q->Text(1)));
    decision->set_comment(std::string(q->Text(2)));
    decision->set_decided_unix_s(q->Double(3));
  }
  return change;
}

StatusOr<int64_t> Insert(Connection* c, const proto::v1::Change& change,
                         const std::vector<int64_t>& batch_seqs) {
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare("INSERT INTO change_proposals (kind, status, landmark_id, before, after, "
                 "evidence, created_unix_s, applied_revision, reverted_revision) "
                 "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, NULL, NULL)"));
  s->Bind(1, int64_t{change.kind()}).Bind(2, int64_t{change.status()});
  if (change.landmark_id() != 0) {
    s->Bind(3, int64_t{change.landmark_id()});
  } else {
    s->BindNull(3);
  }
  BindMessage(s, 4, change.has_before(), change.before());
  BindMessage(s, 5, change.has_after(), change.after());
  BindMessage(s, 6, true, change.evidence());
  s->Bind(7, change.created_unix_s());
  RL_RETURN_IF_ERROR(s->Run());
  const int64_t id = sqlite3_last_insert_rowid(c->raw());
  RL_RETURN_IF_ERROR(Link(c, id, batch_seqs));
  return id;
}

Status Update(Connection* c, const proto::v1::Change& change,
              const std::vector<int64_t>& batch_seqs) {
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare("UPDATE change_proposals SET kind = ?2, status = ?3, landmark_id = ?4, "
                 "before = ?5, after = ?6, evidence = ?7, applied_revision = ?8, "
                 "reverted_revision = ?9 WHERE id = ?1"));
  s->Bind(1, int64_t{change.id()}).Bind(2, int64_t{change.kind()}).Bind(3, int64_t{change.status()});
  if (change.landmark_id() != 0) {
    s->Bind(4, int64_t{change.landmark_id()});
  } else {
    s->BindNull(4);
  }
  BindMessage(s, 5, change.has_before(), change.before());
  BindMessage(s, 6, change.has_after(), change.after());
  BindMessage(s, 7, true, change.evidence());
  if (change.applied_revision() != 0) {
    s->Bind(8, int64_t{change.applied_revision()});
  } else {
    s->BindNull(8);
  }
  if (change.reverted_revision() != 0) {
    s->Bind(9, int64_t{change.reverted_revision()});
  } else {
    s->BindNull(9);
  }
  RL_RETURN_IF_ERROR(s->Run());
  return Link(c, change.id(), batch_seqs);
}

Status InsertDecision(Connection* c, int64_t change_id, proto::v1::Verdict verdict,
                      const std::string& operator_name, const std::string& comment,
                      double decided_unix_s, int64_t revision) {
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare("INSERT INTO decisions (proposal_id, verdict, operator, comment, decided_unix_s, "
                 "revision) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"));
  s->Bind(1, change_id)
      .Bind(2, int64_t{verdict})
      .Bind(3, std::string_view(operator_name))
      .Bind(4, std::string_view(comment))
      .Bind(5, decided_unix_s);
  if (revision > 0) {
    s->Bind(6, revision);
  } else {
    s->BindNull(6);
  }
  return s->Run();
}

StatusOr<std::vector<int64_t>> IdsWithStatus(Connection* c, proto::v1::ChangeStatus status) {
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("SELECT id FROM change_proposals WHERE status = ?1 ORDER BY id"));
  s->Bind(1, int64_t{status});
  std::vector<int64_t> ids;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool r, s->Step());
    if (!r) break;
    ids.push_back(s->Int(0));
  }
  return ids;
}

}  // namespace rl::mapdb::review_rows
