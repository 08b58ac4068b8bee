#include "server/responses.h"

#include <google/protobuf/util/json_util.h>

#include "mapdb/landmark_proto.h"
#include "proto/map.pb.h"

namespace rl::server {
namespace {

Response Serialize(const google::protobuf::Message& message, Format format) {
  Response response;
  if (format == Format::kProtobuf) {
    response.content_type = kProtobufContentType;
    message.SerializeToString(&response.body);
    return response;
  }
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  const auto status = google::protobuf::util::MessageToJsonString(message, &response.body, options);
  // Printing a valid message cannot fail; if it does, it is a server fault.
  RL_CHECK(status.ok());
  response.body += '\n';
  response.content_type = kJsonContentType;
  return response;
}

}  // namespace

StatusOr<Format> ParseFormat(const Request& request, bool allow_geojson) {
  const std::string* value = request.Query("format");
  if (value == nullptr || *value == "protobuf" || *value == "pb") return Format::kProtobuf;
  if (*value == "json") return Format::kJson;
  if (*value == "geojson" && allow_geojson) return Format::kGeoJson;
  return InvalidArgumentError("format: '" + value->substr(0, 32) + "' is not one of " +
                              (allow_geojson ? "protobuf, json, geojson" : "protobuf, json"));
}

const char* FormatName(Format format) {
  switch (format) {
    case Format::kProtobuf: return "protobuf";
    case Format::kJson: return "json";
    case Format::kGeoJson: return "geojson";
  }
  return "?";
}

Format ErrorFormatFor(const Request& request) {
  const std::string* value = request.Query("format");
  if (value != nullptr && (*value == "json" || *value == "geojson")) return Format::kJson;
  return Format::kProtobuf;
}

int HttpStatusFor(Status::Code code) {
  using C = Status::Code;
  switch (code) {
    case C::kOk: return 200;
    case C::kInvalidArgument:
    case C::kOutOfRange:
    case C::kResourceExhausted: return 400;
    case C::kNotFound: return 404;
    case C::kAlreadyExists:
    case C::kFailedPrecondition: return 409;
    case C::kPermissionDenied: return 403;
    case C::kUnavailable: return 503;
    case C::kDataLoss:
    case C::kInternal: return 500;
  }
  return 500;
}

Response ProtoResponse(const google::protobuf::Message& message, Format format) {
  RL_CHECK(format != Format::kGeoJson);
  return Serialize(message, format);
}

Response ErrorResponse(const Status& status, Format format, const std::string& field,
                       int http_status) {
  proto::v1::Error error;
  mapdb::ToProto(status, field, &error);
  Response response = Serialize(error, format == Format::kProtobuf ? format : Format::kJson);
  response.status = http_status != 0 ? http_status : HttpStatusFor(status.code());
  response.SetHeader("Cache-Control", "no-store");
  return response;
}

Response MethodNotAllowedResponse(const std::string& method, const std::string& path,
                                  const std::string& allow, Format format) {
  proto::v1::Error error;
  error.set_code(proto::v1::ERROR_CODE_METHOD_NOT_ALLOWED);
  error.set_message("method " + method + " is not allowed on " + path + "; allowed: " + allow);
  Response response = Serialize(error, format == Format::kProtobuf ? format : Format::kJson);
  response.status = 405;
  response.SetHeader("Allow", allow);
  response.SetHeader("Cache-Control", "no-store");
  return response;
}

}  // namespace rl::server
