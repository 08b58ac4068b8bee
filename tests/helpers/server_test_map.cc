#include "tests/helpers/server_test_map.h"

#include <cmath>

#include "tests/helpers/test_paths.h"

namespace rl::testing {

mapdb::GeoBox ServerTestArea() {
  mapdb::GeoBox box;
  box.min_lat_deg = 53.5700;
  box.max_lat_deg = 53.5808;  // 1.2 km
  box.min_lon_deg = 9.9450;
  box.max_lon_deg = 9.9632;   // 1.2 km at 53.57 N
  return box;
}

mapdb::Landmark MakePointLandmark(const std::string& source_id, LandmarkClass landmark_class,
                                  const LatLon& position) {
  mapdb::Landmark l;
  l.landmark_class = landmark_class;
  l.geometry_wgs84 = {position};
  l.covariance_en_m2 = mapdb::IsotropicCovariance(0.3);
  l.provenance.source = mapdb::LandmarkSource::kImport;
  l.provenance.source_id = source_id;
  l.provenance.dataset = "server-test";
  l.properties_json = "{\"name\":\"" + source_id + "\"}";
  return l;
}

mapdb::Landmark MakeWallLandmark(const std::string& source_id, const LatLon& from,
                                 const LatLon& to) {
  mapdb::Landmark l = MakePointLandmark(source_id, LandmarkClass::kWall, from);
  l.geometry_wgs84 = {from, to};
  return l;
}

LatLon RandomPosition(std::mt19937* rng, const mapdb::GeoBox& box) {
  std::uniform_real_distribution<double> lat(box.min_lat_deg, box.max_lat_deg);
  std::uniform_real_distribution<double> lon(box.min_lon_deg, box.max_lon_deg);
  const double lat_deg = lat(*rng);
  return LatLon{lat_deg, lon(*rng)};
}

std::vector<mapdb::Landmark> RandomLandmarks(std::mt19937* rng, int n, const mapdb::GeoBox& box,
                                             const std::string& prefix) {
  std::vector<mapdb::Landmark> landmarks;
  landmarks.reserve(static_cast<size_t>(n));
  std::uniform_real_distribution<double> length_m(20.0, 400.0);
  std::uniform_real_distribution<double> heading_rad(0.0, 2.0 * M_PI);
  for (int i = 0; i < n; ++i) {
    const std::string id = prefix + std::to_string(i);
    const LatLon p = RandomPosition(rng, box);
    if (i % 5 == 4) {
      const double len = length_m(*rng);
      const double heading = heading_rad(*rng);
      const double dlat = len * std::cos(heading) / 111320.0;
      const double dlon = len * std::sin(heading) / (111320.0 * std::cos(p.lat_deg * M_PI / 180));
      landmarks.push_back(MakeWallLandmark(id, p, LatLon{p.lat_deg + dlat, p.lon_deg + dlon}));
    } else {
      landmarks.push_back(MakePointLandmark(
          id, i % 5 == 3 ? LandmarkClass::kTree : LandmarkClass::kPole, p));
    }
  }
  return landmarks;
}

StatusOr<ServerTestMap> MakeServerTestMap(int num_landmarks, uint32_t seed) {
  ServerTestMap map;
  map.dir = MakeTempDir("rl_server_test");
  map.path = map.dir + "/map.sqlite";
  RL_ASSIGN_OR_RETURN(map.store, mapdb::OpenMapStore(map.path));
  std::mt19937 rng(seed);
  mapdb::EditBatch batch;
  batch.upserts = RandomLandmarks(&rng, num_landmarks, ServerTestArea(), "test:");
  batch.author = "server test";
  batch.comment = "synthetic map";
  RL_RETURN_IF_ERROR(map.store->Apply(batch).status());
  return map;
}

}  // namespace rl::testing
