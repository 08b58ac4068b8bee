#pragma once

// Fleet tests: a map with known landmarks, observation batches built from it, and the real map
// service with the fleet endpoints on a loopback port.

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/status.h"
#include "mapdb/map_store.h"
#include "mapdb/merge.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"
#include "proto/observation.pb.h"
#include "server/handlers/review_service.h"
#include "server/http_server.h"
#include "server/log.h"
#include "server/map_service.h"

// After Eigen (see server_harness.h).
#include <httplib.h>

namespace rl::testing {

inline constexpr char kVehicleToken[] = "vehicle-token-0123456789";
inline constexpr char kOperatorToken[] = "operator-token-0123456789";
// The token file of the tests: vehicle "car-1", operator "alice".
std::string FleetTokenFileText();

// A map store plus the fleet tables on one SQLite file in a fresh temporary folder.
struct FleetMap {
  std::string dir;
  std::string path;
  std::unique_ptr<mapdb::MapStore> store;
  std::unique_ptr<mapdb::ObservationStore> fleet;
  std::vector<LandmarkId> ids;  // Of the landmarks given to MakeFleetMap, in order.
};
StatusOr<FleetMap> MakeFleetMap(const std::vector<mapdb::Landmark>& landmarks);

// The parts of a merge test (mapdb/merge.h): a fleet map, its review store and the merge
// options, with the steps the tests repeat. Batches are received and merged at kMergeTimeUnixS.
class MergeFixture : public ::testing::Test {
 protected:
  static constexpr double kMergeTimeUnixS = 1.7e9;
  // Creates map_ and review_ over `landmarks`; fails the test on error.
  void MakeMap(const std::vector<mapdb::Landmark>& landmarks);
  // Ingests b as vehicle "car"; fails the test on error.
  void Ingest(const proto::v1::ObservationBatch& b);
  // One merge pass; on error a failure and an empty report.
  mapdb::MergeReport Merge();
  // The changes in `status`, as the review store lists them.
  std::vector<proto::v1::Change> Changes(proto::v1::ChangeStatus status);
  std::vector<proto::v1::Change> Pending() { return Changes(proto::v1::CHANGE_STATUS_PENDING); }

  FleetMap map_;
  std::unique_ptr<mapdb::ReviewStore> review_;
  mapdb::MergeOptions options_;
};

// A batch header: times are 1.7e9 + offset_s.
proto::v1::ObservationBatch MakeBatch(const std::string& batch_id, const std::string& drive_id,
                                      const std::string& vehicle_id, double offset_s);
// Appends one associated observation of `landmark_id` at `p` with isotropic sigma.
void AddAssociated(proto::v1::ObservationBatch* b, LandmarkId landmark_id, const LatLon& p,
                   double sigma_m, double t_unix_s);
void AddCandidate(proto::v1::ObservationBatch* b, const std::string& candidate_id,
                  proto::v1::LandmarkClass c, const LatLon& p, double sigma_m, double t_unix_s);
void AddNegative(proto::v1::ObservationBatch* b, LandmarkId landmark_id,
                 double expected_detections, double t_unix_s);
// `p` moved by (east_m, north_m).
LatLon Offset(const LatLon& p, double east_m, double north_m);
double DistanceM(const LatLon& a, const LatLon& b);

// The map service with the fleet endpoints over `map`, on a free loopback port.
class FleetServer {
 public:
  static StatusOr<std::unique_ptr<FleetServer>> Start(FleetMap* map,
                                                      server::FleetApiOptions options = {});
  ~FleetServer();
  int port() const { return port_; }
  std::unique_ptr<httplib::Client> NewClient() const;
  server::FleetApi& api() { return *api_; }

 private:
  FleetServer() = default;
  server::Logger logger_{server::LogLevel::kOff};
  std::unique_ptr<server::MapService> service_;
  std::unique_ptr<server::FleetApi> api_;
  std::unique_ptr<server::HttpServer> http_;
  std::thread thread_;
  int port_ = 0;
};

// POSTs a batch with `token` (empty: no Authorization header).
httplib::Result PostBatch(httplib::Client* client, const std::string& body,
                          const std::string& token = kVehicleToken);

}  // namespace rl::testing
