#pragma once

// The prior map of a run served by a map server (`localizer run --map http://HOST:PORT`): a
// TileClient (localizer/client/tile_client.h) keeps the tiles around and ahead of the vehicle in
// a disk cache on its own thread; this class turns the cached tiles into map landmarks in the
// drive's local frame m for the graph localizer.
//
// Nothing here waits for the network except Start()'s bounded start-up wait: Refresh() and
// UpdatePose() only touch memory, so a slow or dead server never blocks a localization cycle.
//
// Index stability: GraphLocalizer keeps map associations by index into the landmark list it was
// given (SetMap), so the list only grows. A landmark that appears is appended; one whose
// geometry changed with the same number of vertices is updated in place; one that changed its
// number of vertices keeps its old geometry (counted in stats().updates_deferred) and one that
// disappeared (retired) stays in the list (stats().retired_kept) until the run ends.

#include <cstdint>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/geodesy.h"
#include "common/landmark_map.h"
#include "common/se2.h"
#include "common/status.h"
#include "localizer/client/tile_client.h"

namespace rl::app {

struct HttpRunMapOptions {
  client::TileClientOptions tiles;     // base_url, cache_dir, prefetch radius and look-ahead.
  // Start() waits at most this long for the first sync, before the first localization cycle.
  // Longer: a slow server still delivers the map before the start; shorter: a dead server
  // costs less start-up time (the run then starts from the disk cache).
  double startup_wait_s = 10.0;
  // Refresh() rebuilds the landmark list at most this often (drive time): converting the
  // cached tiles to frame m costs CPU in the localization thread.
  double refresh_interval_s = 1.0;
  // UpdatePose() tells the tile client the position at most this often (drive time).
  double position_interval_s = 0.5;
  Status Validate() const;
};

struct HttpRunMapStats {
  bool server_reachable_at_start = false;
  std::string startup_error;           // Why the first sync failed (empty when it did not).
  int64_t cached_tiles_at_start = 0;   // Tiles the disk cache held before the first sync.
  int64_t refreshes = 0;               // Times the landmark list changed.
  int64_t landmarks_added_after_start = 0;
  int64_t updates_in_place = 0;
  int64_t updates_deferred = 0;
  int64_t retired_kept = 0;
  client::TileClientStats tiles;       // From the tile client at the time of stats().
};

class HttpRunMap {
 public:
  // Starts the tile client at `start_in_map` (frame m, with its heading), waits up to
  // startup_wait_s for the first sync and reports to `progress` what the run starts from.
  static StatusOr<std::unique_ptr<HttpRunMap>> Start(const HttpRunMapOptions& options,
                                                     const Projection& projection,
                                                     const SE2& start_in_map,
                                                     std::ostream& progress);

  // The vehicle's pose in m at drive time t_s. Never blocks.
  void UpdatePose(double t_s, const SE2& T_map_vehicle);
  // Merges what the cache holds now into landmarks() when it changed (at most every
  // refresh_interval_s of drive time, or always when force). True when landmarks() changed.
  bool Refresh(double t_s, bool force = false);

  // The map landmarks in frame m; indices are stable for the whole run (see above).
  const std::vector<LocalMapLandmark>& landmarks() const { return landmarks_; }
  // Revision of a landmark as the vehicle holds it (0 when unknown).
  int64_t RevisionOf(const std::string& landmark_id) const;
  // Highest tile revision in the cache: the map revision the vehicle localises against.
  int64_t MapRevision() const;
  HttpRunMapStats stats() const;

 private:
  HttpRunMap(HttpRunMapOptions options, const Projection& projection)
      : options_(std::move(options)), projection_(projection) {}

  const HttpRunMapOptions options_;
  const Projection& projection_;
  std::unique_ptr<client::TileClient> client_;
  std::vector<LocalMapLandmark> landmarks_;
  std::unordered_map<std::string, size_t> index_of_;
  std::unordered_map<std::string, int64_t> revision_of_;
  uint64_t merged_generation_ = ~0ull;
  double last_refresh_t_s_ = -1e300;
  double last_position_t_s_ = -1e300;
  HttpRunMapStats stats_;
};

}  // namespace rl::app
