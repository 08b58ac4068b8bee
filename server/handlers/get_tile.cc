#include "server/handlers/get_tile.h"

#include <memory>

#include "mapdb/landmark_proto.h"
#include "proto/tile.pb.h"
#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {
namespace {

// Parses {id} and checks that it is a tile of this map's level (the field is "id").
StatusOr<TileId> ParsePathTileId(const Request& request, const mapdb::Tiling& tiling) {
  const std::string* text = request.PathParam("id");
  RL_CHECK(text != nullptr);  // The route has an {id} segment.
  RL_ASSIGN_OR_RETURN(const TileId id, mapdb::Tiling::ParseTileId(*text));
  RL_RETURN_IF_ERROR(tiling.CheckTileId(id));
  return id;
}

Response NotModified(const std::string& etag, const std::string& cache_control) {
  Response response;
  response.status = 304;
  response.SetHeader("ETag", etag);
  response.SetHeader("Cache-Control", cache_control);
  return response;
}

}  // namespace

std::string TileETag(TileId id, Revision revision, const char* format_name) {
  return "\"" + std::to_string(id.value()) + "-" + std::to_string(revision.value()) + "-" +
         format_name + "\"";
}

bool IfNoneMatchHolds(const std::string& header_value, const std::string& etag) {
  // Weak comparison: W/"x" matches "x".
  const std::string_view want = etag;
  size_t pos = 0;
  while (pos < header_value.size()) {
    while (pos < header_value.size() && (header_value[pos] == ' ' || header_value[pos] == ',' ||
                                         header_value[pos] == '\t')) {
      ++pos;
    }
    if (pos >= header_value.size()) break;
    if (header_value[pos] == '*') return true;
    if (header_value.compare(pos, 2, "W/") == 0) pos += 2;
    if (pos >= header_value.size() || header_value[pos] != '"') return false;  // Malformed.
    const size_t close = header_value.find('"', pos + 1);
    if (close == std::string::npos) return false;
    if (std::string_view(header_value).substr(pos, close - pos + 1) == want) return true;
    pos = close + 1;
  }
  return false;
}

Response HandleGetTile(const Request& request, const mapdb::MapReader& store,
                       const MapServiceOptions& options, TileCache* cache) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");
  const StatusOr<TileId> id = ParsePathTileId(request, store.tiling());
  if (!id.ok()) return ErrorResponse(id.status(), *format, "id");

  const std::string cache_control = "public, max-age=" + std::to_string(options.tile_max_age_s);
  const char* format_name = FormatName(*format);
  const char* content_type = *format == Format::kJson ? kJsonContentType : kProtobufContentType;

  // The current revision first (one indexed row): enough for a 304 or a cache hit.
  const StatusOr<mapdb::TileRef> ref = store.GetTileRef(*id);
  if (!ref.ok()) return ErrorResponse(ref.status(), *format, "id");
  std::string etag = TileETag(*id, ref->revision, format_name);
  if (const std::string* inm = request.Header("If-None-Match");
      inm != nullptr && IfNoneMatchHolds(*inm, etag)) {
    return NotModified(etag, cache_control);
  }

  Response response;
  response.content_type = content_type;
  response.SetHeader("Cache-Control", cache_control);
  const int cache_format = static_cast<int>(*format);
  if (cache != nullptr) {
    if (auto body = cache->Find(*id, cache_format, ref->revision)) {
      response.body = *body;
      response.SetHeader("ETag", std::move(etag));
      return response;
    }
  }

  const StatusOr<mapdb::Tile> tile = store.GetTile(*id);
  if (!tile.ok()) return ErrorResponse(tile.status(), *format, "id");
  proto::v1::Tile message;
  mapdb::ToProto(*tile, &message);
  Response encoded = ProtoResponse(message, *format);
  // A write may have landed between the two reads: the tag describes what is sent.
  etag = TileETag(*id, tile->revision, format_name);
  if (cache != nullptr) {
    cache->Insert(*id, cache_format, tile->revision,
                  std::make_shared<const std::string>(encoded.body));
  }
  response.body = std::move(encoded.body);
  response.SetHeader("ETag", std::move(etag));
  return response;
}

}  // namespace rl::server
