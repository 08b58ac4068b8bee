// Writes the inputs of server/bench/ingest_bench.sh into a folder: a map of poles on a grid
// (map.sqlite), a token file (tokens.txt: vehicle token "bench-vehicle-token-0123456789"), the
// ids of its tiles (tile_ids.txt) and one ObservationBatch body without its batch_id
// (batch_rest.bin: OBSERVATIONS associated observations of random landmarks), to which the
// load generator prepends a unique batch_id field per request.
//   fleet_bench_fixture OUT_DIR [LANDMARKS=20000] [OBSERVATIONS=500]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "mapdb/map_store.h"
#include "mapdb/merge_math.h"
#include "proto/observation.pb.h"

namespace rl::mapdb {
namespace {

int Run(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: fleet_bench_fixture OUT_DIR [LANDMARKS] [OBSERVATIONS]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int landmarks = argc > 2 ? std::atoi(argv[2]) : 20000;
  const int observations = argc > 3 ? std::atoi(argv[3]) : 500;
  if (landmarks < 1 || observations < 1) {
    std::fprintf(stderr, "fleet_bench_fixture: LANDMARKS and OBSERVATIONS must be >= 1\n");
    return 2;
  }
  const std::string path = dir + "/map.sqlite";
  std::remove(path.c_str());
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(path);
  if (!store.ok()) {
    std::fprintf(stderr, "fleet_bench_fixture: %s\n", store.status().ToString().c_str());
    return 1;
  }
  const LocalEnFrame frame(LatLon{53.5600, 9.9300});
  const int side = static_cast<int>(std::ceil(std::sqrt(landmarks)));
  EditBatch edit;
  edit.author = "fleet_bench_fixture";
  for (int i = 0; i < landmarks; ++i) {
    Landmark l;
    l.landmark_class = LandmarkClass::kPole;
    l.geometry_wgs84 = {frame.ToLatLon(Eigen::Vector2d(15.0 * (i % side), 15.0 * (i / side)))};
    l.provenance.source_id = "bench:" + std::to_string(i);
    edit.upserts.push_back(std::move(l));
  }
  StatusOr<EditResult> written = (*store)->Apply(edit);
  if (!written.ok()) {
    std::fprintf(stderr, "fleet_bench_fixture: %s\n", written.status().ToString().c_str());
    return 1;
  }
  std::ofstream tiles(dir + "/tile_ids.txt");
  const LatLon lo = frame.ToLatLon(Eigen::Vector2d(-1, -1));
  const LatLon hi = frame.ToLatLon(Eigen::Vector2d(15.0 * side + 1, 15.0 * side + 1));
  StatusOr<std::vector<TileRef>> refs =
      (*store)->TilesInBox(GeoBox{lo.lon_deg, lo.lat_deg, hi.lon_deg, hi.lat_deg}, 100000);
  if (!refs.ok()) {
    std::fprintf(stderr, "fleet_bench_fixture: %s\n", refs.status().ToString().c_str());
    return 1;
  }
  for (const TileRef& r : *refs) tiles << r.id.value() << "\n";
  std::ofstream(dir + "/tokens.txt") << "bench-vehicle-token-0123456789 vehicle bench-car\n";
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> pick(0, landmarks - 1);
  std::normal_distribution<double> noise(0.0, 0.05);
  proto::v1::ObservationBatch batch;
  batch.set_vehicle_id("bench-car");
  batch.set_drive_id("bench-drive");
  batch.set_start_unix_s(1.7e9);
  batch.set_end_unix_s(1.7e9 + 60);
  batch.set_map_revision(1);
  for (int k = 0; k < observations; ++k) {
    const int i = pick(rng);
    auto* a = batch.add_associated();
    a->set_landmark_id(written->upsert_ids[i].value());
    const LatLon p = frame.ToLatLon(
        Eigen::Vector2d(15.0 * (i % side) + noise(rng), 15.0 * (i / side) + noise(rng)));
    auto* g = a->add_estimated_geometry_wgs84();
    g->set_lat_deg(p.lat_deg);
    g->set_lon_deg(p.lon_deg);
    a->mutable_covariance()->set_ee_m2(0.01);
    a->mutable_covariance()->set_nn_m2(0.01);
    a->set_num_detections(4);
    a->set_first_seen_unix_s(1.7e9 + k * 0.1);
    a->set_last_seen_unix_s(1.7e9 + k * 0.1 + 0.5);
  }
  std::ofstream(dir + "/batch_rest.bin", std::ios::binary) << batch.SerializeAsString();
  std::printf("%d landmarks in %zu tiles; batch of %d observations, %zu bytes\n", landmarks,
              refs->size(), observations, batch.ByteSizeLong());
  return 0;
}

}  // namespace
}  // namespace rl::mapdb

int main(int argc, char** argv) { return rl::mapdb::Run(argc, argv); }
