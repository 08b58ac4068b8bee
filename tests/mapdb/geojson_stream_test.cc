#include "mapdb/geojson_stream.h"

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/landmark_map.h"
#include "mapdb/import.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::mapdb {
namespace {

struct Read {
  std::vector<FeatureLocation> at;
  std::vector<json::Value> features;
  Status status;
  int64_t progress_calls = 0;
  bool done = false;
};

Read ReadAll(const GeoJsonInput& input, size_t chunk_bytes) {
  Read r;
  GeoJsonReadOptions options;
  options.chunk_bytes = chunk_bytes;
  options.progress = [&r](const GeoJsonReadProgress& p) {
    ++r.progress_calls;
    r.done = p.done;
  };
  r.status = ReadGeoJsonFeatures(input, options, [&r](const FeatureLocation& at, json::Value f) {
    r.at.push_back(at);
    r.features.push_back(std::move(f));
    return Status::Ok();
  });
  return r;
}

Read ReadText(std::string_view text, size_t chunk_bytes = 1 << 20) {
  return ReadAll(GeoJsonInput::Text(text), chunk_bytes);
}

// Strings with escapes (quotes, brackets, a backslash before a quote), nesting, numbers and a
// member after "features": the structural scan has to get every one right across chunk ends.
constexpr const char* kSmall =
    "{\"type\": \"FeatureCollection\", \"name\": \"s [\\\"x\\\"] {\",\n"
    " \"features\": [\n"
    "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [9.95, 53.57]},\n"
    "   \"properties\": {\"id\": \"lamp-1\", \"class\": \"pole\", \"note\": \"a \\\\\\\" ] } \\u00e4\"}},\n"
    "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\", \"coordinates\": [[9.95, 53.57], "
    "[9.951, 53.571e0]]},\n"
    "   \"properties\": {\"id\": \"wall-1\", \"class\": \"wall\", \"sigma\": 2.5E-1}}\n"
    " ], \"bbox\": [9.9, 53.5, 10.0, 53.6]}\n";

std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::string path = testing::MakeTempDir("geojson_stream") + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(GeoJsonStream, HandsEachFeatureWithItsPositionWhateverTheChunkSize) {
  const Read whole = ReadText(kSmall);
  ASSERT_TRUE(whole.status.ok()) << whole.status.ToString();
  ASSERT_EQ(whole.features.size(), 2u);
  // The same values as json::Parse of the whole document.
  const json::Value doc = json::Parse(kSmall).value();
  EXPECT_EQ(whole.features[0], doc.Find("features")->as_array()[0]);
  EXPECT_EQ(whole.features[1], doc.Find("features")->as_array()[1]);
  EXPECT_EQ(whole.at[0].index, 0u);
  EXPECT_EQ(whole.at[0].origin.line, 3);
  EXPECT_EQ(whole.at[0].origin.column, 3);
  EXPECT_EQ(whole.at[0].origin.byte_offset,
            static_cast<int64_t>(std::string(kSmall).find("{\"type\": \"Feature\"")));
  EXPECT_EQ(whole.at[1].origin.line, 5);
  EXPECT_TRUE(whole.done);
  for (size_t chunk : {1, 2, 3, 7, 64}) {
    const Read r = ReadText(kSmall, chunk);
    ASSERT_TRUE(r.status.ok()) << chunk << ": " << r.status.ToString();
    EXPECT_EQ(r.features, whole.features) << chunk;
    ASSERT_EQ(r.at.size(), 2u);
    EXPECT_EQ(r.at[1].origin.byte_offset, whole.at[1].origin.byte_offset) << chunk;
    EXPECT_EQ(r.at[1].origin.column, whole.at[1].origin.column) << chunk;
    EXPECT_GE(r.progress_calls, static_cast<int64_t>(std::string_view(kSmall).size() / chunk));
  }
  // From a file, in chunks.
  const Read file = ReadAll(GeoJsonInput::File(WriteTempFile("s.geojson", kSmall)), 5);
  ASSERT_TRUE(file.status.ok()) << file.status.ToString();
  EXPECT_EQ(file.features, whole.features);
}

TEST(GeoJsonStream, TruncatedAtEveryByteIsAnErrorThatSaysWhere) {
  const std::string text = kSmall;
  const size_t end_of_document = text.rfind('}') + 1;
  for (size_t n = 0; n < text.size(); ++n) {
    for (size_t chunk : {3, 1 << 20}) {
      const Read r = ReadText(std::string_view(text).substr(0, n), chunk);
      if (n >= end_of_document) {
        EXPECT_TRUE(r.status.ok()) << n << ": " << r.status.ToString();
        continue;
      }
      ASSERT_FALSE(r.status.ok()) << "prefix of " << n << " bytes read as a whole document";
      const std::string& m = r.status.message();
      if (n == 0) {
        EXPECT_NE(m.find("empty"), std::string::npos) << m;
      } else {
        EXPECT_NE(m.find("line "), std::string::npos) << n << ": " << m;
        EXPECT_NE(m.find("(byte "), std::string::npos) << n << ": " << m;
      }
      EXPECT_EQ(r.done, false);
    }
    // And through the importer, which reports the file and skips nothing silently.
    const StatusOr<ParsedMap> m = ParseMapDocument(std::string_view(text).substr(0, n), "t.geojson", {});
    EXPECT_EQ(m.ok(), n >= end_of_document) << n;
    if (!m.ok() && n > 0) {
      EXPECT_EQ(m.status().message().rfind("t.geojson: ", 0), 0u) << m.status().message();
    }
  }
  // A cut inside a feature names the feature and where it starts.
  const size_t cut = text.find("lamp-1");
  const Read r = ReadText(std::string_view(text).substr(0, cut), 4);
  EXPECT_EQ(r.status.code(), Status::Code::kDataLoss);
  EXPECT_NE(r.status.message().find("inside feature 0 (starts at line 3, column 3"), std::string::npos)
      << r.status.message();
  EXPECT_NE(r.status.message().find("truncated"), std::string::npos);
}

TEST(GeoJsonStream, DocumentsThatAreNotFeatureCollectionsAreErrors) {
  struct Case {
    const char* text;
    const char* message_part;
  };
  const Case cases[] = {
      {"", "the file is empty"},
      {"  \n ", "the file is empty"},
      {"[1, 2]", "not a JSON object"},
      {"{\"type\": \"Feature\", \"features\": []}", "\"type\" is \"Feature\""},
      {"{\"features\": []}", "no \"type\": \"FeatureCollection\""},
      {"{\"type\": \"FeatureCollection\"}", "without a 'features' array"},
      {"{\"type\": \"FeatureCollection\", \"features\": {}}", "'features' is not an array"},
      {"{\"type\": \"FeatureCollection\", \"features\": [], \"features\": []}", "a second 'features'"},
      {"{\"type\": \"FeatureCollection\", \"features\": []} x", "unexpected text after"},
      {"{\"type\": \"FeatureCollection\" \"features\": []}", "expected ',' or '}'"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{}, ]}", "expected a value for feature 1"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{} {}]}", "expected ',' or ']' after feature 0"},
      // Unterminated strings: in a member name, in a member's value, in a feature.
      {"{\"type", "truncated"},
      {"{\"type\": \"FeatureColl", "inside member 'type'"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"a\": \"b}]}", "inside feature 0"},
      // A control character in a string, a bad escape: json::Parse's messages, with the place.
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"a\": \"\x01\"}]}", "control character"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"a\": \"\\q\"}]}", "unknown escape"},
      // NaN and numbers a double cannot hold are not JSON.
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"c\": [NaN, 1]}]}", "unexpected character 'N'"},
      {"{\"type\": \"FeatureCollection\", \"features\": [NaN]}", "unexpected character 'N'"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"c\": [1e400, 1]}]}", "out of the range"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"c\": [-Infinity, 1]}]}", "a number needs digits"},
      {"{\"type\": \"FeatureCollection\", \"features\": [{\"c\": [1, 2]]}]}", "feature 0"},
  };
  for (const Case& c : cases) {
    const Read r = ReadText(c.text, 2);
    ASSERT_FALSE(r.status.ok()) << c.text;
    EXPECT_NE(r.status.message().find(c.message_part), std::string::npos)
        << c.text << " -> " << r.status.message();
  }
  // The place of an error inside a feature is the file's line and column.
  const Read nan = ReadText("{\"type\": \"FeatureCollection\",\n \"features\": [\n  {\"c\": [NaN]}]}", 3);
  EXPECT_NE(nan.status.message().find("feature 0: line 3, column 10 (byte 54)"), std::string::npos)
      << nan.status.message();
  // A cut file on disk, through ImportMapFile: the error names the file.
  const std::string path = WriteTempFile("cut.geojson", std::string(kSmall).substr(0, 200));
  auto store = testing::MakeTempStore();
  const StatusOr<ImportReport> r = ImportMapFile(path, store.get(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path + ": "), std::string::npos) << r.status().message();
  EXPECT_EQ(store->GetMapInfo()->landmark_count, 0);
}

TEST(GeoJsonStream, FeaturesThatAreNotObjectsAreSkippedWithTheReason) {
  const std::string text = R"({"type": "FeatureCollection", "features": [
    1, "x", null, [1, 2], true,
    {"type": "Feature", "id": "node/4", "geometry": {"type": "Point", "coordinates": [9.95, 53.57]},
     "properties": {"natural": "tree"}},
    {"type": "Feature", "id": "node/5", "geometry": {"type": "Point", "coordinates": [1e300, 53.57]},
     "properties": {"natural": "tree"}}]})";
  ImportOptions osm;
  osm.format = ImportFormat::kOsmGeoJson;
  const ParsedMap m = ParseMapDocument(text, "g", osm).value();
  ASSERT_EQ(m.landmarks.size(), 1u);
  ASSERT_EQ(m.skipped.size(), 6u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(m.skipped[i].source_id, "feature " + std::to_string(i));
    EXPECT_EQ(m.skipped[i].reason, "not a JSON object");
  }
  EXPECT_EQ(m.skipped[5].source_id, "osm:node/5");  // A huge but finite number: not a longitude.
  EXPECT_NE(m.skipped[5].reason.find("longitude"), std::string::npos) << m.skipped[5].reason;
  ImportOptions drive_log;
  drive_log.format = ImportFormat::kLandmarkMapGeoJson;
  const ParsedMap d = ParseMapDocument(text, "g", drive_log).value();
  EXPECT_EQ(d.landmarks.size(), 0u);
  EXPECT_EQ(d.skipped.size(), 7u);
  EXPECT_EQ(d.skipped[0].reason, "no properties.id");
}

// The streamed drive-log import against the whole-document reader of common/ (json::Parse of
// the file, then every feature): the same landmarks and skips.
TEST(GeoJsonStream, DriveLogMapReadsAsTheWholeDocumentReaderReadsIt) {
  RL_REQUIRE_SHARED_DATA();
  std::ifstream in(testing::SharedDataDir() + "/drives/mrclam1_robot1/map.geojson", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Add skipped features (unknown class, bad geometry, a multi-part feature) to the real map.
  const size_t last = text.rfind(']');
  ASSERT_NE(last, std::string::npos);
  text.insert(last, R"(, {"type": "Feature", "geometry": {"type": "Point", "coordinates": [9.9, 53.5]},
     "properties": {"id": "s", "class": "statue"}},
    {"type": "Feature", "geometry": {"type": "MultiPoint", "coordinates": [[9.9, 53.5], [9.91, 53.5]]},
     "properties": {"id": "m", "class": "tree", "height": 3}},
    {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[9.9, 53.5]]},
     "properties": {"id": "w", "class": "wall"}})");
  std::vector<rl::SkippedFeature> skipped;
  const LandmarkMap whole = ParseLandmarkMapGeoJson(text, &skipped).value();
  for (size_t chunk : {size_t{7}, size_t{1} << 20}) {
    ImportOptions options;
    options.read_chunk_bytes = chunk;
    const ParsedMap m = ParseMapDocument(text, "map.geojson", options).value();
    EXPECT_EQ(m.format, ImportFormat::kLandmarkMapGeoJson);
    ASSERT_EQ(m.landmarks.size(), whole.features.size());
    for (size_t i = 0; i < whole.features.size(); ++i) {
      EXPECT_EQ(m.landmarks[i].provenance.source_id, whole.features[i].id);
      EXPECT_EQ(m.landmarks[i].landmark_class, whole.features[i].landmark_class);
      ASSERT_EQ(m.landmarks[i].geometry_wgs84.size(), whole.features[i].geometry.size());
      EXPECT_EQ(m.landmarks[i].geometry_wgs84[0].lat_deg, whole.features[i].geometry[0].lat_deg);
    }
    ASSERT_EQ(m.skipped.size(), skipped.size());
    for (size_t i = 0; i < skipped.size(); ++i) EXPECT_EQ(m.skipped[i].reason, skipped[i].reason);
  }
}

TEST(GeoJsonStream, DriveLogFileIsImportedInOnePassWithProgress) {
  const std::string path = WriteTempFile("map.geojson", kSmall);
  auto store = testing::MakeTempStore();
  ImportOptions options;
  options.read_chunk_bytes = 16;
  std::vector<ImportReadProgress> calls;
  options.read_progress = [&calls](const ImportReadProgress& p) { calls.push_back(p); };
  const ImportReport r = ImportMapFile(path, store.get(), options).value();
  EXPECT_EQ(r.format, ImportFormat::kLandmarkMapGeoJson);
  EXPECT_EQ(r.added, 2);
  ASSERT_GE(calls.size(), std::string_view(kSmall).size() / 16);
  for (const ImportReadProgress& p : calls) EXPECT_EQ(p.pass, 1);  // Detected while reading.
  EXPECT_TRUE(calls.back().done);
  EXPECT_EQ(calls.back().features_read, 2);
  EXPECT_EQ(calls.back().bytes_read, static_cast<int64_t>(std::string_view(kSmall).size()));
  EXPECT_EQ(calls.back().bytes_total, calls.back().bytes_read);
  // Again: nothing changes.
  const ImportReport again = ImportMapFile(path, store.get(), {}).value();
  EXPECT_EQ(again.unchanged, 2);
  EXPECT_EQ(again.last_revision, Revision(0));
}

// The streamed OSM import of the Hamburg extract gives what the whole-document importer gave
// (commit b6b825c, before the streaming reader): per-class counts, the skipped list in its
// order, and every stored (source id, content hash), as digests of sqlite3's output of the file.
TEST(GeoJsonStream, HamburgImportIsTheSameAsTheWholeDocumentImporter) {
  RL_REQUIRE_SHARED_DATA();
  const std::string path = testing::SharedDataDir() + "/osm_hamburg/hamburg_city_1km2.geojson";
  std::string db;
  auto store = testing::MakeTempStore(&db);
  ImportOptions options;
  options.read_chunk_bytes = 4096;
  int64_t read_calls = 0, pass2_calls = 0;
  options.read_progress = [&](const ImportReadProgress& p) {
    ++read_calls;
    pass2_calls += p.pass == 2;
  };
  const ImportReport r = ImportMapFile(path, store.get(), options).value();
  EXPECT_EQ(r.format, ImportFormat::kOsmGeoJson);
  EXPECT_GT(read_calls, 2 * 2044629 / 4096);  // Both passes report every chunk.
  EXPECT_GT(pass2_calls, 2044629 / 4096);
  const int64_t expected[] = {277, 843, 7269, 7625, 54, 0, 0, 0};  // pole .. lane_marking
  for (LandmarkClass c : AllLandmarkClasses()) {
    EXPECT_EQ(r.per_class[static_cast<int>(c)], expected[static_cast<int>(c)]) << LandmarkClassName(c);
  }
  store.reset();
  const testing::ImportDigest d = testing::DigestImport(r, db);
  EXPECT_EQ(d.skipped, 2528u);
  EXPECT_EQ(d.skipped_fnv1a, 0x9314484aacf9a53aull);
  EXPECT_EQ(d.rows, 16068);
  EXPECT_EQ(d.rows_fnv1a, 0x18be59feddae7ed0ull);
}

}  // namespace
}  // namespace rl::mapdb
