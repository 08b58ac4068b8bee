#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "mapdb/map_store.h"
#include "mapdb/merge.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"
#include "server/auth.h"
#include "server/handlers/observations.h"
#include "server/log.h"
#include "server/map_service.h"

namespace rl::server {

struct FleetApiOptions {
  ObservationIngestOptions ingest;
  // Observation uploads per token: average per second and burst (429 beyond).
  double uploads_per_s = 50.0;
  double upload_burst = 100.0;
  // Folder of the operator web page; empty: no page.
  std::string web_root;
};

// The fleet endpoints on top of the map service: observation upload, review, revert, audit,
// revision history, fleet statistics and the web page. Register() adds their routes to a
// MapService (so they share its metrics, access log and error handling).
class FleetApi {
 public:
  FleetApi(mapdb::MapStore& map, mapdb::ObservationStore& fleet, TokenStore tokens,
           FleetApiOptions options);
  void Register(MapService* service);
  mapdb::ReviewStore& review() { return review_; }

 private:
  mapdb::MapStore& map_;
  mapdb::ObservationStore& fleet_;
  const TokenStore tokens_;
  const FleetApiOptions options_;
  RateLimiter limiter_;
  mapdb::ReviewStore review_;
};

// Runs mapdb::RunMerge every `interval_s` on a background thread until destroyed (or Stop()).
class MergeScheduler {
 public:
  MergeScheduler(mapdb::MapStore& map, mapdb::ObservationStore& fleet, mapdb::ReviewStore& review,
                 mapdb::MergeOptions options, double interval_s, const Logger* logger);
  ~MergeScheduler();
  void Stop();

 private:
  void Loop();
  mapdb::MapStore& map_;
  mapdb::ObservationStore& fleet_;
  mapdb::ReviewStore& review_;
  const mapdb::MergeOptions options_;
  const double interval_s_;
  const Logger* logger_;
  std::mutex mu_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace rl::server
