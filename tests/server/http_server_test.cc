// The real transport on a loopback port, driven by a real HTTP client (cpp-httplib's Client).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include <google/protobuf/util/json_util.h>

#include "common/json.h"
#include "mapdb/landmark_proto.h"
#include "proto/map.pb.h"
#include "proto/tile.pb.h"
#include "tests/helpers/server_harness.h"
#include "tests/helpers/server_test_map.h"

namespace rl::server {
namespace {

using testing::InProcessServer;

class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<testing::ServerTestMap> map = testing::MakeServerTestMap(200, /*seed=*/11);
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    map_ = std::move(*map);
    StatusOr<std::unique_ptr<InProcessServer>> server = InProcessServer::Start(*map_.store);
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    server_ = std::move(*server);
    client_ = server_->NewClient();
    tiles_ = *map_.store->TilesInBox(testing::ServerTestArea(), 1000);
    ASSERT_FALSE(tiles_.empty());
    tile_path_ = "/api/v1/tiles/" + std::to_string(tiles_.front().id.value());
  }

  static proto::v1::Error ErrorOf(const httplib::Result& res) {
    proto::v1::Error error;
    if (res->get_header_value("Content-Type") == "application/json") {
      EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &error).ok());
    } else {
      EXPECT_TRUE(error.ParseFromString(res->body));
    }
    return error;
  }

  testing::ServerTestMap map_;
  std::unique_ptr<InProcessServer> server_;
  std::unique_ptr<httplib::Client> client_;
  std::vector<mapdb::TileRef> tiles_;
  std::string tile_path_;
};

TEST_F(HttpServerTest, TileRoundTripsAsProtobuf) {
  const httplib::Result res = client_->Get(tile_path_.c_str());
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/x-protobuf");
  proto::v1::Tile wire;
  ASSERT_TRUE(wire.ParseFromString(res->body));
  const StatusOr<mapdb::Tile> decoded = mapdb::FromProto(wire);
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  const mapdb::Tile stored = *map_.store->GetTile(tiles_.front().id);
  ASSERT_EQ(decoded->landmarks.size(), stored.landmarks.size());
  for (size_t i = 0; i < stored.landmarks.size(); ++i) {
    EXPECT_EQ(decoded->landmarks[i].id, stored.landmarks[i].id);
    EXPECT_EQ(mapdb::ContentHash(decoded->landmarks[i]), mapdb::ContentHash(stored.landmarks[i]));
  }
  EXPECT_EQ(decoded->border_refs, stored.border_refs);
  EXPECT_EQ(decoded->revision, stored.revision);
}

TEST_F(HttpServerTest, ETagAndIfNoneMatchGive304OverTheWire) {
  const httplib::Result first = client_->Get(tile_path_.c_str());
  ASSERT_TRUE(first);
  const std::string etag = first->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(etag.front(), '"');  // Strong: no W/ prefix.
  EXPECT_EQ(first->get_header_value("Cache-Control"), "public, max-age=60");
  const httplib::Result second = client_->Get(tile_path_.c_str(), {{"If-None-Match", etag}});
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 304);
  EXPECT_TRUE(second->body.empty());
  EXPECT_EQ(second->get_header_value("ETag"), etag);
}

TEST_F(HttpServerTest, HeadHasTheHeadersButNoBody) {
  const httplib::Result get = client_->Get(tile_path_.c_str());
  const httplib::Result head = client_->Head(tile_path_.c_str());
  ASSERT_TRUE(get && head);
  EXPECT_EQ(head->status, 200);
  EXPECT_TRUE(head->body.empty());
  EXPECT_EQ(head->get_header_value("ETag"), get->get_header_value("ETag"));
  EXPECT_EQ(head->get_header_value("Content-Length"), std::to_string(get->body.size()));
}

TEST_F(HttpServerTest, JsonAndGeoJsonOverTheWire) {
  const httplib::Result json = client_->Get((tile_path_ + "?format=json").c_str());
  ASSERT_TRUE(json);
  EXPECT_EQ(json->get_header_value("Content-Type"), "application/json");
  proto::v1::Tile tile;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json->body, &tile).ok());
  EXPECT_EQ(tile.id(), tiles_.front().id.value());

  // The bbox commas percent-encoded, as browsers and GIS tools send them.
  const httplib::Result geo = client_->Get(
      "/api/v1/landmarks?bbox=9.945%2C53.570%2C9.9632%2C53.5808&format=geojson&class=pole");
  ASSERT_TRUE(geo);
  ASSERT_EQ(geo->status, 200) << geo->body;
  EXPECT_EQ(geo->get_header_value("Content-Type"), "application/geo+json");
  const StatusOr<json::Value> doc = json::Parse(geo->body);
  ASSERT_TRUE(doc.ok());
  EXPECT_GT(doc->Find("features")->as_array().size(), 50u);

  const httplib::Result map = client_->Get("/api/v1/map?format=json");
  ASSERT_TRUE(map);
  proto::v1::MapInfo info;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(map->body, &info).ok());
  EXPECT_EQ(info.landmark_count(), 200);
}

TEST_F(HttpServerTest, BadInputOverTheWireGets4xxWithAnErrorBody) {
  httplib::Result res = client_->Get("/api/v1/tiles/abc?format=json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(ErrorOf(res).field(), "id");

  res = client_->Get("/api/v1/tiles?bbox=1,2,3");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(ErrorOf(res).message().find("four numbers"), std::string::npos);

  res = client_->Get("/api/v1/tiles?lat=nan&lon=1&radius_m=10");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(ErrorOf(res).field(), "lat");

  res = client_->Get("/api/v1/tiles?bbox=-180,-85,180,85");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(ErrorOf(res).message().find("area too large"), std::string::npos);

  const TileId empty = *map_.store->tiling().TileFor(LatLon{0.5, 0.5});
  res = client_->Get(("/api/v1/tiles/" + std::to_string(empty.value())).c_str());
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(ErrorOf(res).code(), proto::v1::ERROR_CODE_NOT_FOUND);

  res = client_->Get("/no/such/route");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(ErrorOf(res).code(), proto::v1::ERROR_CODE_NOT_FOUND);
}

TEST_F(HttpServerTest, WrongMethodsGet405WithAllow) {
  httplib::Result res = client_->Delete(tile_path_.c_str());
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  EXPECT_EQ(res->get_header_value("Allow"), "GET, HEAD");
  EXPECT_EQ(ErrorOf(res).code(), proto::v1::ERROR_CODE_METHOD_NOT_ALLOWED);
  // With a body: the transport reads it, then our router answers.
  res = client_->Post("/api/v1/landmarks", "{}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  EXPECT_EQ(res->get_header_value("Allow"), "GET, HEAD");
  // The connection stays usable afterwards.
  res = client_->Get(tile_path_.c_str());
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(HttpServerTest, OversizedBodiesAre413WithAnErrorBody) {
  const std::string big(HttpServerOptions().max_body_bytes + 1, 'x');
  const httplib::Result res = client_->Post(tile_path_.c_str(), big, "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(ErrorOf(res).code(), proto::v1::ERROR_CODE_RESOURCE_EXHAUSTED);
}

TEST_F(HttpServerTest, TooLongUrisAreRejected) {
  const std::string path = "/api/v1/tiles?bbox=" + std::string(10000, '1');
  const httplib::Result res = client_->Get(path.c_str());
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 414);
}

TEST_F(HttpServerTest, ConcurrentClientsGetIdenticalTiles) {
  const std::string expected = client_->Get(tile_path_.c_str())->body;
  std::atomic<int> good{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      auto client = server_->NewClient();
      for (int i = 0; i < 40; ++i) {
        const mapdb::TileRef& ref = tiles_[static_cast<size_t>(t + i) % tiles_.size()];
        const httplib::Result res =
            client->Get(("/api/v1/tiles/" + std::to_string(ref.id.value())).c_str());
        if (res && res->status == 200 && (ref.id != tiles_.front().id || res->body == expected)) {
          ++good;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(good.load(), 8 * 40);
  EXPECT_EQ(server_->service().metrics().Count("/api/v1/tiles/{id}", 200), 8u * 40u + 1u);
}

TEST_F(HttpServerTest, MetricsAndHealthzOverTheWire) {
  ASSERT_TRUE(client_->Get(tile_path_.c_str()));
  const httplib::Result health = client_->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(health->body.rfind("ok revision=", 0), 0u);
  const httplib::Result metrics = client_->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find(
                "mapserver_http_requests_total{route=\"/api/v1/tiles/{id}\",status=\"200\"} 1"),
            std::string::npos)
      << metrics->body;
  EXPECT_NE(metrics->body.find("mapserver_landmark_count 200"), std::string::npos);
}

}  // namespace
}  // namespace rl::server
