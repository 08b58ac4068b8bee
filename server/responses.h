#pragma once

#include <string>

#include <google/protobuf/message.h>

#include "common/status.h"
#include "server/http_types.h"

namespace rl::server {

// The representation a client asked for with `?format=`. Protobuf is the default.
enum class Format { kProtobuf, kJson, kGeoJson };

inline constexpr char kProtobufContentType[] = "application/x-protobuf";
inline constexpr char kJsonContentType[] = "application/json";
inline constexpr char kGeoJsonContentType[] = "application/geo+json";

// Reads `?format=` (protobuf | json, and geojson where `allow_geojson`). On error, returns the
// InvalidArgument status; the error itself is then answered as Protobuf.
StatusOr<Format> ParseFormat(const Request& request, bool allow_geojson);
const char* FormatName(Format format);

// The HTTP status of a Status code: InvalidArgument/OutOfRange -> 400, NotFound -> 404,
// ResourceExhausted -> 400 (a request asking for too much), FailedPrecondition/AlreadyExists ->
// 409, Unavailable -> 503, everything else -> 500.
int HttpStatusFor(Status::Code code);

// A 200 response with `message` as binary Protobuf or its canonical JSON mapping (every field
// printed, also zeros, so people see the whole message). GeoJSON is not a Protobuf mapping:
// callers build it themselves; asking for it here is a bug.
Response ProtoResponse(const google::protobuf::Message& message, Format format);

// An error response: the HTTP status from HttpStatusFor(status.code()) unless `http_status` is
// given, and an rl.proto.v1.Error body (Protobuf, or its JSON mapping for json and geojson).
// `field` names the query parameter or path segment at fault, when there is one.
Response ErrorResponse(const Status& status, Format format, const std::string& field = "",
                       int http_status = 0);

// 405 with the Allow header and an Error body of code METHOD_NOT_ALLOWED.
Response MethodNotAllowedResponse(const std::string& method, const std::string& path,
                                  const std::string& allow, Format format);

// The format to use for an error before or without a valid `?format=`: json when the request
// asked for json or geojson, otherwise Protobuf.
Format ErrorFormatFor(const Request& request);

}  // namespace rl::server
