#include "server/handlers/review.h"

#include <chrono>

#include "common/json.h"
#include "common/landmark_class.h"
#include "proto/fleet.pb.h"
#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {
namespace {

constexpr size_t kMaxCommentBytes = 2000;

double NowUnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Authenticates an operator and parses ?format=; on failure *error holds the answer.
bool Prepare(const Request& request, const TokenStore& tokens,
             std::initializer_list<std::string_view> keys, Principal* who, Format* format,
             Response* error) {
  int http_status = 0;
  StatusOr<Principal> p = tokens.Authenticate(request, Role::kOperator, &http_status);
  if (!p.ok()) {
    *error = AuthErrorResponse(p.status(), http_status, request);
    return false;
  }
  *who = *p;
  if (Status s = CheckQueryKeys(request, keys); !s.ok()) {
    *error = ErrorResponse(s, ErrorFormatFor(request));
    return false;
  }
  StatusOr<Format> f = ParseFormat(request, false);
  if (!f.ok()) {
    *error = ErrorResponse(f.status(), ErrorFormatFor(request), "format");
    return false;
  }
  *format = *f;
  return true;
}

Response NoStore(Response r) {
  r.SetHeader("Cache-Control", "no-store");
  return r;
}

StatusOr<size_t> ParseLimit(const Request& request, size_t fallback, size_t max) {
  const std::string* text = request.Query("limit");
  if (text == nullptr) return fallback;
  RL_ASSIGN_OR_RETURN(const int64_t v, ParseInt64(*text, "limit"));
  if (v < 1 || static_cast<size_t>(v) > max) {
    return InvalidArgumentError("limit must be 1.." + std::to_string(max));
  }
  return static_cast<size_t>(v);
}

StatusOr<int64_t> ChangeIdOf(const Request& request) {
  const std::string* id = request.PathParam("id");
  if (id == nullptr) return InvalidArgumentError("no change id in the path");
  RL_ASSIGN_OR_RETURN(const int64_t v, ParseInt64(*id, "change id"));
  if (v < 1) return InvalidArgumentError("change id must be >= 1");
  return v;
}

}  // namespace

StatusOr<std::string> DecisionComment(const Request& request) {
  std::string comment;
  if (const std::string* q = request.Query("comment")) {
    comment = *q;
  } else if (!request.body.empty()) {
    const std::string* type = request.Header("Content-Type");
    if (type != nullptr && type->rfind("application/json", 0) == 0) {
      RL_ASSIGN_OR_RETURN(const json::Value v, json::Parse(request.body));
      const json::Value* c = v.is_object() ? v.Find("comment") : nullptr;
      if (c == nullptr || !c->is_string()) {
        return InvalidArgumentError("JSON body must be {\"comment\": \"...\"}");
      }
      comment = c->as_string();
    } else {
      comment = request.body;
    }
  }
  if (comment.size() > kMaxCommentBytes) {
    return InvalidArgumentError("comment longer than " + std::to_string(kMaxCommentBytes) +
                                " bytes");
  }
  for (char ch : comment) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u < 0x20 && ch != '\n' && ch != '\t') {
      return InvalidArgumentError("comment holds a control character");
    }
  }
  return comment;
}

Response HandleListChanges(const Request& request, mapdb::ReviewStore& review,
                           const TokenStore& tokens) {
  Principal who;
  Format format;
  Response error;
  if (!Prepare(request, tokens, {"status", "bbox", "class", "limit", "format"}, &who, &format,
               &error)) {
    return error;
  }
  mapdb::ChangeFilter filter;
  filter.status = proto::v1::CHANGE_STATUS_PENDING;
  if (const std::string* s = request.Query("status")) {
    if (*s == "all") {
      filter.status.reset();
    } else {
      proto::v1::ChangeStatus status;
      std::string upper = "CHANGE_STATUS_";
      for (char c : *s) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      if (!proto::v1::ChangeStatus_Parse(upper, &status) ||
          status == proto::v1::CHANGE_STATUS_UNSPECIFIED) {
        return ErrorResponse(InvalidArgumentError("status '" + s->substr(0, 64) +
                                                  "' is not pending, approved, rejected, "
                                                  "applied, reverted or all"),
                             format, "status");
      }
      filter.status = status;
    }
  }
  if (const std::string* b = request.Query("bbox")) {
    StatusOr<mapdb::GeoBox> box = ParseBbox(*b);
    if (!box.ok()) return ErrorResponse(box.status(), format, "bbox");
    filter.bbox = *box;
  }
  if (const std::string* c = request.Query("class")) {
    size_t start = 0;
    while (start <= c->size()) {
      const size_t comma = c->find(',', start);
      const std::string name = c->substr(start, comma == std::string::npos ? std::string::npos
                                                                           : comma - start);
      const std::optional<LandmarkClass> cls = ParseLandmarkClass(name);
      if (!cls) {
        return ErrorResponse(InvalidArgumentError("class '" + name.substr(0, 64) +
                                                  "' is not a landmark class"),
                             format, "class");
      }
      filter.classes.push_back(*cls);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  StatusOr<size_t> limit = ParseLimit(request, 1000, 10000);
  if (!limit.ok()) return ErrorResponse(limit.status(), format, "limit");
  filter.limit = *limit;
  StatusOr<proto::v1::ChangeList> list = review.List(filter);
  if (!list.ok()) return ErrorResponse(list.status(), format);
  return NoStore(ProtoResponse(*list, format));
}

Response HandleGetChange(const Request& request, mapdb::ReviewStore& review,
                         const TokenStore& tokens) {
  Principal who;
  Format format;
  Response error;
  if (!Prepare(request, tokens, {"format"}, &who, &format, &error)) return error;
  StatusOr<int64_t> id = ChangeIdOf(request);
  if (!id.ok()) return ErrorResponse(id.status(), format, "id");
  StatusOr<proto::v1::Change> change = review.Get(*id);
  if (!change.ok()) return ErrorResponse(change.status(), format, "id");
  return NoStore(ProtoResponse(*change, format));
}

Response HandleDecideChange(const Request& request, mapdb::ReviewStore& review,
                            const TokenStore& tokens, bool approve) {
  Principal who;
  Format format;
  Response error;
  if (!Prepare(request, tokens, {"comment", "format"}, &who, &format, &error)) return error;
  StatusOr<int64_t> id = ChangeIdOf(request);
  if (!id.ok()) return ErrorResponse(id.status(), format, "id");
  StatusOr<std::string> comment = DecisionComment(request);
  if (!comment.ok()) return ErrorResponse(comment.status(), format, "comment");
  if (!approve && comment->empty()) {
    return ErrorResponse(InvalidArgumentError("a rejection needs a comment (?comment=...)"),
                         format, "comment");
  }
  StatusOr<proto::v1::Change> change =
      approve ? review.Approve(*id, who.name, *comment, NowUnixS())
              : review.Reject(*id, who.name, *comment, NowUnixS());
  if (!change.ok()) return ErrorResponse(change.status(), format, "id");
  return NoStore(ProtoResponse(*change, format));
}

Response HandleRevert(const Request& request, mapdb::ReviewStore& review,
                      const TokenStore& tokens) {
  Principal who;
  Format format;
  Response error;
  if (!Prepare(request, tokens, {"to", "comment", "format"}, &who, &format, &error)) return error;
  const StatusOr<std::string> to_text = RequireQuery(request, "to");
  if (!to_text.ok()) return ErrorResponse(to_text.status(), format, "to");
  const StatusOr<int64_t> to = ParseInt64(*to_text, "to");
  if (!to.ok()) return ErrorResponse(to.status(), format, "to");
  StatusOr<std::string> comment = DecisionComment(request);
  if (!comment.ok()) return ErrorResponse(comment.status(), format, "comment");
  StatusOr<proto::v1::RevertResult> result =
      review.Revert(Revision(*to), who.name, *comment, NowUnixS());
  if (!result.ok()) return ErrorResponse(result.status(), format, "to");
  return NoStore(ProtoResponse(*result, format));
}

Response HandleAudit(const Request& request, mapdb::ReviewStore& review,
                     const TokenStore& tokens) {
  Principal who;
  Format format;
  Response error;
  if (!Prepare(request, tokens, {"limit", "format"}, &who, &format, &error)) return error;
  StatusOr<size_t> limit = ParseLimit(request, 200, 10000);
  if (!limit.ok()) return ErrorResponse(limit.status(), format, "limit");
  StatusOr<proto::v1::AuditLog> log = review.Audit(*limit);
  if (!log.ok()) return ErrorResponse(log.status(), format);
  return NoStore(ProtoResponse(*log, format));
}

Response HandleRevisions(const Request& request, const mapdb::MapReader& map) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"limit", "format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  StatusOr<Format> format = ParseFormat(request, false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");
  StatusOr<size_t> limit = ParseLimit(request, 50, 1000);
  if (!limit.ok()) return ErrorResponse(limit.status(), *format, "limit");
  StatusOr<Revision> current = map.GetRevision();
  if (!current.ok()) return ErrorResponse(current.status(), *format);
  const int64_t since = std::max<int64_t>(0, current->value() - static_cast<int64_t>(*limit));
  StatusOr<std::vector<mapdb::RevisionInfo>> revisions =
      map.GetRevisionsSince(Revision(since), *limit);
  if (!revisions.ok()) return ErrorResponse(revisions.status(), *format);
  proto::v1::RevisionList list;
  list.set_map_revision(current->value());
  list.set_truncated(since > 0);
  for (auto it = revisions->rbegin(); it != revisions->rend(); ++it) {
    proto::v1::RevisionEntry* e = list.add_revisions();
    e->set_revision(it->revision.value());
    e->set_time_unix_s(it->time.seconds);
    e->set_author(it->author);
    e->set_comment(it->comment);
    e->set_num_changes(it->num_changes);
  }
  return NoStore(ProtoResponse(list, *format));
}

Response HandleFleetStats(const Request& request, mapdb::ObservationStore& fleet) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"format"}); !s.ok()) return ErrorResponse(s, error_format);
  StatusOr<Format> format = ParseFormat(request, false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");
  StatusOr<mapdb::FleetStats> stats = fleet.Stats();
  if (!stats.ok()) return ErrorResponse(stats.status(), *format);
  proto::v1::FleetStats out;
  out.set_batches(stats->batches);
  out.set_observations(stats->observations);
  out.set_candidates(stats->candidates);
  out.set_negative(stats->negative);
  out.set_vehicles(stats->vehicles);
  out.set_drives(stats->drives);
  out.set_merged_batch_seq(stats->merged_batch_seq);
  out.set_last_batch_seq(stats->last_batch_seq);
  out.set_pending_changes(stats->changes_by_status[proto::v1::CHANGE_STATUS_PENDING]);
  out.set_approved_changes(stats->changes_by_status[proto::v1::CHANGE_STATUS_APPROVED]);
  out.set_rejected_changes(stats->changes_by_status[proto::v1::CHANGE_STATUS_REJECTED]);
  out.set_applied_changes(stats->changes_by_status[proto::v1::CHANGE_STATUS_APPLIED]);
  out.set_reverted_changes(stats->changes_by_status[proto::v1::CHANGE_STATUS_REVERTED]);
  return NoStore(ProtoResponse(out, *format));
}

}  // namespace rl::server
