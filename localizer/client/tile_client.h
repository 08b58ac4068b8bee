#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/geodesy.h"
#include "common/landmark_map.h"
#include "common/status.h"
#include "localizer/client/http_transport.h"
#include "localizer/client/tile_cache.h"

namespace rl::client {

struct TileClientOptions {
  std::string base_url;                 // "http://127.0.0.1:8080".
  std::string cache_dir;                // Disk cache of tiles; empty keeps them in memory only.
  HttpTransportOptions http;
  // Tiles whose area meets the circle of this radius around the prefetch centre are kept
  // fresh. Larger: more landmarks ahead, more download per sync.
  double radius_m = 400.0;
  // The prefetch centre lies this far ahead of the vehicle along its heading, so the map ahead
  // is there before the vehicle is.
  double lookahead_m = 200.0;
  // A new position triggers a sync when it moved the centre by more than this...
  double resync_distance_m = 100.0;
  // ...or when the last sync is older than this (picks up map changes).
  double revalidate_interval_s = 30.0;
  // After a failed sync the worker waits, doubling from the first value up to the second.
  double retry_initial_s = 0.5;
  double retry_max_s = 30.0;
  Status Validate() const;
};

struct TileClientStats {
  int64_t syncs = 0;                    // Completed sync rounds.
  int64_t list_requests = 0;
  int64_t tile_downloads = 0;           // Full tiles received (200).
  int64_t not_modified = 0;             // 304 answers to If-None-Match.
  int64_t change_sets_applied = 0;      // Tiles updated through /changes?since=.
  int64_t failures = 0;                 // Failed sync rounds.
  bool server_reachable = false;        // The last sync reached the server.
  std::string last_error;
};

// The vehicle's map tile client (GET /api/v1/tiles...): pulls the tiles around and ahead of
// the vehicle into a TileCache on disk, revalidates them by revision, fetches only what
// changed (`/tiles/{id}/changes?since=`) or the full tile with If-None-Match, and follows
// border references to the master tiles of polylines that reach into the area.
//
// All network work happens on the client's own worker thread: UpdatePosition() and
// Landmarks() never wait for the network, so a slow or dead server never blocks a
// localization cycle; the localizer goes on with the tiles it has.
class TileClient {
 public:
  static StatusOr<std::unique_ptr<TileClient>> Start(const TileClientOptions& options);
  ~TileClient();
  TileClient(const TileClient&) = delete;
  TileClient& operator=(const TileClient&) = delete;

  // Where the vehicle is; heading CCW from east (the local frame's yaw). Never blocks.
  void UpdatePosition(const LatLon& position, double heading_rad);
  // Waits until a sync round that started after the last UpdatePosition() has finished, or
  // the timeout passed. For start-up, before the first localization cycle. True if synced.
  bool WaitForSync(double timeout_s);

  // The active landmarks of every cached tile, deduplicated, as a drive-log map: feature ids
  // are the map store's landmark ids; properties carry source_id and revision. Rebuilt only
  // when the cache changed (see generation()).
  std::shared_ptr<const LandmarkMap> Landmarks();
  uint64_t generation() const { return cache_->generation(); }
  TileClientStats stats() const;
  const TileCache& cache() const { return *cache_; }
  // Warnings from opening the disk cache (corrupt files dropped).
  const std::vector<std::string>& cache_warnings() const { return cache_warnings_; }

  // One synchronous sync round for a circle, on the calling thread (tools and tests).
  Status SyncArea(const LatLon& center, double radius_m);

 private:
  explicit TileClient(TileClientOptions options) : options_(std::move(options)) {}
  void WorkerLoop();
  Status SyncTile(HttpTransport& http, uint64_t tile_id, int64_t listed_revision);

  const TileClientOptions options_;
  std::unique_ptr<TileCache> cache_;
  std::vector<std::string> cache_warnings_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool have_position_ = false;
  LatLon position_;
  double heading_rad_ = 0.0;
  uint64_t position_serial_ = 0;        // Increments on every UpdatePosition().
  uint64_t synced_serial_ = 0;          // Serial of the position the last sync started from.
  TileClientStats stats_;
  std::shared_ptr<const LandmarkMap> landmarks_;
  uint64_t landmarks_generation_ = ~0ull;
  std::mutex sync_mutex_;               // One sync round at a time (worker or SyncArea).
  std::thread worker_;
};

// Converts tiles' landmarks into a drive-log map (active ones, each id once).
LandmarkMap TilesToLandmarkMap(const std::vector<proto::v1::Tile>& tiles);

}  // namespace rl::client
