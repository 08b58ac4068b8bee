#include "server/handlers/list_tiles.h"

#include "mapdb/landmark_proto.h"
#include "proto/tile.pb.h"
#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {
namespace {

// The refs of a circle query, or the status and the parameter at fault.
StatusOr<std::vector<mapdb::TileRef>> TilesInCircle(const Request& request,
                                                    const mapdb::MapReader& store,
                                                    const MapServiceOptions& options,
                                                    std::string* field) {
  double values[3];
  const char* const kNames[3] = {"lat", "lon", "radius_m"};
  for (int i = 0; i < 3; ++i) {
    *field = kNames[i];
    RL_ASSIGN_OR_RETURN(const std::string text, RequireQuery(request, kNames[i]));
    RL_ASSIGN_OR_RETURN(values[i], ParseFiniteDouble(text, kNames[i]));
  }
  const LatLon centre{values[0], values[1]};
  *field = "lat";
  if (centre.lat_deg < -90.0 || centre.lat_deg > 90.0) {
    return InvalidArgumentError("lat: " + std::to_string(centre.lat_deg) +
                                " is outside [-90, 90]");
  }
  *field = "lon";
  if (centre.lon_deg < -180.0 || centre.lon_deg > 180.0) {
    return InvalidArgumentError("lon: " + std::to_string(centre.lon_deg) +
                                " is outside [-180, 180]");
  }
  *field = "radius_m";
  if (!(values[2] > 0.0)) {
    return InvalidArgumentError("radius_m: must be > 0, got " + *request.Query("radius_m"));
  }
  return store.TilesInCircle(centre, values[2], options.max_tiles_per_query);
}

}  // namespace

Response HandleListTiles(const Request& request, const mapdb::MapReader& store,
                         const MapServiceOptions& options) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"bbox", "lat", "lon", "radius_m", "format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");

  const bool has_bbox = request.Query("bbox") != nullptr;
  const bool has_circle = request.Query("lat") != nullptr || request.Query("lon") != nullptr ||
                          request.Query("radius_m") != nullptr;
  if (has_bbox == has_circle) {
    return ErrorResponse(InvalidArgumentError(has_bbox ? "give either bbox or lat/lon/radius_m, "
                                                         "not both"
                                                       : "missing area: give bbox=minlon,minlat,"
                                                         "maxlon,maxlat or lat, lon and radius_m"),
                         *format, has_bbox ? "bbox" : "");
  }

  // Read the revision before the refs: the list is at least as new as the revision it names.
  const StatusOr<Revision> revision = store.GetRevision();
  if (!revision.ok()) return ErrorResponse(revision.status(), *format);

  std::string field = "bbox";
  StatusOr<std::vector<mapdb::TileRef>> refs = InvalidArgumentError("unset");
  if (has_bbox) {
    const StatusOr<mapdb::GeoBox> box = ParseBbox(*request.Query("bbox"));
    if (!box.ok()) return ErrorResponse(box.status(), *format, "bbox");
    refs = store.TilesInBox(*box, options.max_tiles_per_query);
  } else {
    refs = TilesInCircle(request, store, options, &field);
  }
  if (!refs.ok()) {
    Status status = refs.status();
    if (status.code() == Status::Code::kResourceExhausted) {
      status = status.WithContext("area too large (at most " +
                                  std::to_string(options.max_tiles_per_query) + " tiles)");
    }
    return ErrorResponse(status, *format, field);
  }
  proto::v1::TileList message;
  mapdb::ToProto(*refs, store.tiling().level(), *revision, &message);
  Response response = ProtoResponse(message, *format);
  response.SetHeader("Cache-Control", "no-cache");
  return response;
}

}  // namespace rl::server
