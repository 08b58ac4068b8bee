#include "tests/helpers/mapdb_fixtures.h"

#include <algorithm>
#include <string_view>

#include <gtest/gtest.h>

#include "tests/helpers/test_paths.h"

namespace rl::testing {
namespace {

uint64_t Fnv1a(std::string_view s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

ImportDigest DigestImport(const mapdb::ImportReport& report, const std::string& db_path) {
  ImportDigest d;
  std::string skipped;
  for (const mapdb::SkippedFeature& s : report.skipped) skipped += s.source_id + "\t" + s.reason + "\n";
  d.skipped = report.skipped.size();
  d.skipped_fnv1a = Fnv1a(skipped);
  const std::string rows =
      CommandOutput("sqlite3 '" + db_path + "' 'select source_id, content_hash from landmarks order by source_id'");
  d.rows = std::count(rows.begin(), rows.end(), '\n');
  d.rows_fnv1a = Fnv1a(rows);
  return d;
}

mapdb::Landmark MakePoint(const std::string& source_id, LandmarkClass c, double lat_deg,
                          double lon_deg) {
  mapdb::Landmark l;
  l.landmark_class = c;
  l.provenance.source_id = source_id;
  l.provenance.dataset = "test";
  l.geometry_wgs84 = {LatLon{lat_deg, lon_deg}};
  return l;
}

mapdb::Landmark MakeLine(const std::string& source_id, LandmarkClass c,
                         const std::vector<LatLon>& vertices) {
  mapdb::Landmark l;
  l.landmark_class = c;
  l.provenance.source_id = source_id;
  l.provenance.dataset = "test";
  l.geometry_wgs84 = vertices;
  return l;
}

std::unique_ptr<mapdb::MapStore> MakeTempStore(std::string* path,
                                               const mapdb::MapStoreOptions& options) {
  const std::string p = MakeTempDir("rl_mapdb") + "/map.sqlite";
  if (path != nullptr) *path = p;
  StatusOr<std::unique_ptr<mapdb::MapStore>> store = mapdb::OpenMapStore(p, options);
  if (!store.ok()) {
    ADD_FAILURE() << store.status().ToString();
    std::abort();
  }
  return std::move(store).value();
}

RandomEditor::RandomEditor(uint32_t seed, LatLon centre, double half_extent_deg)
    : rng_(seed), centre_(centre), half_extent_deg_(half_extent_deg) {}

LatLon RandomEditor::RandomPoint() {
  std::uniform_real_distribution<double> u(-half_extent_deg_, half_extent_deg_);
  return LatLon{centre_.lat_deg + u(rng_) * 0.6, centre_.lon_deg + u(rng_)};
}

mapdb::EditBatch RandomEditor::NextBatch(const std::vector<LandmarkId>& known_ids,
                                         int max_edits) {
  mapdb::EditBatch batch;
  batch.author = "random editor";
  std::uniform_int_distribution<int> count(1, max_edits);
  std::uniform_int_distribution<int> kind(0, 9);
  const int n = count(rng_);
  for (int i = 0; i < n; ++i) {
    const int k = kind(rng_);
    if (written_.empty() || k <= 2) {  // Add a point or a wall.
      const std::string id = "test:" + std::to_string(next_id_++);
      mapdb::Landmark l;
      if (k == 0) {
        const LatLon a = RandomPoint();
        const LatLon b{a.lat_deg + 0.002, a.lon_deg + 0.006};  // ~400 m: crosses borders.
        l = MakeLine(id, LandmarkClass::kWall, {a, b});
      } else {
        const LatLon p = RandomPoint();
        l = MakePoint(id, k == 1 ? LandmarkClass::kPole : LandmarkClass::kTree, p.lat_deg, p.lon_deg);
      }
      written_.push_back(l);
      batch.upserts.push_back(l);
      continue;
    }
    std::uniform_int_distribution<size_t> pick(0, written_.size() - 1);
    mapdb::Landmark& l = written_[pick(rng_)];
    if (k <= 4) {  // Move (often into another tile).
      const LatLon p = RandomPoint();
      if (l.geometry_wgs84.size() == 1) {
        l.geometry_wgs84[0] = p;
      } else {
        l.geometry_wgs84 = {p, LatLon{p.lat_deg - 0.001, p.lon_deg + 0.004}};
      }
      batch.upserts.push_back(l);
    } else if (k == 5) {  // Change attributes only.
      l.properties_json = "{\"note\":\"" + std::to_string(rng_() % 1000) + "\"}";
      l.covariance_en_m2 = mapdb::IsotropicCovariance(0.1 + (rng_() % 10) * 0.1);
      batch.upserts.push_back(l);
    } else if (k == 6) {  // Unchanged upsert (no-op).
      batch.upserts.push_back(l);
    } else if (k == 7) {  // Retire through an upsert of the state.
      l.state = mapdb::LandmarkState::kRetired;
      batch.upserts.push_back(l);
    } else if (k == 8) {  // Re-activate or propose.
      l.state = (rng_() % 2) ? mapdb::LandmarkState::kActive : mapdb::LandmarkState::kProposed;
      batch.upserts.push_back(l);
    } else if (!known_ids.empty()) {  // Retire by id.
      std::uniform_int_distribution<size_t> pid(0, known_ids.size() - 1);
      const LandmarkId id = known_ids[pid(rng_)];
      // Our copy of that landmark keeps its state: a later upsert of it re-activates it.
      batch.retirements.push_back(id);
    }
  }
  return batch;
}

}  // namespace rl::testing
