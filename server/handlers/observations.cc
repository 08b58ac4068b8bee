#include "server/handlers/observations.h"

#include <chrono>
#include <cmath>
#include <string>

#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {
namespace {

double NowUnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool IsProtobufType(const std::string* content_type) {
  if (content_type == nullptr) return false;
  const std::string type = content_type->substr(0, content_type->find(';'));
  return type == "application/x-protobuf" || type == "application/protobuf" ||
         type == "application/octet-stream";
}

}  // namespace

Response HandlePostObservations(const Request& request, mapdb::ObservationStore& store,
                                const TokenStore& tokens, RateLimiter* rate_limiter,
                                const ObservationIngestOptions& options) {
  const Format error_format = ErrorFormatFor(request);
  int http_status = 0;
  const StatusOr<Principal> who = tokens.Authenticate(request, Role::kVehicle, &http_status);
  if (!who.ok()) return AuthErrorResponse(who.status(), http_status, request);
  if (Status s = CheckQueryKeys(request, {"format"}); !s.ok()) return ErrorResponse(s, error_format);
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");
  double retry_after_s = 0.0;
  if (rate_limiter != nullptr && !rate_limiter->Allow(who->name, &retry_after_s)) {
    Response r = ErrorResponse(
        ResourceExhaustedError("rate limit of '" + who->name + "' exceeded; retry in " +
                               std::to_string(static_cast<int>(std::ceil(retry_after_s))) + " s"),
        *format, "", 429);
    r.SetHeader("Retry-After", std::to_string(static_cast<int>(std::ceil(retry_after_s))));
    return r;
  }
  if (static_cast<int64_t>(request.body.size()) > options.max_body_bytes) {
    return ErrorResponse(ResourceExhaustedError("body of " + std::to_string(request.body.size()) +
                                                " bytes is larger than the limit of " +
                                                std::to_string(options.max_body_bytes) +
                                                " bytes; split the batch"),
                         *format, "body", 413);
  }
  if (!IsProtobufType(request.Header("Content-Type"))) {
    const std::string* type = request.Header("Content-Type");
    return ErrorResponse(InvalidArgumentError("Content-Type '" + (type ? *type : std::string()) +
                                              "' is not application/x-protobuf"),
                         *format, "Content-Type", 415);
  }
  if (request.body.empty()) {
    return ErrorResponse(InvalidArgumentError("empty body; expected an rl.proto.v1.ObservationBatch"),
                         *format, "body");
  }
  proto::v1::ObservationBatch batch;
  if (!batch.ParseFromString(request.body)) {
    return ErrorResponse(
        InvalidArgumentError("body (" + std::to_string(request.body.size()) +
                             " bytes) is not a valid rl.proto.v1.ObservationBatch (malformed or "
                             "truncated Protobuf)"),
        *format, "body");
  }
  const StatusOr<mapdb::IngestResult> result =
      store.Ingest(batch, who->name, NowUnixS(), options.limits);
  if (!result.ok()) {
    const Status& s = result.status();
    const int code = s.code() == Status::Code::kResourceExhausted ? 413 : 0;
    return ErrorResponse(s.WithContext("batch '" + batch.batch_id().substr(0, 128) + "'"),
                         *format, "body", code);
  }
  proto::v1::ObservationBatchAck ack;
  ack.set_batch_id(batch.batch_id());
  ack.set_duplicate(result->duplicate);
  Response response = ProtoResponse(ack, *format);
  response.status = result->duplicate ? 200 : 201;
  response.SetHeader("Cache-Control", "no-store");
  return response;
}

}  // namespace rl::server
