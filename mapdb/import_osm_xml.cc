// Lanelet2 OSM XML (../shared/data/lanelet2_mapping_example/) and plain OSM XML -> landmarks.

#include <set>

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

}  // namespace

StatusOr<ParsedMap> ParseOsmXmlMap(std::string_view text, const std::string& dataset,
                                   const ImportOptions& options) {
  StatusOr<OsmData> parsed = ParseOsmXml(text);
  if (!parsed.ok()) return parsed.status().WithContext(dataset);
  const OsmData& data = parsed.value();
  bool lanelet2 = false;
  for (const OsmRelation& r : data.relations) {
    const std::string* t = FindTag(r.tags, "type");
    if (t != nullptr && (*t == "lanelet" || *t == "regulatory_element")) lanelet2 = true;
  }
  for (const OsmWay& w : data.ways) {
    const std::string* t = FindTag(w.tags, "type");
    if (t != nullptr && IsLanelet2Type(*t)) lanelet2 = true;
  }
  ParsedMap out;
  out.format = lanelet2 ? ImportFormat::kLanelet2Xml : ImportFormat::kOsmXml;
  const std::string prefix = lanelet2 ? "lanelet2:" : "osm:";
  const double sigma_m = lanelet2 ? options.lanelet2_sigma_m : options.osm_sigma_m;
  auto skip = [&](const std::string& id, const std::string& reason) {
    out.skipped.push_back(SkippedFeature{id, reason});
  };
  auto add = [&](std::string id, LandmarkClass c, std::vector<LatLon> g, std::string props) {
    Landmark l;
    l.landmark_class = c;
    l.geometry_wgs84 = std::move(g);
    l.covariance_en_m2 = IsotropicCovariance(sigma_m);
    l.provenance.source_id = std::move(id);
    l.provenance.dataset = dataset;
    l.properties_json = std::move(props);
    out.landmarks.push_back(std::move(l));
  };
  // Tagged nodes: OSM point rules (Lanelet2 nodes carry geometry only).
  for (const OsmNode& n : data.nodes) {
    if (n.tags.empty()) continue;
    bool only_meta = true;
    for (const auto& [k, v] : n.tags) only_meta = only_meta && (k == "ele" || k == "local_x" || k == "local_y");
    if (only_meta) continue;
    const std::string id = prefix + "node/" + std::to_string(n.id);
    const OsmTagLookup tag = [&n](std::string_view k) { return FindTag(n.tags, k); };
    OsmRule rule;
    std::string reason;
    if (!ClassifyOsm(tag, OsmGeometryKind::kPoint, &rule, &reason)) {
      skip(id, reason);
      continue;
    }
    const LatLon p{n.lat_deg, n.lon_deg};
    const Status st = ValidateLatLon(p);
    if (!st.ok()) {
      skip(id, "line " + std::to_string(n.line) + ": " + st.message());
      continue;
    }
    add(id, rule.landmark_class, {p}, TagsJson(n.tags));
    ++out.rule_counts[rule.name];
  }
  for (const OsmWay& w : data.ways) {
    const std::string id = prefix + "way/" + std::to_string(w.id);
    std::vector<LatLon> line;
    std::string error;
    for (int64_t ref : w.node_refs) {
      auto it = data.node_index.find(ref);
      if (it == data.node_index.end()) {
        error = "line " + std::to_string(w.line) + ": references node " + std::to_string(ref) +
                " that is not in the file";
        break;
      }
      const OsmNode& n = data.nodes[it->second];
      const LatLon p{n.lat_deg, n.lon_deg};
      const Status st = ValidateLatLon(p);
      if (!st.ok()) {
        error = "line " + std::to_string(n.line) + ": node " + std::to_string(n.id) + ": " + st.message();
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
        skip(id, Lanelet2SkipReason(*type));
        continue;
      }
      if (!error.empty()) {
        skip(id, error);
        continue;
      }
      if (line.size() < 2) {
        skip(id, "type=" + *type + " way with fewer than 2 distinct nodes");
        continue;
      }
      const std::string rule = std::string("type=") + l2->type;
      if (l2->pole) {
        add(id, l2->landmark_class, {Tiling::Anchor(line)}, TagsJson(w.tags));
      } else {
        add(id, l2->landmark_class, std::move(line), TagsJson(w.tags));
      }
      ++out.rule_counts[rule];
      continue;
    }
    if (w.tags.empty()) {
      skip(id, "untagged way");
      continue;
    }
    // OSM tagging.
    const bool closed = w.node_refs.size() >= 4 && w.node_refs.front() == w.node_refs.back();
    const OsmTagLookup tag = [&w](std::string_view k) { return FindTag(w.tags, k); };
    OsmRule rule;
    std::string reason;
    const OsmGeometryKind kind = closed ? OsmGeometryKind::kArea : OsmGeometryKind::kLine;
    if (!ClassifyOsm(tag, kind, &rule, &reason)) {
      skip(id, type != nullptr ? "type=" + *type + ": no landmark class" : reason);
      continue;
    }
    if (!error.empty()) {
      skip(id, error);
      continue;
    }
    if (!rule.building) {
      if (line.size() < 2) {
        skip(id, "way with fewer than 2 distinct nodes");
        continue;
      }
      add(id, rule.landmark_class, std::move(line), TagsJson(w.tags));
      ++out.rule_counts[rule.name];
      continue;
    }
    BuildingOptions bo;
    bo.min_corner_turn_deg = options.min_corner_turn_deg;
    const std::vector<LatLon> ring = NormaliseRing(line);
    const BuildingParts parts = SplitBuildingRing(ring, {}, bo);
    if (ring.size() < 3) {
      skip(id, "building outline with fewer than 3 distinct vertices");
      continue;
    }
    json::Value props = json::Value::MakeObject();
    props["osm_id"] = json::Value("way/" + std::to_string(w.id));
    props["building"] = json::Value(*tag("building"));
    const std::string pj = json::Serialize(props);
    for (const auto& c : parts.corners) {
      add(id + "#corner" + std::to_string(c.vertex), LandmarkClass::kCorner, {c.position}, pj);
    }
    for (const auto& wall : parts.walls) {
      add(id + "#wall" + std::to_string(wall.first_vertex), LandmarkClass::kWall, wall.polyline, pj);
    }
    ++out.rule_counts["building"];
  }
  for (const OsmRelation& r : data.relations) {
    const std::string* t = FindTag(r.tags, "type");
    skip(prefix + "relation/" + std::to_string(r.id),
         "relation" + (t != nullptr ? " type=" + *t : std::string()) +
             ": lanelets, areas and regulatory elements are not landmarks");
  }
  return out;
}

}  // namespace rl::mapdb
