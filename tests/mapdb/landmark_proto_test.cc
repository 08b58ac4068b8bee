#include "mapdb/landmark_proto.h"

#include <gtest/gtest.h>

#include "tests/helpers/mapdb_fixtures.h"

namespace rl::mapdb {
namespace {

using ::rl::testing::MakeLine;
using ::rl::testing::MakePoint;

Landmark FullLandmark() {
  Landmark l = MakeLine("osm:way/7#wall2", LandmarkClass::kWall,
                        {LatLon{53.5, 9.9}, LatLon{53.5001, 9.9002}, LatLon{53.5003, 9.9002}});
  l.id = LandmarkId(42);
  l.geometry_in_tile_m = {Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), Eigen::Vector2d(5, 6)};
  l.master_tile = TileId(uint64_t{1} << 32 | 12345);
  l.covariance_en_m2 << 0.5, 0.1, 0.1, 0.7;
  l.provenance.source = LandmarkSource::kFleet;
  l.provenance.drive_ids = {"drive-a", "drive-b"};
  l.evidence = Evidence{17, UnixTime{1.7e9}, UnixTime{1.71e9}};
  l.state = LandmarkState::kProposed;
  l.revision = Revision(9);
  l.properties_json = R"({"building":"yes"})";
  return l;
}

void ExpectSame(const Landmark& a, const Landmark& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.landmark_class, b.landmark_class);
  ASSERT_EQ(a.geometry_wgs84.size(), b.geometry_wgs84.size());
  for (size_t i = 0; i < a.geometry_wgs84.size(); ++i) {
    EXPECT_EQ(a.geometry_wgs84[i].lat_deg, b.geometry_wgs84[i].lat_deg);
    EXPECT_EQ(a.geometry_wgs84[i].lon_deg, b.geometry_wgs84[i].lon_deg);
  }
  EXPECT_EQ(a.geometry_in_tile_m, b.geometry_in_tile_m);
  EXPECT_EQ(a.master_tile, b.master_tile);
  EXPECT_EQ(a.covariance_en_m2, b.covariance_en_m2);
  EXPECT_EQ(a.provenance.source, b.provenance.source);
  EXPECT_EQ(a.provenance.source_id, b.provenance.source_id);
  EXPECT_EQ(a.provenance.dataset, b.provenance.dataset);
  EXPECT_EQ(a.provenance.drive_ids, b.provenance.drive_ids);
  EXPECT_EQ(a.evidence.observation_count, b.evidence.observation_count);
  EXPECT_EQ(a.evidence.first_seen.seconds, b.evidence.first_seen.seconds);
  EXPECT_EQ(a.evidence.last_seen.seconds, b.evidence.last_seen.seconds);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.revision, b.revision);
  EXPECT_EQ(a.properties_json, b.properties_json);
  EXPECT_EQ(ContentHash(a), ContentHash(b));
}

TEST(LandmarkProto, LandmarkRoundTripsThroughBytes) {
  const Landmark l = FullLandmark();
  proto::v1::Landmark pb;
  ToProto(l, &pb);
  proto::v1::Landmark parsed;
  ASSERT_TRUE(parsed.ParseFromString(pb.SerializeAsString()));
  StatusOr<Landmark> back = FromProto(parsed);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSame(l, *back);
}

TEST(LandmarkProto, EveryClassMapsToItsOwnEnumValue) {
  for (LandmarkClass c : AllLandmarkClasses()) {
    EXPECT_EQ(FromProto(ToProto(c)).value(), c);
    EXPECT_NE(ToProto(c), proto::v1::LANDMARK_CLASS_UNSPECIFIED);
  }
  EXPECT_FALSE(FromProto(proto::v1::LANDMARK_CLASS_UNSPECIFIED).ok());
}

TEST(LandmarkProto, TileAndChangesRoundTrip) {
  Tile t;
  t.id = TileId(uint64_t{1} << 32 | 77);
  t.coord = Tiling::Decode(t.id).value();
  t.revision = Revision(5);
  t.bounds = GeoBox{9.9, 53.5, 9.91, 53.51};
  t.frame_origin = LatLon{53.505, 9.905};
  t.frame_definition = "+proj=tmerc";
  t.landmarks = {FullLandmark(), MakePoint("osm:node/1", LandmarkClass::kPole, 53.5, 9.9)};
  t.landmarks[1].id = LandmarkId(43);
  t.border_refs = {BorderRef{LandmarkId(3), TileId(uint64_t{1} << 32 | 78)}};
  proto::v1::Tile pb;
  ToProto(t, &pb);
  EXPECT_EQ(pb.quadkey().size(), 16u);
  proto::v1::Tile parsed;
  ASSERT_TRUE(parsed.ParseFromString(pb.SerializeAsString()));
  const Tile back = FromProto(parsed).value();
  EXPECT_EQ(back.id, t.id);
  EXPECT_EQ(back.revision, t.revision);
  EXPECT_EQ(back.border_refs, t.border_refs);
  ASSERT_EQ(back.landmarks.size(), 2u);
  ExpectSame(back.landmarks[0], t.landmarks[0]);
  ExpectSame(back.landmarks[1], t.landmarks[1]);

  TileChanges c;
  c.tile_id = t.id;
  c.since_revision = Revision(2);
  c.to_revision = Revision(5);
  c.added = {t.landmarks[1]};
  c.changed = {t.landmarks[0]};
  c.removed_ids = {LandmarkId(8)};
  c.border_refs = t.border_refs;
  proto::v1::TileChanges cpb;
  ToProto(c, &cpb);
  const TileChanges cb = FromProto(cpb).value();
  EXPECT_EQ(cb.removed_ids, c.removed_ids);
  EXPECT_EQ(cb.to_revision, c.to_revision);
  ASSERT_EQ(cb.added.size(), 1u);
  ExpectSame(cb.added[0], c.added[0]);
}

TEST(LandmarkProto, FromProtoRejectsBadInputNamingTheField) {
  proto::v1::Landmark pb;
  ToProto(MakePoint("osm:node/1", LandmarkClass::kPole, 53.5, 9.9), &pb);
  pb.mutable_geometry_wgs84(0)->set_lat_deg(123.0);
  StatusOr<Landmark> bad = FromProto(pb);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("osm:node/1"), std::string::npos);
  EXPECT_NE(bad.status().message().find("latitude"), std::string::npos);

  ToProto(MakePoint("osm:node/1", LandmarkClass::kPole, 53.5, 9.9), &pb);
  pb.set_landmark_class(proto::v1::LANDMARK_CLASS_UNSPECIFIED);
  EXPECT_FALSE(FromProto(pb).ok());
  pb.set_landmark_class(proto::v1::LANDMARK_CLASS_WALL);  // One point is not a wall.
  EXPECT_FALSE(FromProto(pb).ok());
}

TEST(LandmarkProto, StatusBecomesAnErrorBody) {
  proto::v1::Error e;
  ToProto(InvalidArgumentError("bbox: min is greater than max"), "bbox", &e);
  EXPECT_EQ(e.code(), proto::v1::ERROR_CODE_INVALID_ARGUMENT);
  EXPECT_EQ(e.field(), "bbox");
  EXPECT_EQ(e.message(), "bbox: min is greater than max");
}

}  // namespace
}  // namespace rl::mapdb
