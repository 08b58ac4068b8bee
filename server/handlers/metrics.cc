#include "server/handlers/metrics.h"

#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {

Response HandleMetrics(const Request& request, const mapdb::MapReader& store,
                       const Metrics& metrics, const TileCache* cache, double uptime_s) {
  if (Status s = CheckQueryKeys(request, {}); !s.ok()) {
    return ErrorResponse(s, ErrorFormatFor(request));
  }
  const StatusOr<mapdb::MapInfo> info = store.GetMapInfo();
  if (!info.ok()) {
    return ErrorResponse(info.status().WithContext("map store"), Format::kProtobuf, "", 503);
  }
  std::string out = metrics.RenderPrometheus();
  AppendGauge("mapserver_uptime_seconds", "Seconds since the server started.", uptime_s, &out);
  AppendGauge("mapserver_map_revision", "Global map revision served.",
              static_cast<double>(info->revision.value()), &out);
  AppendGauge("mapserver_db_size_bytes", "Size of the map database on disk.",
              static_cast<double>(info->db_size_bytes), &out);
  AppendGauge("mapserver_tiles", "Tiles that hold or held content.",
              static_cast<double>(info->tile_count), &out);
  out += "# HELP mapserver_landmarks Active landmarks in the map, by class.\n";
  out += "# TYPE mapserver_landmarks gauge\n";
  for (LandmarkClass c : AllLandmarkClasses()) {
    out += "mapserver_landmarks{class=\"" + std::string(LandmarkClassName(c)) + "\"} " +
           std::to_string(info->active_per_class[static_cast<size_t>(c)]) + "\n";
  }
  AppendGauge("mapserver_landmark_count", "Active landmarks in the map.",
              static_cast<double>(info->landmark_count), &out);
  if (cache != nullptr) {
    const TileCache::Stats stats = cache->GetStats();
    out += "# HELP mapserver_tile_cache_lookups_total Tile cache lookups, by result.\n";
    out += "# TYPE mapserver_tile_cache_lookups_total counter\n";
    out += "mapserver_tile_cache_lookups_total{result=\"hit\"} " + std::to_string(stats.hits) +
           "\n";
    out += "mapserver_tile_cache_lookups_total{result=\"miss\"} " +
           std::to_string(stats.misses) + "\n";
    AppendGauge("mapserver_tile_cache_bytes", "Bytes of encoded tiles held in memory.",
                static_cast<double>(stats.bytes), &out);
  }
  Response response;
  response.content_type = "text/plain; version=0.0.4; charset=utf-8";
  response.body = std::move(out);
  response.SetHeader("Cache-Control", "no-store");
  return response;
}

}  // namespace rl::server
