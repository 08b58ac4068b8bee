#include "mapdb/xml_stream.h"

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapdb/import.h"
#include "mapdb/osm_xml.h"
#include "tests/helpers/mapdb_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::mapdb {
namespace {

struct Read {
  std::vector<XmlTag> tags;
  Status status;
};

Read ReadAll(const XmlInput& input, size_t chunk_bytes) {
  Read r;
  XmlReadOptions options;
  options.chunk_bytes = chunk_bytes;
  XmlPullReader reader(input, options);
  XmlTag t;
  while (true) {
    StatusOr<bool> more = reader.Next(&t);
    if (!more.ok()) {
      r.status = more.status();
      return r;
    }
    if (!more.value()) return r;
    r.tags.push_back(t);
  }
}

Read ReadText(std::string_view text, size_t chunk_bytes = 1 << 20) {
  return ReadAll(XmlInput::Text(text), chunk_bytes);
}

std::string Message(std::string_view text, size_t chunk_bytes = 1 << 20) {
  const Read r = ReadText(text, chunk_bytes);
  return r.status.ok() ? "(read without error)" : r.status.message();
}

// Everything the reader reads past or decodes, with terminators that a chunk end can split: a
// byte order mark, a prolog, a DOCTYPE with an internal subset, comments and CDATA holding
// '<', '>' and quotes, both quote styles, entities and character references, multi-byte UTF-8
// in values, a tag across lines.
constexpr const char* kSmall =
    "\xEF\xBB\xBF<?xml version='1.0' encoding='UTF-8'?>\n"
    "<!DOCTYPE osm [ <!ELEMENT osm ANY> ]>\n"
    "<!-- a comment with <tags> and 'quotes' -- >-->\n"
    "<osm version=\"0.6\" generator='test'>\n"
    "  <node id='1' lat='53.57' lon='9.95'>\n"
    "    <tag k='name' v='Stra\xC3\x9F\x65 &amp; &lt;Platz&gt; &quot;&apos;&#228;&#x20AC;'/>\n"
    "    <tag k=\"highway\" v=\"street_lamp\" />\n"
    "  </node>\n"
    "  <![CDATA[ <node id='9'/> ]]>\n"
    "  <way\n      id='2'><nd ref='1'/></way>\n"
    "</osm>\n"
    "<!-- trailing -->\n";

TEST(XmlStream, HandsEachTagWithItsPositionWhateverTheChunkSize) {
  const Read whole = ReadText(kSmall);
  ASSERT_TRUE(whole.status.ok()) << whole.status.ToString();
  // osm, node, tag, tag, /node, way, nd, /way, /osm
  ASSERT_EQ(whole.tags.size(), 9u);
  EXPECT_EQ(whole.tags[0].name, "osm");
  EXPECT_EQ(*whole.tags[0].Find("generator"), "test");
  EXPECT_EQ(whole.tags[0].at.line, 4);
  EXPECT_EQ(whole.tags[0].at.column, 1);
  EXPECT_EQ(whole.tags[0].at.byte, static_cast<int64_t>(std::string(kSmall).find("<osm")));
  EXPECT_EQ(*whole.tags[2].Find("v"), "Stra\xC3\x9F\x65 & <Platz> \"'\xC3\xA4\xE2\x82\xAC");
  EXPECT_TRUE(whole.tags[2].self_closing);
  EXPECT_EQ(whole.tags[4].kind, XmlTag::Kind::kEnd);
  EXPECT_EQ(whole.tags[5].name, "way");
  EXPECT_EQ(*whole.tags[5].Find("id"), "2");
  EXPECT_EQ(whole.tags[5].at.line, 10);
  EXPECT_EQ(whole.tags[5].at.column, 3);
  EXPECT_EQ(whole.tags[6].at.line, 11);
  EXPECT_EQ(whole.tags[6].at.column, 14);
  for (size_t chunk = 1; chunk <= 17; ++chunk) {
    const Read r = ReadText(kSmall, chunk);
    ASSERT_TRUE(r.status.ok()) << chunk << ": " << r.status.ToString();
    ASSERT_EQ(r.tags.size(), whole.tags.size()) << chunk;
    for (size_t i = 0; i < r.tags.size(); ++i) {
      EXPECT_EQ(r.tags[i].name, whole.tags[i].name) << chunk;
      EXPECT_EQ(r.tags[i].at.byte, whole.tags[i].at.byte) << chunk;
      EXPECT_EQ(r.tags[i].at.column, whole.tags[i].at.column) << chunk;
      ASSERT_EQ(r.tags[i].attributes.size(), whole.tags[i].attributes.size()) << chunk;
      for (size_t a = 0; a < r.tags[i].attributes.size(); ++a) {
        EXPECT_EQ(r.tags[i].attributes[a].value, whole.tags[i].attributes[a].value) << chunk;
      }
    }
  }
  const std::string path = testing::MakeTempDir("xml_stream") + "/s.osm";
  std::ofstream(path, std::ios::binary) << kSmall;
  const Read file = ReadAll(XmlInput::File(path), 5);
  ASSERT_TRUE(file.status.ok()) << file.status.ToString();
  EXPECT_EQ(file.tags.size(), whole.tags.size());
}

TEST(XmlStream, MalformedXmlIsAnErrorThatSaysWhere) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"<osm>\n  <node id='1 lat=\"2\"/>\n</osm>",
       "line 3, column 1 (byte 30): '<' in the value of attribute 'id' that starts at line 2, column 12"},
      {"<osm a='1' a='2'/>", "line 1, column 12 (byte 11): attribute 'a' appears twice"},
      {"<osm a='1'b='2'/>", "column 11 (byte 10): expected white space before the attribute"},
      {"<osm a=1/>", "column 8 (byte 7): the value of attribute 'a' of the tag <osm> is not quoted"},
      {"<osm a/>", "attribute 'a' of the tag <osm> has no value"},
      {"<osm v='a & b'/>", "line 1, column 11 (byte 10): bad entity"},
      {"<osm v='&nbsp;'/>", "column 9 (byte 8): unknown entity &nbsp;"},
      {"<osm v='&#xD800;'/>", "bad character reference &#xD800;"},
      {"<osm v='&#0;'/>", "bad character reference &#0;"},
      {"<osm v='&#x110000;'/>", "bad character reference"},
      {"<osm v='&#12a;'/>", "bad character reference"},
      {"<osm>\n<way>\n</node>\n</osm>", "line 3, column 1 (byte 12): end tag </node> does not match <way> that starts at line 2"},
      {"<osm/>\n<osm/>", "line 2, column 1 (byte 7): a second root element <osm>"},
      {"<osm/>\ntext", "line 2, column 1 (byte 7): unexpected 't' after the root element"},
      {"x<osm/>", "unexpected 'x' before the root element"},
      {"", "line 1, column 1 (byte 0): no root element"},
      {"  \n<!-- only -->\n", "line 3, column 1 (byte 17): no root element"},
      {"<osm></ osm>", "expected an element name after '<', found ' '"},
      {"<osm><1/></osm>", "column 7 (byte 6): expected an element name after '<', found '1'"},
      {"<osm></osm x='1'>", "unexpected 'x' in the end tag </osm>"},
      {"<osm/ >", "expected '>' after '/' in the tag <osm>"},
      // Not UTF-8: a Latin-1 byte, an overlong form, a surrogate, a cut sequence, a control byte.
      {"<osm v='Stra\xDF\x65'/>", "line 1, column 13 (byte 12): invalid UTF-8 sequence"},
      {"<osm v='\xFF'/>", "column 9 (byte 8): invalid UTF-8 byte 0xFF"},
      {"<osm v='\xC0\x80'/>", "invalid UTF-8 byte 0xC0"},
      {"<osm v='\xED\xA0\x80'/>", "column 9 (byte 8): invalid UTF-8 sequence"},
      {"<osm v='\x01'/>", "control character byte 0x01"},
      {"<osm/>\n\xE2\x82", "line 2, column 1 (byte 7): the file ends inside a UTF-8 sequence"},
      // Cut files.
      {"<osm>\n  <node id='1'", "line 2, column 15 (byte 20): the file ends inside the tag <node> that starts at line 2, column 3"},
      {"<osm>\n  <node v='abc", "the file ends inside the value of attribute 'v' that starts at line 2, column 11"},
      {"<osm>\n  <node/>\n", "line 3, column 1 (byte 16): the file ends inside <osm> that starts at line 1, column 1"},
      {"<osm><!-- abc", "the file ends inside a comment that starts at line 1, column 6"},
      {"<osm><![CDATA[ abc", "the file ends inside a CDATA section"},
      {"<?xml version='1.0'", "the file ends inside a processing instruction"},
      {"<osm v='&amp", "the file ends inside the entity that starts at line 1, column 9"},
  };
  for (const Case& c : cases) {
    for (size_t chunk : {1, 3, 1 << 20}) {
      const std::string m = Message(c.text, chunk);
      EXPECT_NE(m.find(c.message), std::string::npos) << "'" << c.text << "' chunk " << chunk << ": " << m;
    }
  }
  EXPECT_EQ(ReadText("<osm>\n  <node id='1'").status.code(), Status::Code::kDataLoss);
  XmlReadOptions small;
  small.max_tag_bytes = 100;
  const std::string long_tag = "<osm v='" + std::string(200, 'a') + "'/>";
  XmlPullReader reader(XmlInput::Text(long_tag), small);
  XmlTag t;
  const StatusOr<bool> r = reader.Next(&t);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("longer than 100 bytes"), std::string::npos) << r.status().message();
}

TEST(OsmXml, ElementErrorsNameLineAndColumn) {
  auto error = [](const std::string& text) {
    const Status st = ReadOsmXml(XmlInput::Text(text), {}, {});
    return st.ok() ? std::string("(no error)") : st.message();
  };
  EXPECT_NE(error("<map/>").find("the root element is <map>, expected <osm>"), std::string::npos);
  EXPECT_NE(error("<osm>\n <node id='x' lat='1' lon='2'/></osm>").find("line 2, column 2 (byte 7): <node> attribute id='x' is not a 64-bit integer"),
            std::string::npos);
  EXPECT_NE(error("<osm><node id='99999999999999999999' lat='1' lon='2'/></osm>").find("not a 64-bit integer"), std::string::npos);
  EXPECT_NE(error("<osm><node id='1' lat='1'/></osm>").find("<node> has no 'lon' attribute"), std::string::npos);
  EXPECT_NE(error("<osm><tag k='a' v='b'/></osm>").find("<tag> outside a node, way or relation"), std::string::npos);
  EXPECT_NE(error("<osm><node id='1' lat='1' lon='2'><nd ref='1'/></node></osm>").find("<nd> outside a way"), std::string::npos);
  EXPECT_NE(error("<osm><way id='1'><member ref='1'/></way></osm>").find("<member> outside a relation"), std::string::npos);
  EXPECT_NE(error("<osm><way id='1'><node id='2' lat='1' lon='2'/></way></osm>").find("<node> inside the element that starts at line 1, column 6"),
            std::string::npos);
  // The importer names a duplicate node where it appears the second time.
  const StatusOr<ParsedMap> dup = ParseMapDocument(
      "<osm>\n<node id='7' lat='1' lon='2'/>\n<node id='3' lat='1' lon='2'/>\n  <node id='7' lat='1' lon='2'/>\n</osm>",
      "d.osm", {});
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.status().message().find("d.osm: line 4, column 3: <node> duplicates node id 7 of line 2"),
            std::string::npos) << dup.status().message();
}

// A small OSM file with a Lanelet2 way, a tagged node, a relation, entities and multi-byte
// characters, cut at every byte: each cut is an error with the line and column (or, cut only
// in the white space after </osm>, the whole map), nothing is written, nothing crashes.
constexpr const char* kLanelet2 =
    "<?xml version='1.0' encoding='UTF-8'?>\n"
    "<osm version='0.6' generator='JOSM'>\n"
    "  <node id='1' lat='49.00345' lon='8.42427'/>\n"
    "  <node id='2' lat='49.00343' lon='8.42418'>\n"
    "    <tag k='highway' v='street_lamp'/>\n"
    "    <tag k='name' v='Kaiserstra\xC3\x9F\x65 &amp; &#x20AC;'/>\n"
    "  </node>\n"
    "  <node id='3' lat='49.00338' lon='8.42408' />\n"
    "  <!-- curb -->\n"
    "  <way id='10' visible='true'>\n"
    "    <nd ref='1' />\n    <nd ref='3' />\n"
    "    <tag k='type' v='curbstone' />\n"
    "  </way>\n"
    "  <relation id='20'>\n"
    "    <member type='way' ref='10' role='left' />\n"
    "    <tag k='type' v='lanelet' />\n"
    "  </relation>\n"
    "</osm>\n\n";

TEST(OsmXmlImport, CutAtEveryByteIsAnErrorThatSaysWhereAndWritesNothing) {
  const std::string text = kLanelet2;
  const size_t end_of_document = text.rfind('>') + 1;
  const ParsedMap whole = ParseMapDocument(text, "l.osm", {}).value();
  ASSERT_EQ(whole.format, ImportFormat::kLanelet2Xml);
  ASSERT_EQ(whole.landmarks.size(), 2u);
  const std::string dir = testing::MakeTempDir("xml_cut");
  std::string db;
  auto store = testing::MakeTempStore(&db);
  for (size_t n = 0; n < text.size(); ++n) {
    const std::string path = dir + "/cut.osm";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text.substr(0, n);
    ImportOptions options;
    options.format = ImportFormat::kOsmXml;  // An empty file is not detected as XML.
    options.read_chunk_bytes = n % 2 == 0 ? 1 << 20 : 3;
    const StatusOr<ImportReport> r = ImportMapFile(path, store.get(), options);
    if (n >= end_of_document) {
      ASSERT_TRUE(r.ok()) << n << ": " << r.status().ToString();
      EXPECT_EQ(r->added + r->unchanged, 2) << n;
      continue;
    }
    ASSERT_FALSE(r.ok()) << "a prefix of " << n << " bytes imported";
    const std::string& m = r.status().message();
    EXPECT_EQ(m.rfind(path + ": line ", 0), 0u) << n << ": " << m;
    EXPECT_NE(m.find(", column "), std::string::npos) << n << ": " << m;
    ASSERT_EQ(store->GetMapInfo().value().total_landmark_rows, 0) << "written at a cut of " << n << " bytes";
  }
}

TEST(OsmXmlImport, ReportsProgressOfBothPasses) {
  const std::string path = testing::MakeTempDir("xml_progress") + "/p.osm";
  std::ofstream(path, std::ios::binary) << kLanelet2;
  std::string db;
  auto store = testing::MakeTempStore(&db);
  ImportOptions options;
  options.read_chunk_bytes = 64;
  std::vector<ImportReadProgress> calls;
  options.read_progress = [&calls](const ImportReadProgress& p) { calls.push_back(p); };
  const ImportReport r = ImportMapFile(path, store.get(), options).value();
  EXPECT_EQ(r.added, 2);
  const int64_t size = static_cast<int64_t>(std::string_view(kLanelet2).size());
  int64_t pass1 = 0, pass2 = 0, done = 0;
  for (const ImportReadProgress& p : calls) {
    pass1 += p.pass == 1;
    pass2 += p.pass == 2;
    done += p.done;
    EXPECT_EQ(p.bytes_total, size);
  }
  EXPECT_GE(pass1, size / 64 - 1);
  EXPECT_GE(pass2, size / 64 - 1);
  EXPECT_EQ(done, 2);
  EXPECT_EQ(calls.back().bytes_read, size);
  EXPECT_EQ(calls.back().features_read, 5);  // 3 nodes, 1 way, 1 relation.
}

// The streamed import of the Lanelet2 example gives what the whole-document importer gave
// (commit 9c077da, before the streaming reader): per-class counts, the skipped list in its
// order, and every stored (source id, content hash), as digests of sqlite3's output.
TEST(OsmXmlImport, Lanelet2ExampleIsTheSameAsTheWholeDocumentImporter) {
  RL_REQUIRE_SHARED_DATA();
  const std::string path = testing::SharedDataDir() + "/lanelet2_mapping_example/mapping_example.osm";
  std::string db;
  auto store = testing::MakeTempStore(&db);
  ImportOptions options;
  options.read_chunk_bytes = 4093;  // Chunk ends fall anywhere in the tags.
  const ImportReport r = ImportMapFile(path, store.get(), options).value();
  EXPECT_EQ(r.format, ImportFormat::kLanelet2Xml);
  const int64_t expected[] = {21, 0, 0, 36, 11, 325, 4, 187};  // pole .. lane_marking
  for (LandmarkClass c : AllLandmarkClasses()) {
    EXPECT_EQ(r.per_class[static_cast<int>(c)], expected[static_cast<int>(c)]) << LandmarkClassName(c);
  }
  store.reset();
  const testing::ImportDigest d = testing::DigestImport(r, db);
  EXPECT_EQ(d.skipped, 1186u);
  EXPECT_EQ(d.skipped_fnv1a, 0xddf85b322bd6e46eull);
  EXPECT_EQ(d.rows, 584);
  EXPECT_EQ(d.rows_fnv1a, 0xe0e00b7d6ffa0fa9ull);
}

}  // namespace
}  // namespace rl::mapdb
