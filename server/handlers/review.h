#pragma once

#include "mapdb/map_store.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"
#include "server/auth.h"
#include "server/http_types.h"

namespace rl::server {

// The review API (operator token; Protobuf by default, ?format=json for the JSON mapping):
//   GET  /api/v1/changes?status=pending|approved|rejected|applied|reverted|all
//        [&bbox=minlon,minlat,maxlon,maxlat][&class=pole,tree][&limit=N]   -> ChangeList
//   GET  /api/v1/changes/{id}                                              -> Change
//   POST /api/v1/changes/{id}/approve[?comment=...]                        -> Change (applied)
//   POST /api/v1/changes/{id}/reject?comment=...  (a comment is required)  -> Change
// The comment may also come as the body: text/plain, or JSON {"comment": "..."}.
// 409 for a change that is not pending or no longer fits the map, 404 for an unknown id.
Response HandleListChanges(const Request& request, mapdb::ReviewStore& review,
                           const TokenStore& tokens);
Response HandleGetChange(const Request& request, mapdb::ReviewStore& review,
                         const TokenStore& tokens);
Response HandleDecideChange(const Request& request, mapdb::ReviewStore& review,
                            const TokenStore& tokens, bool approve);

// POST /api/v1/revert?to=REV[&comment=...] (operator) -> RevertResult: restores the map's
// content at revision REV as a new revision.
Response HandleRevert(const Request& request, mapdb::ReviewStore& review, const TokenStore& tokens);

// GET /api/v1/audit[?limit=N] (operator) -> AuditLog, newest first: who decided what, when,
// and the revision it produced.
Response HandleAudit(const Request& request, mapdb::ReviewStore& review, const TokenStore& tokens);

// GET /api/v1/revisions[?limit=N] -> RevisionList, newest first (public, like /api/v1/map).
Response HandleRevisions(const Request& request, const mapdb::MapReader& map);

// GET /api/v1/fleet/stats -> FleetStats: batches, observations, changes per status (public).
Response HandleFleetStats(const Request& request, mapdb::ObservationStore& fleet);

// The comment of a decision: ?comment=, else the body (text/plain or JSON {"comment": ...}).
StatusOr<std::string> DecisionComment(const Request& request);

}  // namespace rl::server
