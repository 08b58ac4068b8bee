// Writes the map of the web end-to-end test (tests/web/review_e2e.mjs): a few dozen landmarks,
// three drives' observations that see one pole moved by 1.5 m and a new tree, merged into
// pending changes; and a token file. Prints what the test checks as one JSON line.
//   fleet_e2e_fixture OUT_DIR
#include <cstdio>
#include <fstream>
#include <string>

#include "mapdb/landmark_proto.h"
#include "mapdb/map_store.h"
#include "mapdb/merge.h"
#include "mapdb/merge_math.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"

namespace rl::mapdb {
namespace {

constexpr char kOperatorToken[] = "e2e-operator-token-0123456789";
constexpr char kVehicleToken[] = "e2e-vehicle-token-0123456789";

int Fail(const Status& s) {
  std::fprintf(stderr, "fleet_e2e_fixture: %s\n", s.ToString().c_str());
  return 1;
}

int Run(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fleet_e2e_fixture OUT_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::string path = dir + "/map.sqlite";
  std::remove(path.c_str());
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(path);
  if (!store.ok()) return Fail(store.status());
  const LatLon origin{53.5760, 9.9558};
  const LocalEnFrame frame(origin);
  EditBatch edit;
  edit.author = "fleet_e2e_fixture";
  edit.comment = "test map";
  const LandmarkClass classes[] = {LandmarkClass::kPole, LandmarkClass::kTree, LandmarkClass::kCorner};
  for (int i = 0; i < 36; ++i) {
    Landmark l;
    l.landmark_class = classes[i % 3];
    l.geometry_wgs84 = {frame.ToLatLon(Eigen::Vector2d(25.0 * (i % 6), 25.0 * (i / 6)))};
    l.covariance_en_m2 = IsotropicCovariance(0.3);
    l.provenance.source_id = "e2e:" + std::to_string(i);
    l.provenance.dataset = "e2e";
    edit.upserts.push_back(l);
  }
  Landmark wall;
  wall.landmark_class = LandmarkClass::kWall;
  wall.geometry_wgs84 = {frame.ToLatLon(Eigen::Vector2d(-10, -10)),
                         frame.ToLatLon(Eigen::Vector2d(-10, 130))};
  wall.provenance.source_id = "e2e:wall";
  edit.upserts.push_back(wall);
  StatusOr<EditResult> written = (*store)->Apply(edit);
  if (!written.ok()) return Fail(written.status());
  const LandmarkId moved_id = written->upsert_ids[6];  // A pole at (0, 25).
  StatusOr<std::unique_ptr<ObservationStore>> fleet = ObservationStore::Open(path);
  if (!fleet.ok()) return Fail(fleet.status());
  for (int d = 0; d < 3; ++d) {
    proto::v1::ObservationBatch b;
    b.set_batch_id("e2e-batch-" + std::to_string(d));
    b.set_vehicle_id("car-" + std::to_string(d % 2));
    b.set_drive_id("drive-" + std::to_string(d));
    b.set_start_unix_s(1.7e9 + 3600 * d);
    b.set_end_unix_s(1.7e9 + 3600 * d + 600);
    auto* a = b.add_associated();
    a->set_landmark_id(moved_id.value());
    const LatLon seen = frame.ToLatLon(Eigen::Vector2d(1.5 + 0.03 * d, 25.0 - 0.02 * d));
    auto* g = a->add_estimated_geometry_wgs84();
    g->set_lat_deg(seen.lat_deg);
    g->set_lon_deg(seen.lon_deg);
    a->mutable_covariance()->set_ee_m2(0.01);
    a->mutable_covariance()->set_nn_m2(0.01);
    a->set_num_detections(8);
    a->set_first_seen_unix_s(1.7e9 + 3600 * d + 10);
    a->set_last_seen_unix_s(1.7e9 + 3600 * d + 12);
    auto* c = b.add_candidates();
    c->set_candidate_id("tree");
    c->set_landmark_class(proto::v1::LANDMARK_CLASS_TREE);
    const LatLon tree = frame.ToLatLon(Eigen::Vector2d(60.0 + 0.05 * d, 60.0));
    auto* t = c->add_geometry_wgs84();
    t->set_lat_deg(tree.lat_deg);
    t->set_lon_deg(tree.lon_deg);
    c->mutable_covariance()->set_ee_m2(0.04);
    c->mutable_covariance()->set_nn_m2(0.04);
    c->set_num_detections(6);
    c->set_first_seen_unix_s(1.7e9 + 3600 * d + 20);
    StatusOr<IngestResult> r = (*fleet)->Ingest(b, "car", 1.7e9 + 3600 * d + 700);
    if (!r.ok()) return Fail(r.status());
  }
  ReviewStore review(**store, **fleet);
  StatusOr<MergeReport> merged = RunMerge(**store, **fleet, review, MergeOptions{}, 1.7e9 + 9000);
  if (!merged.ok()) return Fail(merged.status());
  ChangeFilter filter;
  filter.status = proto::v1::CHANGE_STATUS_PENDING;
  StatusOr<proto::v1::ChangeList> pending = review.List(filter);
  if (!pending.ok()) return Fail(pending.status());
  int64_t move_id = 0;
  for (const auto& c : pending->changes()) {
    if (c.kind() == proto::v1::CHANGE_KIND_MOVE) move_id = c.id();
  }
  if (move_id == 0 || pending->changes_size() != 2) {
    return Fail(InternalError("expected a pending move and add, got " +
                              std::to_string(pending->changes_size()) + " changes"));
  }
  const StatusOr<Landmark> moved = (*store)->GetLandmark(moved_id);
  const StatusOr<TileRef> tile = (*store)->GetTileRef(moved->master_tile);
  std::ofstream(dir + "/tokens.txt") << kOperatorToken << " operator alice\n"
                                     << kVehicleToken << " vehicle car-0\n";
  std::printf("{\"move_change_id\": %lld, \"landmark_id\": %lld, \"tile_id\": \"%llu\", "
              "\"tile_revision\": %lld, \"operator_token\": \"%s\", \"landmarks\": %zu}\n",
              static_cast<long long>(move_id), static_cast<long long>(moved_id.value()),
              static_cast<unsigned long long>(tile->id.value()),
              static_cast<long long>(tile->revision.value()), kOperatorToken, edit.upserts.size());
  return 0;
}

}  // namespace
}  // namespace rl::mapdb

int main(int argc, char** argv) { return rl::mapdb::Run(argc, argv); }
