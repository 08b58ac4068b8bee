#pragma once

// Row access for change proposals and decisions on a connection the caller holds (used by
// ReviewStore and the merge; not a public API).

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "mapdb/sqlite_db.h"
#include "proto/review.pb.h"

namespace rl::mapdb::review_rows {

// The change with its drive ids, batch ids and decisions. NotFound for an unknown id.
StatusOr<proto::v1::Change> Load(sqlite::Connection* c, int64_t id);
// Inserts `change` (id ignored) and links `batch_seqs`; returns the new id.
StatusOr<int64_t> Insert(sqlite::Connection* c, const proto::v1::Change& change,
                         const std::vector<int64_t>& batch_seqs);
// Rewrites kind/status/landmark/before/after/evidence/revisions of change.id() and adds links.
Status Update(sqlite::Connection* c, const proto::v1::Change& change,
              const std::vector<int64_t>& batch_seqs);
Status InsertDecision(sqlite::Connection* c, int64_t change_id, proto::v1::Verdict verdict,
                      const std::string& operator_name, const std::string& comment,
                      double decided_unix_s, int64_t revision);
// Ids of changes with `status`, ascending.
StatusOr<std::vector<int64_t>> IdsWithStatus(sqlite::Connection* c, proto::v1::ChangeStatus status);

}  // namespace rl::mapdb::review_rows
