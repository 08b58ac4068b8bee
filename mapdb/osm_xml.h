#pragma once

// OSM XML 0.6 (nodes, ways, relations and their tags), streamed for map import: the elements
// come one at a time, in file order, from mapdb/xml_stream.h's pull reader, so the reader holds
// one element and one chunk of the file. Errors name the line and column.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/status.h"
#include "mapdb/xml_stream.h"

namespace rl::mapdb {

using OsmTags = std::vector<std::pair<std::string, std::string>>;

// The value of a tag, or nullptr.
const std::string* FindTag(const OsmTags& tags, std::string_view key);

struct OsmNode {
  int64_t id = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  OsmTags tags;
  int64_t line = 0;             // Where it starts in the file.
  int64_t column = 0;
};

struct OsmWay {
  int64_t id = 0;
  std::vector<int64_t> node_refs;
  OsmTags tags;
  int64_t line = 0;
};

struct OsmRelationMember {
  std::string type;             // "node", "way", "relation".
  int64_t ref = 0;
  std::string role;
};

struct OsmRelation {
  int64_t id = 0;
  std::vector<OsmRelationMember> members;
  OsmTags tags;
  int64_t line = 0;
};

struct OsmXmlReadProgress {
  int64_t bytes_read = 0;
  int64_t bytes_total = 0;      // The file (or text) size.
  int64_t elements_read = 0;    // Nodes, ways and relations.
  bool done = false;            // The last call: the document was read without error.
};

// Called once per complete element (at its end tag), in file order. An error stops the read
// and comes back from ReadOsmXml. A callback may be empty.
struct OsmXmlHandler {
  std::function<Status(const OsmNode&)> node;
  std::function<Status(const OsmWay&)> way;
  std::function<Status(const OsmRelation&)> relation;
  // After every `XmlReadOptions::chunk_bytes` read and once at the end (callers throttle).
  std::function<void(const OsmXmlReadProgress&)> progress;
};

// Reads an OSM XML document. Malformed XML (mapdb/xml_stream.h), a root that is not <osm>,
// nodes without a numeric id/lat/lon, ways and relations without a numeric id, <tag> without k
// and v or outside a node, way or relation, <nd> outside a way and <member> outside a relation
// are errors naming the line and column. Coordinates are read as written (range checks are the
// importer's job, per feature). Callbacks may have run for the elements before an error.
Status ReadOsmXml(const XmlInput& input, const XmlReadOptions& options, const OsmXmlHandler& handler);

}  // namespace rl::mapdb
