// Handler-level tests: Request structs in, Response structs out, over a real SQLite map in a
// temporary folder. No sockets (those are in http_server_test.cc).
#include <gtest/gtest.h>

#include <google/protobuf/util/json_util.h>

#include "common/json.h"
#include "mapdb/landmark_proto.h"
#include "proto/landmark.pb.h"
#include "proto/map.pb.h"
#include "proto/tile.pb.h"
#include "server/handlers/get_tile.h"
#include "server/map_service.h"
#include "server/responses.h"
#include "tests/helpers/server_test_map.h"

namespace rl::server {
namespace {

using testing::MakeServerTestMap;
using testing::ServerTestArea;
using testing::ServerTestMap;

Request Get(const std::string& path,
            std::vector<std::pair<std::string, std::string>> query = {}) {
  Request r;
  r.method = "GET";
  r.path = path;
  r.query = std::move(query);
  return r;
}

std::string BboxText(const mapdb::GeoBox& b) {
  return std::to_string(b.min_lon_deg) + "," + std::to_string(b.min_lat_deg) + "," +
         std::to_string(b.max_lon_deg) + "," + std::to_string(b.max_lat_deg);
}

proto::v1::Error DecodeError(const Response& response) {
  proto::v1::Error error;
  if (response.content_type == kJsonContentType) {
    EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(response.body, &error).ok())
        << response.body;
  } else {
    EXPECT_EQ(response.content_type, kProtobufContentType);
    EXPECT_TRUE(error.ParseFromString(response.body));
  }
  return error;
}

class HandlersTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<ServerTestMap> map = MakeServerTestMap(300, /*seed=*/7);
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    map_ = std::move(*map);
    service_ = std::make_unique<MapService>(*map_.store, MapServiceOptions(), nullptr);
    StatusOr<std::vector<mapdb::TileRef>> refs = map_.store->TilesInBox(ServerTestArea(), 1000);
    ASSERT_TRUE(refs.ok());
    ASSERT_GE(refs->size(), 4u);
    tiles_ = *refs;
  }

  Response Call(Request request) { return service_->Handle(request); }

  // Expects an error response with this status, code, field and message part.
  void ExpectError(Request request, int status, proto::v1::ErrorCode code,
                   const std::string& field, const std::string& message_part) {
    const std::string what = request.path + " " +
                             (request.query.empty() ? "" : request.query[0].second);
    const Response response = Call(std::move(request));
    EXPECT_EQ(response.status, status) << what;
    const proto::v1::Error error = DecodeError(response);
    EXPECT_EQ(error.code(), code) << what << ": " << error.message();
    EXPECT_EQ(error.field(), field) << what << ": " << error.message();
    EXPECT_NE(error.message().find(message_part), std::string::npos)
        << what << ": '" << error.message() << "' lacks '" << message_part << "'";
  }

  ServerTestMap map_;
  std::unique_ptr<MapService> service_;
  std::vector<mapdb::TileRef> tiles_;
};

TEST_F(HandlersTest, TileIsTheStoredTileAsProtobuf) {
  const mapdb::TileRef ref = tiles_.front();
  const Response response = Call(Get("/api/v1/tiles/" + std::to_string(ref.id.value())));
  ASSERT_EQ(response.status, 200);
  EXPECT_EQ(response.content_type, "application/x-protobuf");
  proto::v1::Tile tile;
  ASSERT_TRUE(tile.ParseFromString(response.body));
  EXPECT_EQ(tile.id(), ref.id.value());
  EXPECT_EQ(tile.revision(), ref.revision.value());
  proto::v1::Tile expected;
  mapdb::ToProto(*map_.store->GetTile(ref.id), &expected);
  EXPECT_EQ(tile.SerializeAsString(), expected.SerializeAsString());
  EXPECT_EQ(*response.Header("ETag"), TileETag(ref.id, ref.revision, "protobuf"));
  EXPECT_EQ(*response.Header("Cache-Control"), "public, max-age=60");
}

TEST_F(HandlersTest, TileByQuadkeyIsTheSameTile) {
  const mapdb::TileRef ref = tiles_.front();
  const Response by_id = Call(Get("/api/v1/tiles/" + std::to_string(ref.id.value())));
  const Response by_quadkey = Call(Get("/api/v1/tiles/q" + mapdb::Tiling::Quadkey(ref.id)));
  ASSERT_EQ(by_quadkey.status, 200);
  EXPECT_EQ(by_quadkey.body, by_id.body);
}

TEST_F(HandlersTest, TileJsonIsTheProtobufJsonMappingOfTheSameMessage) {
  const mapdb::TileRef ref = tiles_.back();
  const std::string path = "/api/v1/tiles/" + std::to_string(ref.id.value());
  const Response pb = Call(Get(path));
  const Response json = Call(Get(path, {{"format", "json"}}));
  ASSERT_EQ(json.status, 200);
  EXPECT_EQ(json.content_type, "application/json");
  proto::v1::Tile from_pb, from_json;
  ASSERT_TRUE(from_pb.ParseFromString(pb.body));
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json.body, &from_json).ok());
  EXPECT_EQ(from_json.SerializeAsString(), from_pb.SerializeAsString());
  // The representations differ, so their strong tags do too.
  EXPECT_NE(*json.Header("ETag"), *pb.Header("ETag"));
  // Our own JSON parser reads it too (an independent check that it is JSON).
  const StatusOr<json::Value> parsed = json::Parse(json.body);
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_NE(parsed->Find("landmarks"), nullptr);
}

TEST_F(HandlersTest, CachedTileEqualsFreshTile) {
  const mapdb::TileRef ref = tiles_.front();
  const std::string path = "/api/v1/tiles/" + std::to_string(ref.id.value());
  const Response first = Call(Get(path));
  const Response second = Call(Get(path));
  EXPECT_EQ(first.body, second.body);
  // And with the cache off.
  MapServiceOptions no_cache;
  no_cache.tile_cache_bytes = 0;
  MapService uncached(*map_.store, no_cache, nullptr);
  Request r = Get(path);
  EXPECT_EQ(uncached.Handle(r).body, first.body);
}

TEST_F(HandlersTest, IfNoneMatchWithTheCurrentTagIsNotModified) {
  const mapdb::TileRef ref = tiles_.front();
  const std::string path = "/api/v1/tiles/" + std::to_string(ref.id.value());
  const std::string etag = *Call(Get(path)).Header("ETag");
  Request conditional = Get(path);
  conditional.headers = {{"if-none-match", etag}};
  const Response not_modified = Call(conditional);
  EXPECT_EQ(not_modified.status, 304);
  EXPECT_TRUE(not_modified.body.empty());
  EXPECT_EQ(*not_modified.Header("ETag"), etag);
  // A list with the tag, and the weak form, match too; another tag does not.
  conditional.headers = {{"If-None-Match", "\"x\", W/" + etag}};
  EXPECT_EQ(Call(conditional).status, 304);
  conditional.headers = {{"If-None-Match", "\"1-1-protobuf\""}};
  EXPECT_EQ(Call(conditional).status, 200);
  // The JSON tag does not validate the Protobuf representation.
  const std::string json_etag = *Call(Get(path, {{"format", "json"}})).Header("ETag");
  conditional.headers = {{"If-None-Match", json_etag}};
  EXPECT_EQ(Call(conditional).status, 200);
}

TEST_F(HandlersTest, IfNoneMatchParsing) {
  EXPECT_TRUE(IfNoneMatchHolds("*", "\"a\""));
  EXPECT_TRUE(IfNoneMatchHolds("\"a\"", "\"a\""));
  EXPECT_TRUE(IfNoneMatchHolds(" \"b\" , W/\"a\"", "\"a\""));
  EXPECT_FALSE(IfNoneMatchHolds("\"ab\"", "\"a\""));
  EXPECT_FALSE(IfNoneMatchHolds("a", "\"a\""));
  EXPECT_FALSE(IfNoneMatchHolds("", "\"a\""));
  EXPECT_FALSE(IfNoneMatchHolds("\"a", "\"a\""));
}

TEST_F(HandlersTest, AMapEditChangesTheTagAndTheCacheFollows) {
  const mapdb::TileRef ref = tiles_.front();
  const std::string path = "/api/v1/tiles/" + std::to_string(ref.id.value());
  const Response before = Call(Get(path));
  // Add a pole at the tile's centre: the tile's revision moves on.
  mapdb::EditBatch batch;
  batch.upserts.push_back(testing::MakePointLandmark("test:new-pole", LandmarkClass::kPole,
                                                     map_.store->tiling().Center(ref.id)));
  ASSERT_TRUE(map_.store->Apply(batch).ok());
  Request conditional = Get(path);
  conditional.headers = {{"If-None-Match", *before.Header("ETag")}};
  const Response after = Call(conditional);
  ASSERT_EQ(after.status, 200);
  EXPECT_NE(*after.Header("ETag"), *before.Header("ETag"));
  proto::v1::Tile old_tile, new_tile;
  ASSERT_TRUE(old_tile.ParseFromString(before.body));
  ASSERT_TRUE(new_tile.ParseFromString(after.body));
  EXPECT_EQ(new_tile.landmarks_size(), old_tile.landmarks_size() + 1);
  EXPECT_GT(new_tile.revision(), old_tile.revision());
}

TEST_F(HandlersTest, TileListByBboxHasEveryTileWithContent) {
  const Response response =
      Call(Get("/api/v1/tiles", {{"bbox", BboxText(ServerTestArea())}}));
  ASSERT_EQ(response.status, 200);
  proto::v1::TileList list;
  ASSERT_TRUE(list.ParseFromString(response.body));
  ASSERT_EQ(static_cast<size_t>(list.tiles_size()), tiles_.size());
  for (size_t i = 0; i < tiles_.size(); ++i) {
    EXPECT_EQ(list.tiles(static_cast<int>(i)).id(), tiles_[i].id.value());
    EXPECT_EQ(list.tiles(static_cast<int>(i)).revision(), tiles_[i].revision.value());
  }
  EXPECT_EQ(list.level(), map_.store->tiling().level());
  EXPECT_EQ(list.map_revision(), map_.store->GetRevision()->value());
}

TEST_F(HandlersTest, TileListByCircleHoldsTheTileOfTheCentre) {
  const mapdb::TileRef ref = tiles_.front();
  const LatLon c = map_.store->tiling().Center(ref.id);
  const Response response =
      Call(Get("/api/v1/tiles", {{"lat", std::to_string(c.lat_deg)},
                                 {"lon", std::to_string(c.lon_deg)},
                                 {"radius_m", "50"},
                                 {"format", "json"}}));
  ASSERT_EQ(response.status, 200) << response.body;
  proto::v1::TileList list;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(response.body, &list).ok());
  ASSERT_EQ(list.tiles_size(), 1);
  EXPECT_EQ(list.tiles(0).id(), ref.id.value());
}

TEST_F(HandlersTest, ChangesSinceZeroAddEveryLandmarkOfTheTile) {
  const mapdb::TileRef ref = tiles_.front();
  const Response response = Call(
      Get("/api/v1/tiles/" + std::to_string(ref.id.value()) + "/changes", {{"since", "0"}}));
  ASSERT_EQ(response.status, 200);
  proto::v1::TileChanges changes;
  ASSERT_TRUE(changes.ParseFromString(response.body));
  const mapdb::Tile tile = *map_.store->GetTile(ref.id);
  EXPECT_EQ(changes.added_size(), static_cast<int>(tile.landmarks.size()));
  EXPECT_EQ(changes.changed_size(), 0);
  EXPECT_EQ(changes.removed_ids_size(), 0);
  EXPECT_EQ(changes.to_revision(), ref.revision.value());
}

TEST_F(HandlersTest, LandmarksInABoxAsProtobufJsonAndGeoJson) {
  const mapdb::GeoBox box = ServerTestArea();
  const std::string bbox = BboxText(box);
  mapdb::LandmarkQuery query;
  query.bbox = box;
  const size_t expected = map_.store->QueryLandmarks(query)->landmarks.size();
  ASSERT_GT(expected, 100u);

  const Response pb = Call(Get("/api/v1/landmarks", {{"bbox", bbox}}));
  ASSERT_EQ(pb.status, 200);
  proto::v1::LandmarkList list;
  ASSERT_TRUE(list.ParseFromString(pb.body));
  EXPECT_EQ(static_cast<size_t>(list.landmarks_size()), expected);
  EXPECT_FALSE(list.truncated());

  const Response js = Call(Get("/api/v1/landmarks", {{"bbox", bbox}, {"format", "json"}}));
  proto::v1::LandmarkList from_json;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(js.body, &from_json).ok());
  EXPECT_EQ(from_json.SerializeAsString(), list.SerializeAsString());

  const Response geo = Call(Get("/api/v1/landmarks", {{"bbox", bbox}, {"format", "geojson"}}));
  ASSERT_EQ(geo.status, 200);
  EXPECT_EQ(geo.content_type, "application/geo+json");
  const StatusOr<json::Value> doc = json::Parse(geo.body);
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->Find("type")->as_string(), "FeatureCollection");
  const json::Value::Array& features = doc->Find("features")->as_array();
  EXPECT_EQ(features.size(), expected);
  for (const json::Value& f : features) {
    const std::string& type = f.Find("geometry")->Find("type")->as_string();
    EXPECT_TRUE(type == "Point" || type == "LineString") << type;
  }
}

TEST_F(HandlersTest, LandmarkClassFilterAndLimit) {
  const std::string bbox = BboxText(ServerTestArea());
  const Response trees = Call(Get("/api/v1/landmarks", {{"bbox", bbox}, {"class", "tree"}}));
  proto::v1::LandmarkList list;
  ASSERT_TRUE(list.ParseFromString(trees.body));
  ASSERT_GT(list.landmarks_size(), 10);
  for (const auto& l : list.landmarks()) {
    EXPECT_EQ(l.landmark_class(), proto::v1::LANDMARK_CLASS_TREE);
  }
  const Response walls_poles =
      Call(Get("/api/v1/landmarks", {{"bbox", bbox}, {"class", "wall,pole"}}));
  ASSERT_TRUE(list.ParseFromString(walls_poles.body));
  for (const auto& l : list.landmarks()) {
    EXPECT_NE(l.landmark_class(), proto::v1::LANDMARK_CLASS_TREE);
  }
  const Response limited = Call(Get("/api/v1/landmarks", {{"bbox", bbox}, {"limit", "5"}}));
  ASSERT_TRUE(list.ParseFromString(limited.body));
  EXPECT_EQ(list.landmarks_size(), 5);
  EXPECT_TRUE(list.truncated());
  ASSERT_NE(limited.Header("X-Result-Truncated"), nullptr);
}

TEST_F(HandlersTest, MapInfoCountsPerClass) {
  const Response response = Call(Get("/api/v1/map"));
  ASSERT_EQ(response.status, 200);
  proto::v1::MapInfo info;
  ASSERT_TRUE(info.ParseFromString(response.body));
  EXPECT_EQ(info.landmark_count(), 300);
  int64_t sum = 0;
  for (const auto& c : info.counts()) sum += c.count();
  EXPECT_EQ(sum, 300);
  EXPECT_EQ(info.revision(), map_.store->GetRevision()->value());
  EXPECT_GT(info.db_size_bytes(), 0);
}

TEST_F(HandlersTest, HealthzAnswersOkWithTheRevision) {
  const Response text = Call(Get("/healthz"));
  EXPECT_EQ(text.status, 200);
  EXPECT_EQ(text.body, "ok revision=" + std::to_string(map_.store->GetRevision()->value()) + "\n");
  const Response js = Call(Get("/healthz", {{"format", "json"}}));
  const StatusOr<json::Value> doc = json::Parse(js.body);
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ(doc->Find("status")->as_string(), "ok");
}

TEST_F(HandlersTest, MetricsCountRequestsByRouteAndStatusAndReportTheMap) {
  Call(Get("/api/v1/tiles/" + std::to_string(tiles_.front().id.value())));
  Call(Get("/api/v1/tiles/1"));
  Call(Get("/nowhere"));
  const Response response = Call(Get("/metrics"));
  ASSERT_EQ(response.status, 200);
  EXPECT_EQ(response.content_type, "text/plain; version=0.0.4; charset=utf-8");
  const std::string& m = response.body;
  EXPECT_NE(m.find("mapserver_http_requests_total{route=\"/api/v1/tiles/{id}\",status=\"200\"} 1"),
            std::string::npos) << m;
  EXPECT_NE(m.find("mapserver_http_requests_total{route=\"/api/v1/tiles/{id}\",status=\"400\"} 1"),
            std::string::npos);
  EXPECT_NE(m.find("mapserver_http_requests_total{route=\"unmatched\",status=\"404\"} 1"),
            std::string::npos);
  EXPECT_NE(m.find("mapserver_landmark_count 300"), std::string::npos);
  EXPECT_NE(m.find("mapserver_db_size_bytes "), std::string::npos);
  EXPECT_NE(m.find("mapserver_landmarks{class=\"pole\"} "), std::string::npos);
  EXPECT_NE(m.find("mapserver_tile_cache_lookups_total{result=\"miss\"} 1"), std::string::npos);
}

// ---- Bad input: each case names what was wrong, in the requested format. ----

TEST_F(HandlersTest, UnknownTileIsNotFound) {
  // A well-formed tile of the map's level far from any content (at 0 N, 0 E).
  const TileId empty = *map_.store->tiling().TileFor(LatLon{0.5, 0.5});
  ExpectError(Get("/api/v1/tiles/" + std::to_string(empty.value())), 404,
              proto::v1::ERROR_CODE_NOT_FOUND, "id", "");
  ExpectError(Get("/api/v1/tiles/" + std::to_string(empty.value()) + "/changes", {{"since", "0"}}),
              404, proto::v1::ERROR_CODE_NOT_FOUND, "id", "");
}

TEST_F(HandlersTest, MalformedTileIdsAreBadRequests) {
  for (const char* id : {"abc", "-1", "1.5", "0", "1", "q", "q9", "99999999999999999999999"}) {
    ExpectError(Get(std::string("/api/v1/tiles/") + id), 400,
                proto::v1::ERROR_CODE_INVALID_ARGUMENT, "id", "");
  }
  // A valid id of another level.
  ExpectError(Get("/api/v1/tiles/q1202"), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT, "id", "");
}

TEST_F(HandlersTest, MalformedBboxesAreBadRequestsThatSayWhy) {
  for (const std::string path : {"/api/v1/tiles", "/api/v1/landmarks"}) {
    ExpectError(Get(path, {{"bbox", "9.9,53.5,10"}}), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT,
                "bbox", "four numbers");
    ExpectError(Get(path, {{"bbox", "9.9,nan,10,53.6"}}), 400,
                proto::v1::ERROR_CODE_INVALID_ARGUMENT, "bbox", "not a finite number");
    ExpectError(Get(path, {{"bbox", "9.9,53.5,x,53.6"}}), 400,
                proto::v1::ERROR_CODE_INVALID_ARGUMENT, "bbox", "'x' is not a number");
    ExpectError(Get(path, {{"bbox", "9.9,53.6,10,53.5"}}), 400,
                proto::v1::ERROR_CODE_INVALID_ARGUMENT, "bbox", "minlat > maxlat");
  }
  ExpectError(Get("/api/v1/landmarks"), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT, "bbox",
              "missing query parameter 'bbox'");
}

TEST_F(HandlersTest, CircleParametersAreChecked) {
  ExpectError(Get("/api/v1/tiles", {{"lat", "NaN"}, {"lon", "9.9"}, {"radius_m", "100"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "lat", "not a finite number");
  ExpectError(Get("/api/v1/tiles", {{"lat", "53.5"}, {"lon", "9.9"}, {"radius_m", "-5"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "radius_m", "must be > 0");
  ExpectError(Get("/api/v1/tiles", {{"lat", "53.5"}, {"lon", "9.9"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "radius_m", "missing");
  ExpectError(Get("/api/v1/tiles", {{"lat", "95"}, {"lon", "9.9"}, {"radius_m", "10"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "lat", "outside [-90, 90]");
  ExpectError(Get("/api/v1/tiles"), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT, "",
              "missing area");
  ExpectError(Get("/api/v1/tiles", {{"bbox", "9,53,10,54"}, {"lat", "53.5"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "bbox", "not both");
}

TEST_F(HandlersTest, AreasThatAreTooLargeAreRefused) {
  ExpectError(Get("/api/v1/tiles", {{"bbox", "-180,-85,180,85"}}), 400,
              proto::v1::ERROR_CODE_RESOURCE_EXHAUSTED, "bbox", "area too large");
  ExpectError(Get("/api/v1/tiles", {{"lat", "53.5"}, {"lon", "9.9"}, {"radius_m", "100000"}}),
              400, proto::v1::ERROR_CODE_RESOURCE_EXHAUSTED, "radius_m", "area too large");
  ExpectError(Get("/api/v1/landmarks", {{"bbox", "9,53,11,55"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "bbox", "area too large");
}

TEST_F(HandlersTest, OtherBadParameters) {
  const std::string tile = "/api/v1/tiles/" + std::to_string(tiles_.front().id.value());
  ExpectError(Get(tile + "/changes"), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT, "since",
              "missing query parameter 'since'");
  ExpectError(Get(tile + "/changes", {{"since", "abc"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "since", "'abc' is not an integer");
  ExpectError(Get(tile + "/changes", {{"since", "-1"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "since", "negative");
  ExpectError(Get(tile + "/changes", {{"since", "1000000"}}), 400,
              proto::v1::ERROR_CODE_OUT_OF_RANGE, "since", "");
  ExpectError(Get(tile, {{"format", "xml"}}), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT,
              "format", "'xml' is not one of protobuf, json");
  ExpectError(Get(tile, {{"formt", "json"}}), 400, proto::v1::ERROR_CODE_INVALID_ARGUMENT, "",
              "unknown query parameter 'formt'");
  const std::string bbox = BboxText(ServerTestArea());
  ExpectError(Get("/api/v1/landmarks", {{"bbox", bbox}, {"class", "lamp"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "class", "'lamp' is not one of pole, tree");
  ExpectError(Get("/api/v1/landmarks", {{"bbox", bbox}, {"limit", "0"}}), 400,
              proto::v1::ERROR_CODE_INVALID_ARGUMENT, "limit", "outside 1..");
}

TEST_F(HandlersTest, UnknownRoutesAndWrongMethods) {
  ExpectError(Get("/api/v2/tiles"), 404, proto::v1::ERROR_CODE_NOT_FOUND, "path", "no route");
  ExpectError(Get("/"), 404, proto::v1::ERROR_CODE_NOT_FOUND, "path", "no route");
  Request post = Get("/api/v1/tiles/123");
  post.method = "POST";
  const Response response = Call(post);
  EXPECT_EQ(response.status, 405);
  EXPECT_EQ(*response.Header("Allow"), "GET, HEAD");
  EXPECT_EQ(DecodeError(response).code(), proto::v1::ERROR_CODE_METHOD_NOT_ALLOWED);
}

TEST_F(HandlersTest, ErrorsComeInTheRequestedFormat) {
  const Response js = Call(Get("/api/v1/tiles/abc", {{"format", "json"}}));
  EXPECT_EQ(js.status, 400);
  EXPECT_EQ(js.content_type, "application/json");
  const StatusOr<json::Value> doc = json::Parse(js.body);
  ASSERT_TRUE(doc.ok()) << js.body;
  EXPECT_EQ(doc->Find("code")->as_string(), "ERROR_CODE_INVALID_ARGUMENT");
  EXPECT_EQ(doc->Find("field")->as_string(), "id");
  const Response geo =
      Call(Get("/api/v1/landmarks", {{"bbox", "1,2"}, {"format", "geojson"}}));
  EXPECT_EQ(geo.content_type, "application/json");
  EXPECT_EQ(DecodeError(geo).field(), "bbox");
  const Response pb = Call(Get("/api/v1/tiles/abc"));
  EXPECT_EQ(pb.content_type, "application/x-protobuf");
  EXPECT_EQ(DecodeError(pb).field(), "id");
  EXPECT_EQ(*pb.Header("Cache-Control"), "no-store");
}

}  // namespace
}  // namespace rl::server
