#include "mapdb/import.h"

#include <cmath>
#include <fstream>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "mapdb/export_geojson.h"
#include "mapdb/osm_rules.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::mapdb {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int64_t Count(const ParsedMap& m, LandmarkClass c) {
  int64_t n = 0;
  for (const Landmark& l : m.landmarks) n += l.landmark_class == c;
  return n;
}

int64_t Rule(const ParsedMap& m, const std::string& name) {
  auto it = m.rule_counts.find(name);
  return it == m.rule_counts.end() ? 0 : it->second;
}

bool SkippedWith(const ParsedMap& m, const std::string& id, const std::string& reason_part) {
  for (const SkippedFeature& s : m.skipped) {
    if (s.source_id == id && s.reason.find(reason_part) != std::string::npos) return true;
  }
  return false;
}

std::string HamburgPath() { return testing::SharedDataDir() + "/osm_hamburg/hamburg_city_1km2.geojson"; }
std::string Lanelet2Path() {
  return testing::SharedDataDir() + "/lanelet2_mapping_example/mapping_example.osm";
}

TEST(Import, HamburgCountsMatchTheExtractReadme) {
  RL_REQUIRE_SHARED_DATA();
  const ParsedMap m = ParseMapDocument(ReadFile(HamburgPath()), "hamburg", {}).value();
  EXPECT_EQ(m.format, ImportFormat::kOsmGeoJson);
  // The class counts of ../shared/data/osm_hamburg/README.md for the 1 km2 file.
  EXPECT_EQ(Rule(m, "natural=tree"), 843);
  EXPECT_EQ(Rule(m, "highway=street_lamp"), 159);
  EXPECT_EQ(Rule(m, "barrier=bollard"), 50);
  EXPECT_EQ(Rule(m, "highway=traffic_signals"), 41);
  EXPECT_EQ(Rule(m, "building"), 1098);
  EXPECT_EQ(Rule(m, "barrier=wall") + Rule(m, "barrier=retaining_wall"), 13);
  EXPECT_EQ(Rule(m, "barrier=fence"), 54);
  EXPECT_EQ(Count(m, LandmarkClass::kTree), 843);
  EXPECT_EQ(Count(m, LandmarkClass::kFence), 54);
  int64_t pole_rules = 0;
  for (const auto& [rule, n] : m.rule_counts) {
    if (rule.rfind("highway=", 0) == 0 || rule == "barrier=bollard" || rule == "traffic_sign" ||
        rule == "advertising=column" || rule == "man_made=mast" || rule == "power=pole") {
      pole_rules += n;
    }
  }
  EXPECT_EQ(Count(m, LandmarkClass::kPole), pole_rules);
  EXPECT_GE(Count(m, LandmarkClass::kPole), 159 + 50 + 41);
  // Buildings give corners and walls; terraces share party walls that are not landmarks.
  EXPECT_GT(Count(m, LandmarkClass::kCorner), 3 * 1098);
  EXPECT_GT(Count(m, LandmarkClass::kWall), 3 * 1098);
  EXPECT_GT(Rule(m, "building edges shared with a neighbour (party wall, no wall)"), 1000);
  EXPECT_GT(Rule(m, "building edges cut by the extract's box (no wall)"), 10);
  EXPECT_EQ(Count(m, LandmarkClass::kCurb) + Count(m, LandmarkClass::kGuardrail) +
                Count(m, LandmarkClass::kLaneMarking), 0);  // Not mapped in this area of OSM.
  // Every landmark is valid and has a unique source id.
  std::set<std::string> ids;
  for (const Landmark& l : m.landmarks) {
    ASSERT_TRUE(ValidateLandmark(l).ok()) << ValidateLandmark(l).ToString();
    EXPECT_TRUE(ids.insert(l.provenance.source_id).second) << l.provenance.source_id;
  }
  EXPECT_TRUE(SkippedWith(m, "osm:way/19821083", "highway=footway"));
}

TEST(Import, ReimportingTheSameFileChangesNothing) {
  RL_REQUIRE_SHARED_DATA();
  auto store = testing::MakeTempStore();
  const ImportReport first = ImportMapFile(HamburgPath(), store.get(), {}).value();
  EXPECT_GT(first.added, 10000);
  EXPECT_EQ(first.modified, 0);
  EXPECT_EQ(first.first_revision, Revision(1));
  const MapInfo info = store->GetMapInfo().value();
  for (LandmarkClass c : AllLandmarkClasses()) {
    EXPECT_EQ(info.active_per_class[static_cast<int>(c)], first.per_class[static_cast<int>(c)]);
  }
  const ImportReport second = ImportMapFile(HamburgPath(), store.get(), {}).value();
  EXPECT_EQ(second.added, 0);
  EXPECT_EQ(second.modified, 0);
  EXPECT_EQ(second.unchanged, first.added);
  EXPECT_EQ(second.last_revision, Revision(0));
  EXPECT_EQ(store->GetRevision().value(), Revision(1));
  // The export of the map, imported as a drive-log map, is the same map.
  LandmarkQuery all;
  all.bbox = GeoBox{-180, -90, 180, 90};
  all.max_results = SIZE_MAX;
  const std::string exported = LandmarksToGeoJson(store->QueryLandmarks(all)->landmarks);
  ImportOptions options;
  const ParsedMap again = ParseMapDocument(exported, "export", options).value();
  EXPECT_EQ(again.format, ImportFormat::kLandmarkMapGeoJson);
  const ImportReport third = WriteParsedMap(again, store.get(), options, "test").value();
  EXPECT_EQ(third.unchanged, first.added);
  EXPECT_EQ(third.added + third.modified, 0);
}

// A drive-log-like map of n trees and walls over a few km around Hamburg (enough rows for the
// bulk load into an empty store).
ParsedMap SyntheticMap(int n) {
  ParsedMap m;
  m.format = ImportFormat::kLandmarkMapGeoJson;
  for (int i = 0; i < n; ++i) {
    Landmark l;
    const double lat = 53.54 + 0.03 * ((i * 37) % 101) / 101.0;
    const double lon = 9.95 + 0.05 * ((i * 53) % 97) / 97.0;
    if (i % 5 == 0) {
      l.landmark_class = LandmarkClass::kWall;
      l.geometry_wgs84 = {LatLon{lat, lon}, LatLon{lat + 1e-4, lon + 2e-4}};
    } else {
      l.landmark_class = LandmarkClass::kTree;
      l.geometry_wgs84 = {LatLon{lat, lon}};
    }
    l.covariance_en_m2 = IsotropicCovariance(0.3 + 0.001 * (i % 50));
    l.provenance.source_id = "map:synthetic/" + std::to_string(i);
    l.provenance.dataset = "synthetic";
    l.properties_json = "{\"n\":" + std::to_string(i) + "}";
    m.landmarks.push_back(std::move(l));
  }
  return m;
}

TEST(Import, BulkImportReportsProgressAndKeepsTheContent) {
  constexpr int kN = 2500;
  const ParsedMap input = SyntheticMap(kN);
  auto store = testing::MakeTempStore();
  ImportOptions options;
  options.progress_every_landmarks = 300;
  std::vector<ImportProgress> calls;
  options.progress = [&calls](const ImportProgress& p) { calls.push_back(p); };
  ParsedMap moved = input;
  const ImportReport report = WriteParsedMap(std::move(moved), store.get(), options, "test").value();
  EXPECT_EQ(report.added, kN);
  EXPECT_EQ(report.first_revision, Revision(1));
  EXPECT_EQ(report.last_revision, Revision(1));  // One batch: a bulk load.
  // Inside the open transaction every 300 rows (never the last row), then the commit.
  ASSERT_EQ(calls.size(), static_cast<size_t>((kN - 1) / 300 + 1));
  for (size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].landmarks_total, kN);
    if (i > 0) {
      EXPECT_GT(calls[i].landmarks_written, calls[i - 1].landmarks_written);
    }
    EXPECT_EQ(calls[i].committed, i + 1 == calls.size());
    if (i + 1 < calls.size()) {
      EXPECT_EQ(calls[i].landmarks_written, static_cast<int64_t>(300 * (i + 1)));
    }
  }
  EXPECT_EQ(calls.back().landmarks_written, kN);
  // The moved-in landmarks are stored as they were parsed.
  LandmarkQuery all;
  all.bbox = GeoBox{-180, -90, 180, 90};
  all.max_results = SIZE_MAX;
  const std::vector<Landmark> stored = store->QueryLandmarks(all).value().landmarks;
  ASSERT_EQ(stored.size(), static_cast<size_t>(kN));
  std::map<std::string, const Landmark*> by_source;
  for (const Landmark& l : stored) by_source[l.provenance.source_id] = &l;
  for (const Landmark& want : input.landmarks) {
    auto it = by_source.find(want.provenance.source_id);
    ASSERT_NE(it, by_source.end()) << want.provenance.source_id;
    const Landmark& got = *it->second;
    EXPECT_EQ(ContentHash(got), ContentHash(want)) << want.provenance.source_id;
    EXPECT_EQ(got.landmark_class, want.landmark_class);
    ASSERT_EQ(got.geometry_wgs84.size(), want.geometry_wgs84.size());
    EXPECT_EQ(got.geometry_wgs84[0].lat_deg, want.geometry_wgs84[0].lat_deg);
    EXPECT_EQ(got.geometry_wgs84[0].lon_deg, want.geometry_wgs84[0].lon_deg);
    EXPECT_EQ(got.properties_json, want.properties_json);
    EXPECT_EQ(got.covariance_en_m2, want.covariance_en_m2);
  }
  // Into a store with landmarks: batches of 1000, progress inside each and after each commit.
  calls.clear();
  options.batch_size = 1000;
  ParsedMap changed = SyntheticMap(kN);
  for (Landmark& l : changed.landmarks) l.properties_json = "{\"changed\":true}";
  const ImportReport again = WriteParsedMap(std::move(changed), store.get(), options, "test").value();
  EXPECT_EQ(again.modified, kN);
  std::vector<int64_t> committed;
  for (size_t i = 0; i < calls.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(calls[i].landmarks_written, calls[i - 1].landmarks_written);
    }
    if (calls[i].committed) committed.push_back(calls[i].landmarks_written);
  }
  EXPECT_EQ(committed, (std::vector<int64_t>{1000, 2000, 2500}));
  // 300, 600, 900 rows into each batch of 1000 and 300 into the last one (500 rows), 3 commits.
  EXPECT_EQ(calls.size(), 3u + 3u + 1u + 3u);
}

// Stored maps keep their content_hash column: a re-import compares against it, so the hash of
// given content must never change. The values are FNV-1a over the documented byte layout
// (little-endian int64 and float64, computed independently of this code).
TEST(ContentHash, ValuesOfStoredMapsStayValid) {
  Landmark corner;
  corner.landmark_class = LandmarkClass::kCorner;
  corner.geometry_wgs84 = {LatLon{53.55, 9.99}};
  corner.covariance_en_m2 = IsotropicCovariance(0.5);
  corner.provenance.source_id = "osm:node/123";
  corner.provenance.dataset = "not hashed";
  EXPECT_EQ(ContentHash(corner), 7512509109718703972ULL);
  Landmark rail;
  rail.landmark_class = LandmarkClass::kGuardrail;
  rail.geometry_wgs84 = {LatLon{53.55, 9.99}, LatLon{53.5501, -0.0}};
  rail.covariance_en_m2 << 0.04, 0.01, 0.01, 0.09;
  rail.provenance.source = LandmarkSource::kFleet;
  rail.provenance.source_id = "fleet:wall/7";
  rail.provenance.drive_ids = {"drive_a", "drive_b"};
  rail.evidence.observation_count = 12;
  rail.evidence.first_seen = UnixTime{1.7e9};
  rail.evidence.last_seen = UnixTime{1.7e9 + 3600.5};
  rail.state = LandmarkState::kProposed;
  rail.properties_json = R"({"height":"2"})";
  EXPECT_EQ(ContentHash(rail), 7572676643203102018ULL);
  EXPECT_TRUE(ValidateLandmark(rail).ok());
  rail.geometry_wgs84[1].lon_deg = 0.0;  // -0 and +0 hash alike.
  EXPECT_EQ(ContentHash(rail), 7572676643203102018ULL);
}

TEST(ValidateLandmark, NamesTheSourceIdAndTheField) {
  Landmark l;
  l.landmark_class = LandmarkClass::kWall;
  l.provenance.source_id = "osm:way/9";
  l.geometry_wgs84 = {LatLon{53.55, 9.99}, LatLon{91.0, 9.99}};
  Status s = ValidateLandmark(l);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.ToString().find("landmark 'osm:way/9': geometry vertex 1"), std::string::npos) << s.ToString();
  EXPECT_NE(s.ToString().find("latitude"), std::string::npos) << s.ToString();
  l.geometry_wgs84 = {LatLon{53.55, 9.99}};
  s = ValidateLandmark(l);
  EXPECT_NE(s.ToString().find("landmark 'osm:way/9': geometry of class wall needs >= 2 vertices, has 1"),
            std::string::npos) << s.ToString();
  l.geometry_wgs84 = {LatLon{53.55, 9.99}, LatLon{53.55, 9.99}};
  EXPECT_NE(ValidateLandmark(l).ToString().find("polyline has no length"), std::string::npos);
  l.geometry_wgs84 = {LatLon{53.55, 9.99}, LatLon{53.56, 9.99}};
  EXPECT_TRUE(ValidateLandmark(l).ok());
  l.covariance_en_m2(0, 1) = 0.3;
  EXPECT_NE(ValidateLandmark(l).ToString().find("landmark 'osm:way/9': covariance is not symmetric"),
            std::string::npos);
  l.covariance_en_m2(1, 0) = 0.3;
  EXPECT_NE(ValidateLandmark(l).ToString().find("not positive semi-definite"), std::string::npos);
  l.covariance_en_m2 = IsotropicCovariance(0.5);
  l.properties_json = "[]";
  EXPECT_NE(ValidateLandmark(l).ToString().find("properties_json is not a JSON object"), std::string::npos);
  l.provenance.source_id.clear();
  EXPECT_NE(ValidateLandmark(l).ToString().find("without provenance.source_id"), std::string::npos);
}

TEST(Import, Lanelet2CountsMatchTheExampleReadme) {
  RL_REQUIRE_SHARED_DATA();
  const ParsedMap m = ParseMapDocument(ReadFile(Lanelet2Path()), "lanelet2", {}).value();
  EXPECT_EQ(m.format, ImportFormat::kLanelet2Xml);
  EXPECT_EQ(Count(m, LandmarkClass::kCurb), 325);
  EXPECT_EQ(Count(m, LandmarkClass::kLaneMarking), 102 + 85);
  EXPECT_EQ(Count(m, LandmarkClass::kWall), 36);
  EXPECT_EQ(Count(m, LandmarkClass::kFence), 11);
  EXPECT_EQ(Count(m, LandmarkClass::kGuardrail), 4);
  EXPECT_EQ(Count(m, LandmarkClass::kPole), 11 + 10);
  EXPECT_TRUE(SkippedWith(m, "lanelet2:relation/42440", "not landmarks"));
  for (const Landmark& l : m.landmarks) {
    EXPECT_EQ(l.provenance.source_id.rfind("lanelet2:way/", 0), 0u);
    EXPECT_NEAR(l.geometry_wgs84[0].lat_deg, 49.006, 0.01);
  }
  auto store = testing::MakeTempStore();
  ASSERT_TRUE(WriteParsedMap(m, store.get(), {}, "test").ok());
  const ImportReport again = WriteParsedMap(m, store.get(), {}, "test").value();
  EXPECT_EQ(again.unchanged, 584);
  EXPECT_EQ(store->GetMapInfo()->landmark_count, 584);
}

TEST(Import, DriveLogMapKeepsIdsSigmaAndProperties) {
  const std::string text = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.95, 53.57]},
     "properties": {"id": "lamp-1", "class": "pole", "sigma": 0.3, "height": 6}},
    {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[9.95, 53.57], [9.951, 53.571]]},
     "properties": {"id": "wall-1", "class": "wall"}},
    {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.95, 53.57]},
     "properties": {"id": "x", "class": "statue"}}]})";
  const ParsedMap m = ParseMapDocument(text, "map.geojson", {}).value();
  EXPECT_EQ(m.format, ImportFormat::kLandmarkMapGeoJson);
  ASSERT_EQ(m.landmarks.size(), 2u);
  EXPECT_EQ(m.landmarks[0].provenance.source_id, "lamp-1");
  EXPECT_DOUBLE_EQ(m.landmarks[0].covariance_en_m2(0, 0), 0.09);
  EXPECT_EQ(m.landmarks[0].properties_json, R"({"height":6})");
  EXPECT_DOUBLE_EQ(m.landmarks[1].covariance_en_m2(1, 1), 0.25);  // The default 0.5 m.
  EXPECT_TRUE(SkippedWith(m, "x", "unknown class 'statue'"));
}

TEST(Import, MalformedDocumentsNameTheLine) {
  const StatusOr<ParsedMap> json = ParseMapDocument(
      "{\"type\": \"FeatureCollection\",\n \"features\": [\n  {\"type\": \"Feature\",,}]}", "bad.geojson", {});
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.status().message().find("bad.geojson"), std::string::npos);
  EXPECT_NE(json.status().message().find("line 3"), std::string::npos) << json.status().message();

  const StatusOr<ParsedMap> xml = ParseMapDocument(
      "<?xml version='1.0'?>\n<osm version='0.6'>\n  <node id='1' lat='49.0 lon='8.4'/>\n</osm>\n",
      "bad.osm", {});
  ASSERT_FALSE(xml.ok());
  EXPECT_NE(xml.status().message().find("bad.osm: line 3"), std::string::npos) << xml.status().message();

  const StatusOr<ParsedMap> mismatched = ParseMapDocument(
      "<osm>\n<way id='1'>\n<nd ref='1'/>\n</node>\n</osm>", "m.osm", {});
  ASSERT_FALSE(mismatched.ok());
  EXPECT_NE(mismatched.status().message().find("line 4"), std::string::npos);
  const StatusOr<ParsedMap> truncated = ParseMapDocument("<osm>\n<way id='1'>\n", "t.osm", {});
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos);

  EXPECT_FALSE(ParseMapDocument("", "empty", {}).ok());
  EXPECT_FALSE(ParseMapDocument("[1, 2]", "array", {}).ok());
  EXPECT_FALSE(ParseMapDocument("{\"type\": \"Feature\"}", "feature", {}).ok());
  EXPECT_FALSE(ParseMapDocument("<html></html>", "html", {}).ok());
}

TEST(Import, BadCoordinatesSkipTheFeatureWithTheReason) {
  const std::string geojson = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "id": "node/1", "geometry": {"type": "Point", "coordinates": [9.95, 95.0]},
     "properties": {"highway": "street_lamp"}},
    {"type": "Feature", "id": "node/2", "geometry": {"type": "Point", "coordinates": [200.0, 53.0]},
     "properties": {"natural": "tree"}},
    {"type": "Feature", "id": "node/3", "geometry": {"type": "Point", "coordinates": ["a", 53.0]},
     "properties": {"natural": "tree"}},
    {"type": "Feature", "id": "node/4", "geometry": {"type": "Point", "coordinates": [9.95, 53.57]},
     "properties": {"natural": "tree"}}]})";
  const ParsedMap m = ParseMapDocument(geojson, "g", {}).value();
  ASSERT_EQ(m.landmarks.size(), 1u);
  EXPECT_TRUE(SkippedWith(m, "osm:node/1", "latitude"));
  EXPECT_TRUE(SkippedWith(m, "osm:node/2", "longitude"));
  EXPECT_TRUE(SkippedWith(m, "osm:node/3", "[lon, lat]"));

  const std::string xml =
      "<osm version='0.6'>\n"
      "  <node id='1' lat='nan' lon='8.4'/>\n"
      "  <node id='2' lat='49.0' lon='8.4'/>\n"
      "  <node id='3' lat='49.0' lon='8.5'/>\n"
      "  <way id='10'><nd ref='1'/><nd ref='2'/><tag k='type' v='curbstone'/></way>\n"
      "  <way id='11'><nd ref='2'/><nd ref='99'/><tag k='type' v='curbstone'/></way>\n"
      "  <way id='12'><nd ref='2'/><nd ref='3'/><tag k='type' v='curbstone'/></way>\n"
      "</osm>\n";
  const ParsedMap x = ParseMapDocument(xml, "x.osm", {}).value();
  EXPECT_EQ(x.format, ImportFormat::kLanelet2Xml);
  ASSERT_EQ(x.landmarks.size(), 1u);
  EXPECT_EQ(x.landmarks[0].provenance.source_id, "lanelet2:way/12");
  EXPECT_TRUE(SkippedWith(x, "lanelet2:way/10", "line 2: node 1"));
  EXPECT_TRUE(SkippedWith(x, "lanelet2:way/10", "finite"));
  EXPECT_TRUE(SkippedWith(x, "lanelet2:way/11", "node 99"));
}

TEST(Import, EntitiesAndCommentsInOsmXml) {
  const std::string xml =
      "<?xml version='1.0' encoding='UTF-8'?>\n<!-- a comment with <tags> -->\n"
      "<osm version=\"0.6\">\n"
      "  <node id=\"5\" lat=\"53.57\" lon=\"9.95\">\n"
      "    <tag k=\"highway\" v=\"street_lamp\"/>\n"
      "    <tag k=\"name\" v=\"A &amp; B &#228;\"/>\n"
      "  </node>\n</osm>\n";
  const ParsedMap m = ParseMapDocument(xml, "e.osm", {}).value();
  EXPECT_EQ(m.format, ImportFormat::kOsmXml);
  ASSERT_EQ(m.landmarks.size(), 1u);
  EXPECT_EQ(m.landmarks[0].provenance.source_id, "osm:node/5");
  EXPECT_NE(m.landmarks[0].properties_json.find("A & B \xC3\xA4"), std::string::npos);
}

TEST(BuildingSplit, RectangleHasFourCornersAndFourWalls) {
  const double d = 0.0002;  // ~15-22 m.
  const std::vector<LatLon> ring = NormaliseRing(
      {{53.5, 9.9}, {53.5, 9.9 + d}, {53.5 + d, 9.9 + d}, {53.5 + d, 9.9}, {53.5, 9.9}});
  ASSERT_EQ(ring.size(), 4u);
  const BuildingParts p = SplitBuildingRing(ring, {}, {});
  EXPECT_EQ(p.corners.size(), 4u);
  EXPECT_EQ(p.walls.size(), 4u);
  // A vertex in the middle of an edge is not a corner and does not split the wall.
  const std::vector<LatLon> ring5 = {{53.5, 9.9}, {53.5, 9.9 + d / 2}, {53.5, 9.9 + d},
                                     {53.5 + d, 9.9 + d}, {53.5 + d, 9.9}};
  const BuildingParts q = SplitBuildingRing(ring5, {}, {});
  EXPECT_EQ(q.corners.size(), 4u);
  EXPECT_EQ(q.walls.size(), 4u);
  // A party wall (edge 1) gives no wall and its ends are left to the block outline.
  const BuildingParts r = SplitBuildingRing(ring, {false, true, false, false}, {});
  EXPECT_EQ(r.walls.size(), 3u);
  EXPECT_EQ(r.corners.size(), 2u);
}

TEST(BuildingSplit, TerraceOfTwoHousesIsOneBlock) {
  // Two glued houses: the shared edge is a party wall, the junction vertices on the straight
  // facades are not corners; the block has 4 corners and 6 walls (3 per house).
  const std::string text = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "id": "way/1", "properties": {"building": "yes"}, "geometry": {"type": "Polygon",
     "coordinates": [[[9.9, 53.5], [9.9003, 53.5], [9.9003, 53.5002], [9.9, 53.5002], [9.9, 53.5]]]}},
    {"type": "Feature", "id": "way/2", "properties": {"building": "yes"}, "geometry": {"type": "Polygon",
     "coordinates": [[[9.9003, 53.5], [9.9006, 53.5], [9.9006, 53.5002], [9.9003, 53.5002], [9.9003, 53.5]]]}},
    {"type": "Feature", "id": "node/9", "properties": {}, "geometry": {"type": "Point", "coordinates": [9.80, 53.40]}},
    {"type": "Feature", "id": "node/8", "properties": {}, "geometry": {"type": "Point", "coordinates": [10.0, 53.60]}}]})";
  const ParsedMap m = ParseOsmGeoJson(text, "t", {}).value();
  EXPECT_EQ(Count(m, LandmarkClass::kCorner), 4);
  EXPECT_EQ(Count(m, LandmarkClass::kWall), 6);
  EXPECT_EQ(Rule(m, "building edges shared with a neighbour (party wall, no wall)"), 2);
}

}  // namespace
}  // namespace rl::mapdb
