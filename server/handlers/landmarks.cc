#include "server/handlers/landmarks.h"

#include <cstdio>

#include "common/flags.h"
#include "mapdb/export_geojson.h"
#include "mapdb/landmark_proto.h"
#include "proto/landmark.pb.h"
#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {
namespace {

StatusOr<std::vector<LandmarkClass>> ParseClasses(const std::string& text) {
  std::vector<LandmarkClass> classes;
  for (const std::string& name : SplitList(text)) {
    const std::optional<LandmarkClass> c = ParseLandmarkClass(name);
    if (!c) {
      std::string valid;
      for (LandmarkClass k : AllLandmarkClasses()) {
        if (!valid.empty()) valid += ", ";
        valid += LandmarkClassName(k);
      }
      return InvalidArgumentError("class: '" + name.substr(0, 32) + "' is not one of " + valid);
    }
    classes.push_back(*c);
  }
  if (classes.empty()) return InvalidArgumentError("class: empty list");
  return classes;
}

std::string FormatKm2(double km2) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", km2);
  return buffer;
}

}  // namespace

Response HandleLandmarks(const Request& request, const mapdb::MapReader& store,
                         const MapServiceOptions& options) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"bbox", "class", "limit", "format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/true);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");

  mapdb::LandmarkQuery query;
  query.max_results = options.max_landmarks_per_query;
  const StatusOr<std::string> bbox_text = RequireQuery(request, "bbox");
  if (!bbox_text.ok()) return ErrorResponse(bbox_text.status(), *format, "bbox");
  const StatusOr<mapdb::GeoBox> box = ParseBbox(*bbox_text);
  if (!box.ok()) return ErrorResponse(box.status(), *format, "bbox");
  const double area_km2 = BoxAreaKm2(*box);
  if (area_km2 > options.max_landmark_query_area_km2) {
    return ErrorResponse(
        InvalidArgumentError("bbox: area too large: " + FormatKm2(area_km2) + " km2 > " +
                             FormatKm2(options.max_landmark_query_area_km2) + " km2 allowed"),
        *format, "bbox");
  }
  query.bbox = *box;
  if (const std::string* classes_text = request.Query("class")) {
    StatusOr<std::vector<LandmarkClass>> classes = ParseClasses(*classes_text);
    if (!classes.ok()) return ErrorResponse(classes.status(), *format, "class");
    query.classes = std::move(*classes);
  }
  if (const std::string* limit_text = request.Query("limit")) {
    const StatusOr<int64_t> limit = ParseInt64(*limit_text, "limit");
    if (!limit.ok()) return ErrorResponse(limit.status(), *format, "limit");
    if (*limit < 1 || static_cast<uint64_t>(*limit) > options.max_landmarks_per_query) {
      return ErrorResponse(InvalidArgumentError("limit: " + *limit_text + " is outside 1.." +
                                                std::to_string(options.max_landmarks_per_query)),
                           *format, "limit");
    }
    query.max_results = static_cast<size_t>(*limit);
  }

  const StatusOr<mapdb::LandmarkList> list = store.QueryLandmarks(query);
  if (!list.ok()) return ErrorResponse(list.status(), *format, "bbox");
  Response response;
  if (*format == Format::kGeoJson) {
    response.body = mapdb::LandmarksToGeoJson(list->landmarks);
    response.content_type = kGeoJsonContentType;
  } else {
    proto::v1::LandmarkList message;
    mapdb::ToProto(*list, &message);
    response = ProtoResponse(message, *format);
  }
  response.SetHeader("X-Map-Revision", std::to_string(list->map_revision.value()));
  if (list->truncated) response.SetHeader("X-Result-Truncated", "true");
  response.SetHeader("Cache-Control", "no-cache");
  return response;
}

}  // namespace rl::server
