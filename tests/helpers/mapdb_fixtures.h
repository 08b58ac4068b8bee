#pragma once

// Landmark builders and random edit sequences for the map-store tests.

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mapdb/import.h"
#include "mapdb/landmark.h"
#include "mapdb/map_store.h"

namespace rl::testing {

// Hamburg, Eimsbüttel: inside the OSM extract's box.
inline constexpr double kHamburgLat = 53.5760;
inline constexpr double kHamburgLon = 9.9558;

mapdb::Landmark MakePoint(const std::string& source_id, LandmarkClass c, double lat_deg,
                          double lon_deg);
mapdb::Landmark MakeLine(const std::string& source_id, LandmarkClass c,
                         const std::vector<LatLon>& vertices);

// A fresh SQLite map store in a temporary folder (file "map.sqlite"); aborts the test on error.
std::unique_ptr<mapdb::MapStore> MakeTempStore(std::string* path = nullptr,
                                               const mapdb::MapStoreOptions& options = {});

// An import pinned as digests (FNV-1a 64): the report's skipped list ("source_id\treason\n"
// lines in its order) and the store file's (source id, content hash) rows as sqlite3 prints
// them, ordered by source id. The store at db_path must be closed.
struct ImportDigest {
  size_t skipped = 0;
  uint64_t skipped_fnv1a = 0;
  int64_t rows = 0;
  uint64_t rows_fnv1a = 0;
};
ImportDigest DigestImport(const mapdb::ImportReport& report, const std::string& db_path);

// Random edit batches over a small area (a few tiles): adds, moves across tile borders,
// property edits, walls crossing borders, retirements, re-activations, and no-op upserts.
class RandomEditor {
 public:
  RandomEditor(uint32_t seed, LatLon centre, double half_extent_deg);
  // The next batch, given the ids the store returned for earlier upserts (for retirements).
  mapdb::EditBatch NextBatch(const std::vector<LandmarkId>& known_ids, int max_edits);

 private:
  LatLon RandomPoint();
  std::mt19937 rng_;
  LatLon centre_;
  double half_extent_deg_;
  std::vector<mapdb::Landmark> written_;  // Latest content sent, one per source id.
  int next_id_ = 0;
};

}  // namespace rl::testing
