#pragma once

// The prior map of a run: a drive-log map GeoJSON (common/landmark_map.h) or a map database
// file (*.sqlite, mapdb/sqlite_map_store.h, read-only), in the drive's local frame m.

#include <string>
#include <vector>

#include "common/geodesy.h"
#include "common/landmark_map.h"
#include "common/status.h"

namespace rl::app {

struct RunMap {
  std::string source;                       // The file it came from.
  std::vector<LocalMapLandmark> landmarks;  // In frame m.
  int skipped = 0;                          // Features not usable (reported by the reader).
};

StatusOr<RunMap> LoadRunMap(const std::string& path, const Projection& projection);

}  // namespace rl::app
