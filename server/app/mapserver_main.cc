// mapserver: serves one map database over HTTP (server/README.md).
//
//   mapserver --db map.sqlite --listen 127.0.0.1:8080 [--threads 16] [--log-level info]
//
// Shutdown: SIGTERM or SIGINT stops accepting, lets the requests in flight finish, closes the
// database and exits 0. The signals are blocked in every thread and taken by one thread with
// sigtimedwait(), so no work happens in a signal handler.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "common/flags.h"
#include "mapdb/map_store.h"
#include "server/http_server.h"
#include "server/log.h"
#include "server/map_service.h"
#include "server/handlers/review_service.h"

namespace rl::server {
namespace {

// "127.0.0.1:8080", "localhost:0", "[::1]:8080".
Status ParseListen(const std::string& text, std::string* host, int* port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    return InvalidArgumentError("--listen '" + text + "' is not HOST:PORT");
  }
  std::string h = text.substr(0, colon);
  if (h.size() >= 2 && h.front() == '[' && h.back() == ']') h = h.substr(1, h.size() - 2);
  const std::string p = text.substr(colon + 1);
  int value = 0;
  for (char c : p) {
    if (c < '0' || c > '9' || value > 65535) {
      return InvalidArgumentError("--listen '" + text + "': port '" + p + "' is not 0..65535");
    }
    value = value * 10 + (c - '0');
  }
  if (value > 65535) {
    return InvalidArgumentError("--listen '" + text + "': port '" + p + "' is not 0..65535");
  }
  *host = h;
  *port = value;
  return Status::Ok();
}

int Run(int argc, const char* const* argv) {
  std::string db;
  std::string listen = "127.0.0.1:8080";
  int64_t threads = HttpServerOptions().num_threads;
  std::string log_level = "info";
  MapServiceOptions service_options;
  int64_t max_tiles = static_cast<int64_t>(service_options.max_tiles_per_query);
  double max_area_km2 = service_options.max_landmark_query_area_km2;
  int64_t max_landmarks = static_cast<int64_t>(service_options.max_landmarks_per_query);
  int64_t tile_max_age_s = service_options.tile_max_age_s;
  int64_t cache_mib = service_options.tile_cache_bytes >> 20;
  // Fleet endpoints (server/README.md, "Fleet API"); off without --tokens.
  std::string tokens_path;
  FleetApiOptions fleet_options;
  std::string web_root;
  double merge_interval_s = 10.0;
  mapdb::MergeOptions merge_options;
  int64_t max_batch_kib = fleet_options.ingest.max_body_bytes >> 10;

  FlagParser flags("mapserver",
                   "Serves a map database over HTTP: tiles, tile changes, landmarks, map info "
                   "(Protobuf, ?format=json), /healthz and /metrics. Stops cleanly on SIGTERM.");
  flags.AddString("db", &db, "map database (SQLite file, as written by mapctl import)", true);
  flags.AddString("listen", &listen, "HOST:PORT to listen on (port 0: any free port)");
  flags.AddInt("threads", &threads,
               "worker threads; each open keep-alive connection holds one");
  flags.AddString("log-level", &log_level,
                  "debug | info (one access line per request) | warning | error | off");
  flags.AddInt("max-tiles", &max_tiles, "most tiles one tile-list query may span");
  flags.AddDouble("max-area-km2", &max_area_km2, "largest bbox of a landmark query, km2");
  flags.AddInt("max-landmarks", &max_landmarks, "most landmarks in one landmark answer");
  flags.AddInt("tile-max-age-s", &tile_max_age_s, "Cache-Control max-age of tiles, s");
  flags.AddInt("tile-cache-mib", &cache_mib, "memory for encoded tiles, MiB (0: no cache)");
  flags.AddString("tokens", &tokens_path,
                  "bearer tokens, one '<token> <role> <name>' per line (role vehicle|operator): "
                  "enables observation upload, review, revert and audit; opens the map writable");
  flags.AddString("web-root", &web_root, "folder of the operator web page served at / (web/build.sh)");
  flags.AddDouble("merge-interval-s", &merge_interval_s,
                  "seconds between fleet merge passes (0: never; then use mapctl merge)");
  flags.AddDouble("auto-apply-max-m", &merge_options.auto_apply_max_offset_m,
                  "refinements moving a landmark less than this are applied without review, m");
  flags.AddInt("max-batch-kib", &max_batch_kib, "largest observation upload, KiB (413 beyond)");
  flags.AddDouble("uploads-per-s", &fleet_options.uploads_per_s,
                  "observation uploads per token and second (429 beyond; bursts of twice that)");
  bool help = false;
  if (Status s = flags.Parse(argc, argv, &help); !s.ok()) {
    std::fprintf(stderr, "mapserver: %s\n\n%s", s.message().c_str(), flags.Usage().c_str());
    return 2;
  }
  if (help) {
    std::fputs(flags.Usage().c_str(), stdout);
    return 0;
  }
  const StatusOr<LogLevel> level = ParseLogLevel(log_level);
  if (!level.ok()) {
    std::fprintf(stderr, "mapserver: --log-level: %s\n", level.status().message().c_str());
    return 2;
  }
  const Logger logger(*level);

  HttpServerOptions http_options;
  if (Status s = ParseListen(listen, &http_options.host, &http_options.port); !s.ok()) {
    std::fprintf(stderr, "mapserver: %s\n", s.message().c_str());
    return 2;
  }
  http_options.num_threads = static_cast<int>(threads);
  service_options.max_tiles_per_query = static_cast<size_t>(std::max<int64_t>(0, max_tiles));
  service_options.max_landmark_query_area_km2 = max_area_km2;
  service_options.max_landmarks_per_query =
      static_cast<size_t>(std::max<int64_t>(0, max_landmarks));
  service_options.tile_max_age_s = static_cast<int>(tile_max_age_s);
  service_options.tile_cache_bytes = cache_mib << 20;
  fleet_options.ingest.max_body_bytes = max_batch_kib << 10;
  fleet_options.upload_burst = 2.0 * fleet_options.uploads_per_s;
  fleet_options.web_root = web_root;
  std::optional<TokenStore> tokens;
  if (!tokens_path.empty()) {
    StatusOr<TokenStore> loaded = TokenStore::Load(tokens_path);
    if (!loaded.ok()) {
      std::fprintf(stderr, "mapserver: --tokens: %s\n", loaded.status().message().c_str());
      return 2;
    }
    tokens = std::move(*loaded);
    // Uploads are bigger than any GET; the observation handler enforces its own limit.
    http_options.max_body_bytes =
        std::max<int64_t>(http_options.max_body_bytes, fleet_options.ingest.max_body_bytes + 4096);
  }
  if (!(merge_interval_s >= 0.0) || !(fleet_options.uploads_per_s > 0.0) || max_batch_kib < 1) {
    std::fprintf(stderr, "mapserver: --merge-interval-s must be >= 0, --uploads-per-s > 0, "
                         "--max-batch-kib >= 1\n");
    return 2;
  }
  for (const Status& s : {http_options.Validate(), service_options.Validate()}) {
    if (!s.ok()) {
      std::fprintf(stderr, "mapserver: %s\n", s.message().c_str());
      return 2;
    }
  }

  // Block the stop signals before any thread starts, so every thread inherits the mask and only
  // the waiter below receives them. SIGPIPE from a client that hung up must not kill us.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  mapdb::MapStoreOptions store_options;
  store_options.read_only = !tokens.has_value();
  store_options.create_if_missing = false;
  store_options.max_read_connections = http_options.num_threads;
  StatusOr<std::unique_ptr<mapdb::MapStore>> store = mapdb::OpenMapStore(db, store_options);
  if (!store.ok()) {
    logger.Log(LogLevel::kError, "cannot open map '" + db + "': " + store.status().message());
    return 1;
  }
  std::unique_ptr<mapdb::ObservationStore> fleet_store;
  if (tokens) {
    StatusOr<std::unique_ptr<mapdb::ObservationStore>> opened = mapdb::ObservationStore::Open(db);
    if (!opened.ok()) {
      logger.Log(LogLevel::kError, "cannot open fleet tables of '" + db + "': " +
                                       opened.status().message());
      return 1;
    }
    fleet_store = std::move(*opened);
  }
  int exit_code = 0;
  {
    MapService service(**store, service_options, &logger);
    std::unique_ptr<FleetApi> fleet;
    std::unique_ptr<MergeScheduler> merger;
    if (tokens) {
      fleet = std::make_unique<FleetApi>(**store, *fleet_store, std::move(*tokens), fleet_options);
      fleet->Register(&service);
      if (merge_interval_s > 0) {
        merger = std::make_unique<MergeScheduler>(**store, *fleet_store, fleet->review(),
                                                  merge_options, merge_interval_s, &logger);
      }
    } else if (!web_root.empty()) {
      logger.Log(LogLevel::kWarning, "--web-root needs --tokens (the page reviews changes)");
    }
    HttpServer http(
        http_options, [&service](Request& r) { return service.Handle(r); },
        [&service](const Request& r, int status) {
          return service.HandleTransportError(r, status);
        });
    const StatusOr<int> port = http.Bind();
    if (!port.ok()) {
      logger.Log(LogLevel::kError, port.status().message());
      return 1;
    }
    const StatusOr<Revision> revision = (*store)->GetRevision();
    logger.Log(LogLevel::kInfo,
               "mapserver listening on " + http_options.host + ":" + std::to_string(*port) +
                   " with " + std::to_string(http_options.num_threads) + " threads; map " + db +
                   " at revision " +
                   (revision.ok() ? std::to_string(revision->value()) : "?"));

    std::atomic<bool> served{false};
    std::thread waiter([&] {
      const timespec poll{0, 200 * 1000 * 1000};
      while (!served) {
        const int sig = sigtimedwait(&stop_signals, nullptr, &poll);
        if (sig == SIGTERM || sig == SIGINT) {
          logger.Log(LogLevel::kInfo, std::string("received ") +
                                          (sig == SIGTERM ? "SIGTERM" : "SIGINT") +
                                          "; finishing requests in flight");
          http.Stop();
          return;
        }
      }
    });
    if (Status s = http.Serve(); !s.ok()) {
      logger.Log(LogLevel::kError, s.message());
      exit_code = 1;
    }
    served = true;
    waiter.join();
    if (merger) merger->Stop();
  }
  store->reset();  // Closes the database after the last request finished.
  logger.Log(LogLevel::kInfo, "mapserver stopped");
  return exit_code;
}

}  // namespace
}  // namespace rl::server

int main(int argc, char** argv) { return rl::server::Run(argc, argv); }
