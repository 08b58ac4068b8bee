#pragma once

// A small OSM XML 0.6 reader (nodes, ways, relations and their tags), written for map import:
// no XML library is available here. It handles the XML that OSM tools write: a prolog,
// comments, single- or double-quoted attributes, the five named entities and numeric character
// references, self-closing and paired elements. Errors name the line.

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/status.h"

namespace rl::mapdb {

using OsmTags = std::vector<std::pair<std::string, std::string>>;

// The value of a tag, or nullptr.
const std::string* FindTag(const OsmTags& tags, std::string_view key);

struct OsmNode {
  int64_t id = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  OsmTags tags;
  int line = 0;                 // Where it starts in the file.
};

struct OsmWay {
  int64_t id = 0;
  std::vector<int64_t> node_refs;
  OsmTags tags;
  int line = 0;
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
  int line = 0;
};

struct OsmData {
  std::vector<OsmNode> nodes;
  std::unordered_map<int64_t, size_t> node_index;  // id -> position in nodes.
  std::vector<OsmWay> ways;
  std::vector<OsmRelation> relations;
};

// Parses an OSM XML document. Malformed XML (unterminated tags or strings, mismatched end tags,
// a missing <osm> root) and nodes without a numeric id/lat/lon are errors naming the line;
// coordinates are read as written (range checks are the importer's job, per feature).
StatusOr<OsmData> ParseOsmXml(std::string_view text);

}  // namespace rl::mapdb
