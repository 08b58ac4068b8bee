#include "server/handlers/map_info.h"

#include "mapdb/landmark_proto.h"
#include "proto/map.pb.h"
#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {

Response HandleMapInfo(const Request& request, const mapdb::MapReader& store) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");
  const StatusOr<mapdb::MapInfo> info = store.GetMapInfo();
  if (!info.ok()) return ErrorResponse(info.status(), *format);
  proto::v1::MapInfo message;
  mapdb::ToProto(*info, &message);
  Response response = ProtoResponse(message, *format);
  response.SetHeader("Cache-Control", "no-cache");
  return response;
}

}  // namespace rl::server
