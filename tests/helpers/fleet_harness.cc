#include "tests/helpers/fleet_harness.h"

#include <chrono>
#include <cmath>

#include "mapdb/merge_math.h"
#include "tests/helpers/test_paths.h"

namespace rl::testing {

std::string FleetTokenFileText() {
  return std::string("# test tokens\n") + kVehicleToken + " vehicle car-1\n" + kOperatorToken +
         " operator alice\n";
}

StatusOr<FleetMap> MakeFleetMap(const std::vector<mapdb::Landmark>& landmarks) {
  FleetMap m;
  m.dir = MakeTempDir();
  m.path = m.dir + "/map.sqlite";
  RL_ASSIGN_OR_RETURN(m.store, mapdb::OpenMapStore(m.path));
  if (!landmarks.empty()) {
    mapdb::EditBatch batch;
    batch.upserts = landmarks;
    batch.author = "test";
    batch.comment = "fleet test map";
    RL_ASSIGN_OR_RETURN(const mapdb::EditResult r, m.store->Apply(batch));
    m.ids = r.upsert_ids;
  }
  RL_ASSIGN_OR_RETURN(m.fleet, mapdb::ObservationStore::Open(m.path));
  return m;
}

proto::v1::ObservationBatch MakeBatch(const std::string& batch_id, const std::string& drive_id,
                                      const std::string& vehicle_id, double offset_s) {
  proto::v1::ObservationBatch b;
  b.set_batch_id(batch_id);
  b.set_drive_id(drive_id);
  b.set_vehicle_id(vehicle_id);
  b.set_start_unix_s(1.7e9 + offset_s);
  b.set_end_unix_s(1.7e9 + offset_s + 60.0);
  b.set_map_revision(1);
  return b;
}

void AddAssociated(proto::v1::ObservationBatch* b, LandmarkId landmark_id, const LatLon& p,
                   double sigma_m, double t_unix_s) {
  proto::v1::AssociatedObservation* a = b->add_associated();
  a->set_landmark_id(landmark_id.value());
  a->set_map_revision(1);
  proto::v1::LatLon* g = a->add_estimated_geometry_wgs84();
  g->set_lat_deg(p.lat_deg);
  g->set_lon_deg(p.lon_deg);
  a->mutable_covariance()->set_ee_m2(sigma_m * sigma_m);
  a->mutable_covariance()->set_nn_m2(sigma_m * sigma_m);
  a->set_num_detections(5);
  a->set_first_seen_unix_s(t_unix_s);
  a->set_last_seen_unix_s(t_unix_s + 1.0);
}

void AddCandidate(proto::v1::ObservationBatch* b, const std::string& candidate_id,
                  proto::v1::LandmarkClass c, const LatLon& p, double sigma_m, double t_unix_s) {
  proto::v1::LandmarkCandidate* k = b->add_candidates();
  k->set_candidate_id(candidate_id);
  k->set_landmark_class(c);
  proto::v1::LatLon* g = k->add_geometry_wgs84();
  g->set_lat_deg(p.lat_deg);
  g->set_lon_deg(p.lon_deg);
  k->mutable_covariance()->set_ee_m2(sigma_m * sigma_m);
  k->mutable_covariance()->set_nn_m2(sigma_m * sigma_m);
  k->set_num_detections(4);
  k->set_first_seen_unix_s(t_unix_s);
}

void AddNegative(proto::v1::ObservationBatch* b, LandmarkId landmark_id,
                 double expected_detections, double t_unix_s) {
  proto::v1::NegativeEvidence* n = b->add_negative();
  n->set_landmark_id(landmark_id.value());
  n->set_num_passes(1);
  n->set_expected_detections(expected_detections);
  n->set_last_checked_unix_s(t_unix_s);
}

LatLon Offset(const LatLon& p, double east_m, double north_m) {
  return mapdb::LocalEnFrame(p).ToLatLon(Eigen::Vector2d(east_m, north_m));
}

double DistanceM(const LatLon& a, const LatLon& b) {
  return mapdb::LocalEnFrame(a).ToEn(b).norm();
}

StatusOr<std::unique_ptr<FleetServer>> FleetServer::Start(FleetMap* map,
                                                          server::FleetApiOptions options) {
  std::unique_ptr<FleetServer> s(new FleetServer());
  RL_ASSIGN_OR_RETURN(server::TokenStore tokens,
                      server::TokenStore::Parse(FleetTokenFileText(), "test tokens"));
  s->service_ = std::make_unique<server::MapService>(*map->store, server::MapServiceOptions{},
                                                     &s->logger_);
  s->api_ = std::make_unique<server::FleetApi>(*map->store, *map->fleet, std::move(tokens),
                                               std::move(options));
  s->api_->Register(s->service_.get());
  server::HttpServerOptions http_options;
  http_options.host = "127.0.0.1";
  http_options.port = 0;
  http_options.max_body_bytes = 16 << 20;
  http_options.num_threads = 8;
  server::MapService* service = s->service_.get();
  s->http_ = std::make_unique<server::HttpServer>(
      http_options, [service](server::Request& r) { return service->Handle(r); },
      [service](const server::Request& r, int status) {
        return service->HandleTransportError(r, status);
      });
  RL_ASSIGN_OR_RETURN(s->port_, s->http_->Bind());
  server::HttpServer* http = s->http_.get();
  s->thread_ = std::thread([http] { (void)http->Serve(); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!http->IsRunning()) {
    if (std::chrono::steady_clock::now() > deadline) return UnavailableError("server not up");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return s;
}

FleetServer::~FleetServer() {
  if (http_) http_->Stop();
  if (thread_.joinable()) thread_.join();
}

std::unique_ptr<httplib::Client> FleetServer::NewClient() const {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port_);
  client->set_connection_timeout(5);
  client->set_read_timeout(10);
  return client;
}

httplib::Result PostBatch(httplib::Client* client, const std::string& body,
                          const std::string& token) {
  httplib::Headers headers;
  if (!token.empty()) headers.emplace("Authorization", std::string("Bearer ") + token);
  return client->Post("/api/v1/observations", headers, body, "application/x-protobuf");
}

void MergeFixture::MakeMap(const std::vector<mapdb::Landmark>& landmarks) {
  StatusOr<FleetMap> map = MakeFleetMap(landmarks);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  map_ = std::move(*map);
  review_ = std::make_unique<mapdb::ReviewStore>(*map_.store, *map_.fleet);
}

void MergeFixture::Ingest(const proto::v1::ObservationBatch& b) {
  const StatusOr<mapdb::IngestResult> r = map_.fleet->Ingest(b, "car", kMergeTimeUnixS);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
}

mapdb::MergeReport MergeFixture::Merge() {
  const StatusOr<mapdb::MergeReport> r = mapdb::RunMerge(*map_.store, *map_.fleet, *review_, options_, kMergeTimeUnixS);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : mapdb::MergeReport{};
}

std::vector<proto::v1::Change> MergeFixture::Changes(proto::v1::ChangeStatus status) {
  mapdb::ChangeFilter f;
  f.status = status;
  const StatusOr<proto::v1::ChangeList> list = review_->List(f);
  EXPECT_TRUE(list.ok()) << list.status().ToString();
  return list.ok() ? std::vector<proto::v1::Change>(list->changes().begin(), list->changes().end())
                   : std::vector<proto::v1::Change>{};
}

}  // namespace rl::testing
