#pragma once

#include <cstddef>
#include <cstdint>

#include "common/status.h"

namespace rl::server {

// Limits and cache settings of the map API. The defaults suit vehicles that fetch the tiles
// around them; an operator's map view of a whole city needs the larger landmark limits.
struct MapServiceOptions {
  // Largest number of grid cells a tile-list query (bbox or circle) may span; more is a 400
  // ("area too large"). 1024 level-16 tiles are ~136 km2 at Hamburg's latitude.
  size_t max_tiles_per_query = 1024;
  // Largest bbox of a landmark query, km2; more is a 400. Bounds the work of one request.
  double max_landmark_query_area_km2 = 25.0;
  // Landmarks one answer holds at most; more set `truncated` (and X-Result-Truncated).
  size_t max_landmarks_per_query = 100000;
  // Cache-Control max-age of a tile, s. Longer lets HTTP caches answer without asking, at the
  // price of serving a tile up to this old after a map update; clients revalidate with
  // If-None-Match either way.
  int tile_max_age_s = 60;
  // Bytes of encoded tiles kept in memory (0 disables the cache).
  int64_t tile_cache_bytes = 64 << 20;

  Status Validate() const {
    if (max_tiles_per_query < 1) return InvalidArgumentError("max_tiles_per_query < 1");
    if (!(max_landmark_query_area_km2 > 0.0)) {
      return InvalidArgumentError("max_landmark_query_area_km2 must be > 0");
    }
    if (max_landmarks_per_query < 1) return InvalidArgumentError("max_landmarks_per_query < 1");
    if (tile_max_age_s < 0) return InvalidArgumentError("tile_max_age_s < 0");
    if (tile_cache_bytes < 0) return InvalidArgumentError("tile_cache_bytes < 0");
    return Status::Ok();
  }
};

}  // namespace rl::server
