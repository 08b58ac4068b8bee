#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"
#include "server/metrics.h"
#include "server/tile_cache.h"

namespace rl::server {

// GET /metrics
// Prometheus text exposition format 0.0.4 (the one format Prometheus reads; no ?format=):
// request counts, latency histograms and response bytes by route and status (server/metrics.h),
// the map revision, database size, active landmarks in total and per class, and the tile cache
// counters. `cache` may be null. 503 with an Error body when the map store does not answer.
Response HandleMetrics(const Request& request, const mapdb::MapReader& store,
                       const Metrics& metrics, const TileCache* cache, double uptime_s);

}  // namespace rl::server
