// Lanelet2 OSM XML (../shared/data/lanelet2_mapping_example/) and plain OSM XML -> landmarks.

#include <algorithm>
#include <utility>

#include "common/json.h"
#include "mapdb/import.h"
#include "mapdb/osm_rules.h"
#include "mapdb/osm_xml.h"
#include "mapdb/tiling.h"

namespace rl::mapdb {
namespace {

// Lanelet2 line-string types (lanelet2_core/doc/LinestringTagging.md) that are landmarks.
struct Lanelet2Rule {
  const char* type;
  LandmarkClass landmark_class;
  bool pole;  // The line is a sign/light face: the landmark is one pole at its middle.
};
constexpr Lanelet2Rule kLanelet2Rules[] = {
    {"curbstone", LandmarkClass::kCurb, false},
    {"line_thin", LandmarkClass::kLaneMarking, false},
    {"line_thick", LandmarkClass::kLaneMarking, false},
    {"wall", LandmarkClass::kWall, false},
    {"fence", LandmarkClass::kFence, false},
    {"guard_rail", LandmarkClass::kGuardrail, false},
    {"traffic_sign", LandmarkClass::kPole, true},
    {"traffic_light", LandmarkClass::kPole, true},
};

// Lanelet2 types that are not (our) landmarks, with the reason.
const char* Lanelet2SkipReason(const std::string& type) {
  if (type == "virtual") return "type=virtual: not a physical object";
  if (type == "road_border") return "type=road_border: a road edge of unknown physical kind";
  if (type == "stop_line" || type == "pedestrian_marking" || type == "zebra_marking" ||
      type == "bike_marking" || type == "arrow" || type == "symbol") {
    return "a road marking that is not a lane line (no landmark class)";
  }
  return nullptr;
}

bool IsLanelet2Type(const std::string& type) {
  for (const Lanelet2Rule& r : kLanelet2Rules) {
    if (type == r.type) return true;
  }
  return Lanelet2SkipReason(type) != nullptr;
}

std::string TagsJson(const OsmTags& tags) {
  json::Value o = json::Value::MakeObject();
  for (const auto& [k, v] : tags) o[k] = json::Value(v);
  return json::Serialize(o);
}


// Pass 1's node positions, for the ways of pass 2 (32 bytes a node): what the import must keep
// of the file besides the landmarks.
struct NodePosition {
  int64_t id = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  uint32_t line = 0;
  uint32_t column = 0;
};

class NodePositions {
 public:
  void Add(const OsmNode& n) {
    if (!nodes_.empty() && n.id <= nodes_.back().id) sorted_ = false;
    nodes_.push_back(NodePosition{n.id, n.lat_deg, n.lon_deg, Narrow(n.line), Narrow(n.column)});
  }

  // Sorts by id (OSM files are sorted already) and rejects a node id that appears twice,
  // naming its second appearance in the file.
  Status Finish() {
    if (!sorted_) {
      std::stable_sort(nodes_.begin(), nodes_.end(),
                       [](const NodePosition& a, const NodePosition& b) { return a.id < b.id; });
    }
    const NodePosition* first = nullptr;
    const NodePosition* second = nullptr;
    for (size_t i = 1; i < nodes_.size(); ++i) {
      if (nodes_[i].id != nodes_[i - 1].id) continue;
      if (second == nullptr || nodes_[i].line < second->line) {
        first = &nodes_[i - 1];
        second = &nodes_[i];
      }
    }
    if (second != nullptr) {
      return InvalidArgumentError("line " + std::to_string(second->line) + ", column " +
                                  std::to_string(second->column) + ": <node> duplicates node id " +
                                  std::to_string(second->id) + " of line " +
                                  std::to_string(first->line));
    }
    nodes_.shrink_to_fit();
    return Status::Ok();
  }

  const NodePosition* Find(int64_t id) const {
    auto it = std::lower_bound(nodes_.begin(), nodes_.end(), id,
                               [](const NodePosition& n, int64_t x) { return n.id < x; });
    return it != nodes_.end() && it->id == id ? &*it : nullptr;
  }

 private:
  static uint32_t Narrow(int64_t v) { return static_cast<uint32_t>(std::min<int64_t>(v, UINT32_MAX)); }
  std::vector<NodePosition> nodes_;
  bool sorted_ = true;
};

// Pass 2: OSM elements into landmarks and skips, kept per kind (nodes, ways, relations) so that
// the result lists them in that order whatever the order in the file.
class OsmXmlMapper {
 public:
  OsmXmlMapper(bool lanelet2, const NodePositions& nodes, const std::string& dataset,
               const ImportOptions& options)
      : nodes_(nodes),
        dataset_(dataset),
        options_(options),
        prefix_(lanelet2 ? "lanelet2:" : "osm:"),
        sigma_m_(lanelet2 ? options.lanelet2_sigma_m : options.osm_sigma_m) {
    from_nodes_.format = lanelet2 ? ImportFormat::kLanelet2Xml : ImportFormat::kOsmXml;
  }

  // Tagged nodes: OSM point rules (Lanelet2 nodes carry geometry only).
  void Node(const OsmNode& n) {
    ParsedMap& out = from_nodes_;
    if (n.tags.empty()) return;
    bool only_meta = true;
    for (const auto& [k, v] : n.tags) only_meta = only_meta && (k == "ele" || k == "local_x" || k == "local_y");
    if (only_meta) return;
    const std::string id = prefix_ + "node/" + std::to_string(n.id);
    const OsmTagLookup tag = [&n](std::string_view k) { return FindTag(n.tags, k); };
    OsmRule rule;
    std::string reason;
    if (!ClassifyOsm(tag, OsmGeometryKind::kPoint, &rule, &reason)) {
      Skip(&out, id, reason);
      return;
    }
    const LatLon p{n.lat_deg, n.lon_deg};
    const Status st = ValidateLatLon(p);
    if (!st.ok()) {
      Skip(&out, id, "line " + std::to_string(n.line) + ": " + st.message());
      return;
    }
    Add(&out, id, rule.landmark_class, {p}, TagsJson(n.tags));
    ++out.rule_counts[rule.name];
  }

  void Way(const OsmWay& w) {
    ParsedMap& out = from_ways_;
    const std::string id = prefix_ + "way/" + std::to_string(w.id);
    std::vector<LatLon> line;
    std::string error;
    for (int64_t ref : w.node_refs) {
      const NodePosition* n = nodes_.Find(ref);
      if (n == nullptr) {
        error = "line " + std::to_string(w.line) + ": references node " + std::to_string(ref) +
                " that is not in the file";
        break;
      }
      const LatLon p{n->lat_deg, n->lon_deg};
      const Status st = ValidateLatLon(p);
      if (!st.ok()) {
        error = "line " + std::to_string(n->line) + ": node " + std::to_string(n->id) + ": " + st.message();
        break;
      }
      if (!line.empty() && line.back().lat_deg == p.lat_deg && line.back().lon_deg == p.lon_deg) continue;
      line.push_back(p);
    }
    const std::string* type = FindTag(w.tags, "type");
    const Lanelet2Rule* l2 = nullptr;
    if (type != nullptr) {
      for (const Lanelet2Rule& r : kLanelet2Rules) {
        if (*type == r.type) l2 = &r;
      }
    }
    if (l2 != nullptr || (type != nullptr && Lanelet2SkipReason(*type) != nullptr)) {
      if (l2 == nullptr) {
        Skip(&out, id, Lanelet2SkipReason(*type));
        return;
      }
      if (!error.empty()) {
        Skip(&out, id, error);
        return;
      }
      if (line.size() < 2) {
        Skip(&out, id, "type=" + *type + " way with fewer than 2 distinct nodes");
        return;
      }
      const std::string rule = std::string("type=") + l2->type;
      if (l2->pole) {
        Add(&out, id, l2->landmark_class, {Tiling::Anchor(line)}, TagsJson(w.tags));
      } else {
        Add(&out, id, l2->landmark_class, std::move(line), TagsJson(w.tags));
      }
      ++out.rule_counts[rule];
      return;
    }
    if (w.tags.empty()) {
      Skip(&out, id, "untagged way");
      return;
    }
    // OSM tagging.
    const bool closed = w.node_refs.size() >= 4 && w.node_refs.front() == w.node_refs.back();
    const OsmTagLookup tag = [&w](std::string_view k) { return FindTag(w.tags, k); };
    OsmRule rule;
    std::string reason;
    const OsmGeometryKind kind = closed ? OsmGeometryKind::kArea : OsmGeometryKind::kLine;
    if (!ClassifyOsm(tag, kind, &rule, &reason)) {
      Skip(&out, id, type != nullptr ? "type=" + *type + ": no landmark class" : reason);
      return;
    }
    if (!error.empty()) {
      Skip(&out, id, error);
      return;
    }
    if (!rule.building) {
      if (line.size() < 2) {
        Skip(&out, id, "way with fewer than 2 distinct nodes");
        return;
      }
      Add(&out, id, rule.landmark_class, std::move(line), TagsJson(w.tags));
      ++out.rule_counts[rule.name];
      return;
    }
    BuildingOptions bo;
    bo.min_corner_turn_deg = options_.min_corner_turn_deg;
    const std::vector<LatLon> ring = NormaliseRing(line);
    const BuildingParts parts = SplitBuildingRing(ring, {}, bo);
    if (ring.size() < 3) {
      Skip(&out, id, "building outline with fewer than 3 distinct vertices");
      return;
    }
    json::Value props = json::Value::MakeObject();
    props["osm_id"] = json::Value("way/" + std::to_string(w.id));
    props["building"] = json::Value(*tag("building"));
    const std::string pj = json::Serialize(props);
    for (const auto& c : parts.corners) {
      Add(&out, id + "#corner" + std::to_string(c.vertex), LandmarkClass::kCorner, {c.position}, pj);
    }
    for (const auto& wall : parts.walls) {
      Add(&out, id + "#wall" + std::to_string(wall.first_vertex), LandmarkClass::kWall, wall.polyline, pj);
    }
    ++out.rule_counts["building"];
  }

  void Relation(const OsmRelation& r) {
    ParsedMap& out = from_relations_;
    const std::string* t = FindTag(r.tags, "type");
    Skip(&out, prefix_ + "relation/" + std::to_string(r.id),
         "relation" + (t != nullptr ? " type=" + *t : std::string()) +
             ": lanelets, areas and regulatory elements are not landmarks");
  }

  ParsedMap Result() && {
    ParsedMap out = std::move(from_nodes_);
    for (ParsedMap* part : {&from_ways_, &from_relations_}) {
      out.landmarks.reserve(out.landmarks.size() + part->landmarks.size());
      for (Landmark& l : part->landmarks) out.landmarks.push_back(std::move(l));
      for (SkippedFeature& s : part->skipped) out.skipped.push_back(std::move(s));
      for (const auto& [rule, n] : part->rule_counts) out.rule_counts[rule] += n;
      *part = ParsedMap();
    }
    return out;
  }

 private:
  static void Skip(ParsedMap* out, const std::string& id, const std::string& reason) {
    out->skipped.push_back(SkippedFeature{id, reason});
  }
  void Add(ParsedMap* out, std::string id, LandmarkClass c, std::vector<LatLon> g, std::string props) const {
    Landmark l;
    l.landmark_class = c;
    l.geometry_wgs84 = std::move(g);
    l.covariance_en_m2 = IsotropicCovariance(sigma_m_);
    l.provenance.source_id = std::move(id);
    l.provenance.dataset = dataset_;
    l.properties_json = std::move(props);
    out->landmarks.push_back(std::move(l));
  }

  const NodePositions& nodes_;
  const std::string& dataset_;
  const ImportOptions& options_;
  const std::string prefix_;
  const double sigma_m_;
  ParsedMap from_nodes_, from_ways_, from_relations_;
};

ImportReadProgress ReadProgress(int pass, const OsmXmlReadProgress& p) {
  return ImportReadProgress{pass, p.bytes_read, p.bytes_total, p.elements_read, p.done};
}

}  // namespace

// Two passes over the file, as for OSM GeoJSON: whether it is Lanelet2 (which sets the id
// prefix and sigma of every landmark) shows only in its ways and relations, which come after
// the nodes; and a way needs the positions of its nodes. Pass 1 checks the whole document and
// keeps the node positions (the file is checked before anything is made of it); pass 2 makes
// the landmarks, one element at a time.
StatusOr<ParsedMap> ParseOsmXmlMap(const XmlInput& input, const std::string& dataset,
                                   const ImportOptions& options) {
  XmlReadOptions read;
  read.chunk_bytes = options.read_chunk_bytes;
  NodePositions nodes;
  bool lanelet2 = false;
  OsmXmlHandler pass1;
  pass1.node = [&nodes](const OsmNode& n) {
    nodes.Add(n);
    return Status::Ok();
  };
  pass1.way = [&lanelet2](const OsmWay& w) {
    const std::string* t = FindTag(w.tags, "type");
    if (t != nullptr && IsLanelet2Type(*t)) lanelet2 = true;
    return Status::Ok();
  };
  pass1.relation = [&lanelet2](const OsmRelation& r) {
    const std::string* t = FindTag(r.tags, "type");
    if (t != nullptr && (*t == "lanelet" || *t == "regulatory_element")) lanelet2 = true;
    return Status::Ok();
  };
  if (options.read_progress) {
    pass1.progress = [&options](const OsmXmlReadProgress& p) { options.read_progress(ReadProgress(1, p)); };
  }
  Status st = ReadOsmXml(input, read, pass1);
  if (st.ok()) st = nodes.Finish();
  if (!st.ok()) return st.WithContext(dataset);

  OsmXmlMapper mapper(lanelet2, nodes, dataset, options);
  OsmXmlHandler pass2;
  pass2.node = [&mapper](const OsmNode& n) {
    mapper.Node(n);
    return Status::Ok();
  };
  pass2.way = [&mapper](const OsmWay& w) {
    mapper.Way(w);
    return Status::Ok();
  };
  pass2.relation = [&mapper](const OsmRelation& r) {
    mapper.Relation(r);
    return Status::Ok();
  };
  if (options.read_progress) {
    pass2.progress = [&options](const OsmXmlReadProgress& p) { options.read_progress(ReadProgress(2, p)); };
  }
  st = ReadOsmXml(input, read, pass2);
  if (!st.ok()) return st.WithContext(dataset);
  return std::move(mapper).Result();
}

StatusOr<ParsedMap> ParseOsmXmlMap(std::string_view text, const std::string& dataset,
                                   const ImportOptions& options) {
  return ParseOsmXmlMap(XmlInput::Text(text), dataset, options);
}

}  // namespace rl::mapdb
