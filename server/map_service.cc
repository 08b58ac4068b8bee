#include "server/map_service.h"

#include <cstdio>
#include <exception>

#include "server/handlers/get_tile.h"
#include "server/handlers/healthz.h"
#include "server/handlers/landmarks.h"
#include "server/handlers/list_tiles.h"
#include "server/handlers/map_info.h"
#include "server/handlers/metrics.h"
#include "server/handlers/tile_changes.h"
#include "server/responses.h"

namespace rl::server {
namespace {

constexpr size_t kMaxLoggedPathBytes = 512;

void AppendEscaped(const std::string& text, std::string* out) {
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f || c == ' ' || c == '"' || c == '\\') {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      *out += hex;
    } else {
      *out += ch;
    }
  }
}

}  // namespace

std::string PathForLog(const Request& request) {
  std::string out;
  AppendEscaped(request.path, &out);
  char separator = '?';
  for (const auto& [key, value] : request.query) {
    out += separator;
    separator = '&';
    AppendEscaped(key, &out);
    out += '=';
    AppendEscaped(value, &out);
  }
  if (out.size() > kMaxLoggedPathBytes) {
    out.resize(kMaxLoggedPathBytes);
    out += "...";
  }
  return out;
}

MapService::MapService(const mapdb::MapReader& store, MapServiceOptions options,
                       const Logger* logger)
    : store_(store),
      options_(std::move(options)),
      logger_(logger),
      started_(std::chrono::steady_clock::now()) {
  RL_CHECK(options_.Validate().ok());
  if (options_.tile_cache_bytes > 0) cache_ = std::make_unique<TileCache>(options_.tile_cache_bytes);
  const mapdb::MapReader& s = store_;
  const MapServiceOptions& o = options_;
  TileCache* cache = cache_.get();
  router_.Add("GET", "/api/v1/tiles/{id}",
              [&s, &o, cache](const Request& r) { return HandleGetTile(r, s, o, cache); });
  router_.Add("GET", "/api/v1/tiles",
              [&s, &o](const Request& r) { return HandleListTiles(r, s, o); });
  router_.Add("GET", "/api/v1/tiles/{id}/changes",
              [&s](const Request& r) { return HandleTileChanges(r, s); });
  router_.Add("GET", "/api/v1/landmarks",
              [&s, &o](const Request& r) { return HandleLandmarks(r, s, o); });
  router_.Add("GET", "/api/v1/map", [&s](const Request& r) { return HandleMapInfo(r, s); });
  router_.Add("GET", "/healthz", [&s](const Request& r) { return HandleHealthz(r, s); });
  router_.Add("GET", "/metrics", [this, &s, cache](const Request& r) {
    const double uptime_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    return HandleMetrics(r, s, metrics_, cache, uptime_s);
  });
}

void MapService::AddRoute(std::string method, std::string pattern, Handler handler) {
  router_.Add(std::move(method), std::move(pattern), std::move(handler));
}

Response MapService::Handle(Request& request) {
  const auto start = std::chrono::steady_clock::now();
  const Router::Result route = router_.Route(&request);
  Response response;
  switch (route.outcome) {
    case Router::Outcome::kMatched:
      try {
        response = (*route.handler)(request);
      } catch (const std::exception& e) {
        if (logger_ != nullptr) {
          logger_->Log(LogLevel::kError, "handler " + route.route + " threw: " + e.what());
        }
        response = ErrorResponse(InternalError("internal server error"), ErrorFormatFor(request));
      }
      break;
    case Router::Outcome::kNotFound:
      response = ErrorResponse(
          NotFoundError("no route for " + request.path.substr(0, 128) +
                        "; the API is under /api/v1 (tiles, landmarks, map), plus /healthz and "
                        "/metrics"),
          ErrorFormatFor(request), "path");
      break;
    case Router::Outcome::kMethodNotAllowed:
      response = MethodNotAllowedResponse(request.method, route.route, route.allow,
                                          ErrorFormatFor(request));
      break;
  }
  Finish(request, route.route, response, start);
  return response;
}

Response MapService::HandleTransportError(const Request& partial, int status) {
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  switch (status) {
    case 413: message = "request body larger than the server accepts"; break;
    case 414: message = "request URI too long"; break;
    case 400: message = "malformed HTTP request"; break;
    case 404: message = "no route for " + partial.path.substr(0, 128); break;
    default: message = "request rejected by the HTTP layer"; break;
  }
  const Status::Code code = status >= 500 ? Status::Code::kInternal
                            : status == 404 ? Status::Code::kNotFound
                            : status == 413 ? Status::Code::kResourceExhausted
                                            : Status::Code::kInvalidArgument;
  Response response =
      ErrorResponse(Status(code, message), ErrorFormatFor(partial), "", status);
  Finish(partial, "transport", response, start);
  return response;
}

void MapService::Finish(const Request& request, const std::string& route,
                        const Response& response, std::chrono::steady_clock::time_point start) {
  const double latency_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  metrics_.Record(route, response.status, latency_s, response.body.size());
  if (response.status >= 500 && logger_ != nullptr) {
    logger_->Log(LogLevel::kError, "server fault: status=" + std::to_string(response.status) +
                                       " on " + PathForLog(request));
  }
  if (logger_ == nullptr || !logger_->Enabled(LogLevel::kInfo)) return;
  char numbers[96];
  std::snprintf(numbers, sizeof(numbers), " status=%d bytes=%zu latency_ms=%.3f route=",
                response.status, response.body.size(), latency_s * 1e3);
  std::string line = "access method=";
  AppendEscaped(request.method.substr(0, 16), &line);
  line += " path=";
  line += PathForLog(request);
  line += numbers;
  line += route;
  if (!request.remote_addr.empty()) {
    line += " remote=";
    AppendEscaped(request.remote_addr, &line);
  }
  logger_->Log(LogLevel::kInfo, line);
}

}  // namespace rl::server
