// POST /api/v1/observations through real sockets: idempotency, tokens and roles, limits, and
// bad input that must change nothing.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "mapdb/landmark.h"
#include "proto/map.pb.h"
#include "tests/helpers/fleet_harness.h"
#include "tests/helpers/mapdb_fixtures.h"

namespace rl::testing {
namespace {

const LatLon kCentre{kHamburgLat, kHamburgLon};

class ObservationsTest : public ::testing::Test {
 protected:
  void StartServer(server::FleetApiOptions options = {}) {
    std::vector<mapdb::Landmark> landmarks = {
        MakePoint("test:pole/0", LandmarkClass::kPole, kCentre.lat_deg, kCentre.lon_deg),
        MakePoint("test:pole/1", LandmarkClass::kPole, kCentre.lat_deg + 1e-4, kCentre.lon_deg)};
    StatusOr<FleetMap> map = MakeFleetMap(landmarks);
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    map_ = std::move(*map);
    StatusOr<std::unique_ptr<FleetServer>> server = FleetServer::Start(&map_, options);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(*server);
    client_ = server_->NewClient();
  }

  proto::v1::ObservationBatch GoodBatch(const std::string& id) {
    auto b = MakeBatch(id, "drive-1", "car-1", 0.0);
    AddAssociated(&b, map_.ids[0], kCentre, 0.1, 1.7e9);
    AddNegative(&b, map_.ids[1], 3.0, 1.7e9);
    AddCandidate(&b, "c1", proto::v1::LANDMARK_CLASS_TREE, Offset(kCentre, 5, 5), 0.2, 1.7e9);
    return b;
  }

  int64_t StoredBatches() { return map_.fleet->Stats()->batches; }
  int64_t StoredRecords() {
    const mapdb::FleetStats s = *map_.fleet->Stats();
    return s.observations + s.candidates + s.negative;
  }

  // The Error message of a 4xx body.
  static std::string Message(const httplib::Result& r) {
    proto::v1::Error e;
    return r && e.ParseFromString(r->body) ? e.message() : std::string("<no Error body>");
  }

  void ExpectRejected(const std::string& body, int status, const std::string& says) {
    const int64_t before = StoredRecords();
    const auto r = PostBatch(client_.get(), body);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, status) << Message(r);
    EXPECT_NE(Message(r).find(says), std::string::npos) << Message(r);
    EXPECT_EQ(StoredRecords(), before);
  }

  FleetMap map_;
  std::unique_ptr<FleetServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ObservationsTest, RepeatedBatchIdIsAcknowledgedAsDuplicateAndStoredOnce) {
  StartServer();
  const std::string body = GoodBatch("batch-1").SerializeAsString();
  const auto first = PostBatch(client_.get(), body);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->status, 201) << Message(first);
  proto::v1::ObservationBatchAck ack;
  ASSERT_TRUE(ack.ParseFromString(first->body));
  EXPECT_EQ(ack.batch_id(), "batch-1");
  EXPECT_FALSE(ack.duplicate());
  EXPECT_EQ(StoredRecords(), 3);
  for (int i = 0; i < 3; ++i) {
    const auto again = PostBatch(client_.get(), body);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 200);
    ASSERT_TRUE(ack.ParseFromString(again->body));
    EXPECT_TRUE(ack.duplicate());
  }
  EXPECT_EQ(StoredBatches(), 1);
  EXPECT_EQ(StoredRecords(), 3);
  // JSON answer on request.
  httplib::Headers h = {{"Authorization", std::string("Bearer ") + kVehicleToken}};
  const auto json = client_->Post("/api/v1/observations?format=json", h, body,
                                  "application/x-protobuf");
  ASSERT_TRUE(json);
  std::string compact;
  for (char c : json->body) {
    if (c != ' ' && c != '\n') compact += c;
  }
  EXPECT_NE(compact.find("\"duplicate\":true"), std::string::npos) << json->body;
}

TEST_F(ObservationsTest, TokensOfTheWrongRoleOrNoneAreRefused) {
  StartServer();
  const std::string body = GoodBatch("b").SerializeAsString();
  auto r = PostBatch(client_.get(), body, "");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(r->get_header_value("WWW-Authenticate").rfind("Bearer", 0), 0u);
  EXPECT_NE(Message(r).find("Authorization: Bearer"), std::string::npos) << Message(r);
  r = PostBatch(client_.get(), body, "not-a-known-token-000000");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  r = PostBatch(client_.get(), body, kOperatorToken);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(Message(r).find("role operator"), std::string::npos) << Message(r);
  EXPECT_EQ(StoredBatches(), 0);
  // The review API wants an operator.
  httplib::Headers vehicle = {{"Authorization", std::string("Bearer ") + kVehicleToken}};
  r = client_->Get("/api/v1/changes", vehicle);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = client_->Get("/api/v1/audit");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  r = client_->Post("/api/v1/changes/1/approve", vehicle, "", "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
}

TEST_F(ObservationsTest, OversizedBodiesAndBatchesGet413) {
  server::FleetApiOptions options;
  options.ingest.max_body_bytes = 4096;
  options.ingest.limits.max_items = 50;
  StartServer(options);
  auto big = MakeBatch("big", "d", "car-1", 0);
  for (int i = 0; i < 200; ++i) AddAssociated(&big, map_.ids[0], kCentre, 0.1, 1.7e9);
  ExpectRejected(big.SerializeAsString(), 413, "larger than the limit");
  auto many = MakeBatch("many", "d", "car-1", 0);
  for (int i = 0; i < 51; ++i) AddNegative(&many, map_.ids[0], 1.0, 1.7e9);
  ASSERT_LT(many.ByteSizeLong(), 4096u);
  ExpectRejected(many.SerializeAsString(), 413, "more than 50");
  EXPECT_EQ(StoredBatches(), 0);
}

TEST_F(ObservationsTest, UploadsBeyondTheRateGet429WithRetryAfter) {
  server::FleetApiOptions options;
  options.uploads_per_s = 0.5;
  options.upload_burst = 3;
  StartServer(options);
  for (int i = 0; i < 3; ++i) {
    const auto r = PostBatch(client_.get(), GoodBatch("r" + std::to_string(i)).SerializeAsString());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 201) << i;
  }
  const auto r = PostBatch(client_.get(), GoodBatch("r3").SerializeAsString());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  EXPECT_GE(std::stoi(r->get_header_value("Retry-After")), 1);
  EXPECT_NE(Message(r).find("car-1"), std::string::npos) << Message(r);
  EXPECT_EQ(StoredBatches(), 3);
}

TEST_F(ObservationsTest, MalformedTruncatedAndMistypedBodiesGet4xxAndChangeNothing) {
  StartServer();
  ExpectRejected(std::string("\xff\xff\xff\xff garbage", 12), 400, "not a valid");
  ExpectRejected("", 400, "empty body");
  const std::string good = GoodBatch("t").SerializeAsString();
  // Cut inside the last record (a length-delimited field runs past the end).
  for (size_t cut : {good.size() - 1, good.size() - 7, good.size() / 2, size_t{3}}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const int64_t before = StoredRecords();
    const auto r = PostBatch(client_.get(), good.substr(0, cut));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << Message(r);
    EXPECT_EQ(StoredRecords(), before);
  }
  httplib::Headers h = {{"Authorization", std::string("Bearer ") + kVehicleToken}};
  const auto r = client_->Post("/api/v1/observations", h, good, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
  EXPECT_EQ(StoredBatches(), 0);
}

TEST_F(ObservationsTest, NanOutOfRangeAndUnknownLandmarksAreNamedAndChangeNothing) {
  StartServer();
  auto nan = GoodBatch("nan");
  nan.mutable_associated(0)->mutable_estimated_geometry_wgs84(0)->set_lat_deg(
      std::numeric_limits<double>::quiet_NaN());
  ExpectRejected(nan.SerializeAsString(), 400, "associated[0].estimated_geometry_wgs84[0] is not finite");
  auto far = GoodBatch("far");
  far.mutable_candidates(0)->mutable_geometry_wgs84(0)->set_lon_deg(200.0);
  ExpectRejected(far.SerializeAsString(), 400, "candidates[0].geometry_wgs84[0]");
  auto cov = GoodBatch("cov");
  cov.mutable_associated(0)->mutable_covariance()->set_en_m2(1.0);
  ExpectRejected(cov.SerializeAsString(), 400, "not positive definite");
  auto unknown = GoodBatch("unknown");
  AddAssociated(&unknown, LandmarkId(999999), kCentre, 0.1, 1.7e9);
  ExpectRejected(unknown.SerializeAsString(), 400, "associated[1].landmark_id = 999999 is not a landmark");
  auto unknown_negative = GoodBatch("unknown-negative");
  AddNegative(&unknown_negative, LandmarkId(424242), 2.0, 1.7e9);
  ExpectRejected(unknown_negative.SerializeAsString(), 400, "negative[1].landmark_id = 424242");
  auto no_id = GoodBatch("");
  ExpectRejected(no_id.SerializeAsString(), 400, "batch_id is empty");
  EXPECT_EQ(StoredBatches(), 0);
  // The rejected ids were not remembered: the fixed batch goes in.
  const auto r = PostBatch(client_.get(), GoodBatch("unknown").SerializeAsString());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201);
}

TEST_F(ObservationsTest, RadarCandidatesWithAKindAreStoredAndOnesWithoutClassOrKindRefused) {
  StartServer();
  auto radar = GoodBatch("radar");
  AddCandidate(&radar, "r1", proto::v1::LANDMARK_CLASS_UNSPECIFIED, Offset(kCentre, 8, 5), 0.2, 1.7e9);
  auto missing = radar;
  missing.set_batch_id("missing");
  ExpectRejected(missing.SerializeAsString(), 400, "candidates[1].landmark_class is 0");
  auto contradicting = radar;
  contradicting.set_batch_id("contradicting");
  contradicting.mutable_candidates(0)->set_kind(proto::v1::CANDIDATE_KIND_LINE);  // A tree line?
  contradicting.mutable_candidates(1)->set_kind(proto::v1::CANDIDATE_KIND_POINT);
  ExpectRejected(contradicting.SerializeAsString(), 400, "candidates[0].kind CANDIDATE_KIND_LINE contradicts");
  radar.mutable_candidates(1)->set_kind(proto::v1::CANDIDATE_KIND_POINT);
  const auto r = PostBatch(client_.get(), radar.SerializeAsString());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 201) << Message(r);
  EXPECT_EQ(map_.fleet->Stats()->candidates, 2);
}

}  // namespace
}  // namespace rl::testing
