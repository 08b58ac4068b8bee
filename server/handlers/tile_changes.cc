#include "server/handlers/tile_changes.h"

#include "mapdb/landmark_proto.h"
#include "proto/tile.pb.h"
#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {

Response HandleTileChanges(const Request& request, const mapdb::MapReader& store) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"since", "format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");

  const std::string* id_text = request.PathParam("id");
  RL_CHECK(id_text != nullptr);
  const StatusOr<TileId> id = mapdb::Tiling::ParseTileId(*id_text);
  if (!id.ok()) return ErrorResponse(id.status(), *format, "id");
  if (Status s = store.tiling().CheckTileId(*id); !s.ok()) return ErrorResponse(s, *format, "id");

  const StatusOr<std::string> since_text = RequireQuery(request, "since");
  if (!since_text.ok()) return ErrorResponse(since_text.status(), *format, "since");
  const StatusOr<int64_t> since = ParseInt64(*since_text, "since");
  if (!since.ok()) return ErrorResponse(since.status(), *format, "since");
  if (*since < 0) {
    return ErrorResponse(InvalidArgumentError("since: revision " + *since_text + " is negative"),
                         *format, "since");
  }

  const StatusOr<mapdb::TileChanges> changes = store.GetTileChanges(*id, Revision(*since));
  if (!changes.ok()) {
    const bool since_fault = changes.status().code() == Status::Code::kOutOfRange;
    return ErrorResponse(changes.status(), *format, since_fault ? "since" : "id");
  }
  proto::v1::TileChanges message;
  mapdb::ToProto(*changes, &message);
  Response response = ProtoResponse(message, *format);
  response.SetHeader("Cache-Control", "no-cache");
  return response;
}

}  // namespace rl::server
