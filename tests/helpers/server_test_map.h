#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/status.h"
#include "mapdb/landmark.h"
#include "mapdb/map_store.h"
#include "mapdb/tiling.h"

namespace rl::testing {

// A 1.2 km x 1.2 km box in Hamburg (Eimsbuettel): about 4 x 4 level-16 tiles.
mapdb::GeoBox ServerTestArea();

mapdb::Landmark MakePointLandmark(const std::string& source_id, LandmarkClass landmark_class,
                                  const LatLon& position);
mapdb::Landmark MakeWallLandmark(const std::string& source_id, const LatLon& from,
                                 const LatLon& to);

// A uniformly random position in `box`.
LatLon RandomPosition(std::mt19937* rng, const mapdb::GeoBox& box);
// `n` random landmarks in `box`: poles and trees, every fifth a wall of 20..400 m (so some
// cross tile borders). Source ids are prefix + index.
std::vector<mapdb::Landmark> RandomLandmarks(std::mt19937* rng, int n, const mapdb::GeoBox& box,
                                             const std::string& prefix);

// A real SQLite map in a fresh temporary folder, written through the MapStore interface.
struct ServerTestMap {
  std::string dir;
  std::string path;
  std::unique_ptr<mapdb::MapStore> store;
};
// `num_landmarks` random landmarks in ServerTestArea(), imported in one revision.
StatusOr<ServerTestMap> MakeServerTestMap(int num_landmarks, uint32_t seed);

}  // namespace rl::testing
