#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/landmark_class.h"
#include "common/status.h"
#include "mapdb/map_store.h"
#include "mapdb/observation_store.h"
#include "mapdb/tiling.h"
#include "proto/fleet.pb.h"
#include "proto/review.pb.h"

namespace rl::mapdb {

struct ChangeFilter {
  std::optional<proto::v1::ChangeStatus> status;  // Unset: every status.
  std::optional<GeoBox> bbox;                     // Of the before or after position.
  std::vector<LandmarkClass> classes;             // Empty: all.
  size_t limit = 1000;
};

// Change proposals of the fleet merge and operator decisions on them (tables change_proposals,
// proposal_batches, decisions of mapdb/sqlite_schema.cc), over the ObservationStore's
// connection. Every change that reaches the map goes through MapStore::Apply, so it raises the
// revision of its tile and vehicles get it through GetTileChanges.
//
// Status flow: pending -> approved -> applied (-> reverted), or pending -> rejected. A change is
// approved and applied in one call; one that fails to apply (the landmark changed since the
// proposal: FailedPrecondition) stays pending.
class ReviewStore {
 public:
  ReviewStore(MapStore& map, ObservationStore& fleet) : map_(map), fleet_(fleet) {}

  StatusOr<proto::v1::ChangeList> List(const ChangeFilter& filter);
  StatusOr<proto::v1::Change> Get(int64_t change_id);

  // Applies a pending (or approved) change and records the decision. NotFound for an unknown
  // id; FailedPrecondition for a change that is not pending or approved, or that no longer fits
  // the map.
  StatusOr<proto::v1::Change> Approve(int64_t change_id, const std::string& operator_name,
                                      const std::string& comment, double now_unix_s);
  StatusOr<proto::v1::Change> Reject(int64_t change_id, const std::string& operator_name,
                                     const std::string& comment, double now_unix_s);

  // Applies several approved changes in one map revision (the merge's automatic refinements).
  // Returns the revision (unchanged when `ids` is empty).
  StatusOr<Revision> ApplyApproved(const std::vector<int64_t>& ids, const std::string& author,
                                   const std::string& comment);

  // Restores the content every landmark had at revision `to` as one new revision (history is
  // kept; a revert can itself be reverted). Changes applied after `to` become reverted.
  // OutOfRange for `to` not below the current revision.
  StatusOr<proto::v1::RevertResult> Revert(Revision to, const std::string& operator_name,
                                           const std::string& comment, double now_unix_s);

  // Decisions, newest first.
  StatusOr<proto::v1::AuditLog> Audit(size_t limit);

 private:
  StatusOr<EditBatch> BuildEdit(const std::vector<proto::v1::Change>& changes,
                                const std::string& author, const std::string& comment);
  Status MarkApplied(const std::vector<proto::v1::Change>& changes, const EditResult& result);

  MapStore& map_;
  ObservationStore& fleet_;
  std::mutex apply_mu_;  // One decision that writes the map at a time.
};

}  // namespace rl::mapdb
