#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "mapdb/map_store.h"
#include "server/http_types.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/router.h"
#include "server/service_options.h"
#include "server/tile_cache.h"

namespace rl::server {

// The map API: the routes of every endpoint (server/handlers/), bound to one read-only map
// store. Handle() routes a request, runs its handler, answers unknown routes (404) and wrong
// methods (405 with Allow), turns a handler that throws into a 500, counts the request in the
// metrics and writes the access log line:
//   access method=GET path=/api/v1/tiles/123 status=200 bytes=5120 latency_ms=0.231
//          route=/api/v1/tiles/{id} remote=127.0.0.1          (one line)
// Thread-safe: handlers are functions of the request and the store, the metrics and the tile
// cache lock internally.
class MapService {
 public:
  // `store` and `logger` must outlive the service; `logger` may be null (no access log).
  MapService(const mapdb::MapReader& store, MapServiceOptions options, const Logger* logger);

  Response Handle(Request& request);
  // The answer to a request the transport rejected before routing (see HttpServer).
  Response HandleTransportError(const Request& partial, int status);

  const Metrics& metrics() const { return metrics_; }
  const Router& router() const { return router_; }
  // Adds a route served like the built-in ones (metrics, access log, 404/405). Call before
  // serving: the router is not locked.
  void AddRoute(std::string method, std::string pattern, Handler handler);

 private:
  void Finish(const Request& request, const std::string& route, const Response& response,
              std::chrono::steady_clock::time_point start);

  const mapdb::MapReader& store_;
  const MapServiceOptions options_;
  const Logger* logger_;
  const std::chrono::steady_clock::time_point started_;
  std::unique_ptr<TileCache> cache_;
  Metrics metrics_;
  Router router_;
};

// The request line as logged: path and decoded query, control characters escaped (\xNN) so
// that a hostile path cannot forge log lines, cut at 512 bytes.
std::string PathForLog(const Request& request);

}  // namespace rl::server
