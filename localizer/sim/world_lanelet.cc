#include "localizer/sim/world_lanelet.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "common/geodesy.h"
#include "localizer/sim/rng.h"

namespace rl::sim {
namespace {

// A minimal OSM XML reader: elements node/way/relation with their nd, member and tag children.
struct OsmNode { int64_t id; double lat, lon; };
struct OsmWay { int64_t id; std::vector<int64_t> nodes; std::map<std::string, std::string> tags; };
struct OsmMember { std::string type, role; int64_t ref; };
struct OsmRelation { int64_t id; std::vector<OsmMember> members; std::map<std::string, std::string> tags; };
struct OsmData {
  std::map<int64_t, OsmNode> nodes;
  std::vector<OsmWay> ways;
  std::vector<OsmRelation> relations;
};

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  bool closing = false, self_closing = false;
  int line = 0;
};

// Reads the next element tag starting at *pos; false at the end.
StatusOr<bool> NextElement(std::string_view text, size_t* pos, int* line, Element* e) {
  while (true) {
    const size_t lt = text.find('<', *pos);
    if (lt == std::string_view::npos) return false;
    *line += static_cast<int>(std::count(text.begin() + *pos, text.begin() + lt, '\n'));
    const size_t gt = text.find('>', lt);
    if (gt == std::string_view::npos) return InvalidArgumentError("line " + std::to_string(*line) + ": unterminated tag");
    std::string_view tag = text.substr(lt + 1, gt - lt - 1);
    *line += static_cast<int>(std::count(tag.begin(), tag.end(), '\n'));
    *pos = gt + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    *e = Element();
    e->line = *line;
    if (tag[0] == '/') {
      e->closing = true;
      tag.remove_prefix(1);
    }
    if (!tag.empty() && tag.back() == '/') {
      e->self_closing = true;
      tag.remove_suffix(1);
    }
    size_t i = 0;
    while (i < tag.size() && !std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    e->name = std::string(tag.substr(0, i));
    while (i < tag.size()) {
      while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
      const size_t eq = tag.find('=', i);
      if (eq == std::string_view::npos) break;
      std::string key(tag.substr(i, eq - i));
      while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
      size_t q = eq + 1;
      while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
      if (q >= tag.size() || (tag[q] != '\'' && tag[q] != '"')) {
        return InvalidArgumentError("line " + std::to_string(e->line) + ": attribute '" + key + "' without a quoted value");
      }
      const size_t end = tag.find(tag[q], q + 1);
      if (end == std::string_view::npos) return InvalidArgumentError("line " + std::to_string(e->line) + ": unterminated attribute");
      e->attrs[key] = std::string(tag.substr(q + 1, end - q - 1));
      i = end + 1;
    }
    return true;
  }
}

StatusOr<double> NumberAttr(const Element& e, const char* key) {
  auto it = e.attrs.find(key);
  if (it == e.attrs.end()) return InvalidArgumentError("line " + std::to_string(e.line) + ": <" + e.name + "> without '" + key + "'");
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v)) {
    return InvalidArgumentError("line " + std::to_string(e.line) + ": '" + key + "' is not a number: '" + it->second + "'");
  }
  return v;
}

StatusOr<OsmData> ParseOsm(std::string_view text) {
  OsmData d;
  size_t pos = 0;
  int line = 1;
  Element e;
  enum { kNone, kWay, kRelation } open = kNone;
  bool saw_osm = false;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool more, NextElement(text, &pos, &line, &e));
    if (!more) break;
    if (e.closing) {
      if (e.name == "way" || e.name == "relation") open = kNone;
      continue;
    }
    if (e.name == "osm") saw_osm = true;
    if (e.name == "node") {
      RL_ASSIGN_OR_RETURN(const double id, NumberAttr(e, "id"));
      RL_ASSIGN_OR_RETURN(const double lat, NumberAttr(e, "lat"));
      RL_ASSIGN_OR_RETURN(const double lon, NumberAttr(e, "lon"));
      if (Status s = ValidateLatLon({lat, lon}); !s.ok()) return s.WithContext("line " + std::to_string(e.line));
      d.nodes[static_cast<int64_t>(id)] = {static_cast<int64_t>(id), lat, lon};
    } else if (e.name == "way") {
      RL_ASSIGN_OR_RETURN(const double id, NumberAttr(e, "id"));
      d.ways.push_back({static_cast<int64_t>(id), {}, {}});
      open = e.self_closing ? kNone : kWay;
    } else if (e.name == "relation") {
      RL_ASSIGN_OR_RETURN(const double id, NumberAttr(e, "id"));
      d.relations.push_back({static_cast<int64_t>(id), {}, {}});
      open = e.self_closing ? kNone : kRelation;
    } else if (e.name == "nd" && open == kWay) {
      RL_ASSIGN_OR_RETURN(const double ref, NumberAttr(e, "ref"));
      d.ways.back().nodes.push_back(static_cast<int64_t>(ref));
    } else if (e.name == "member" && open == kRelation) {
      RL_ASSIGN_OR_RETURN(const double ref, NumberAttr(e, "ref"));
      d.relations.back().members.push_back({e.attrs["type"], e.attrs["role"], static_cast<int64_t>(ref)});
    } else if (e.name == "tag") {
      if (open == kWay) d.ways.back().tags[e.attrs["k"]] = e.attrs["v"];
      if (open == kRelation) d.relations.back().tags[e.attrs["k"]] = e.attrs["v"];
    }
  }
  if (!saw_osm) return InvalidArgumentError("not an OSM XML file (no <osm> element)");
  return d;
}

std::string TagOf(const std::map<std::string, std::string>& tags, const char* k) {
  auto it = tags.find(k);
  return it == tags.end() ? std::string() : it->second;
}

bool UsedWayType(const std::string& type) {
  static const std::set<std::string> kTypes = {"curbstone", "road_border", "line_thin", "line_thick", "wall",
                                               "fence", "guard_rail", "traffic_sign", "traffic_light"};
  return kTypes.count(type) > 0;
}

bool IsDrivableLanelet(const OsmRelation& r) {
  const std::string sub = TagOf(r.tags, "subtype");
  return TagOf(r.tags, "type") == "lanelet" && (sub.empty() || sub == "road" || sub == "highway");
}

std::vector<Eigen::Vector2d> Resample(const std::vector<Eigen::Vector2d>& p, int n) {
  std::vector<double> s(p.size(), 0.0);
  for (size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  std::vector<Eigen::Vector2d> out;
  size_t j = 0;
  for (int k = 0; k < n; ++k) {
    const double target = s.back() * k / (n - 1);
    while (j + 2 < p.size() && s[j + 1] < target) ++j;
    const double len = s[j + 1] - s[j];
    const double f = len > 1e-9 ? std::clamp((target - s[j]) / len, 0.0, 1.0) : 0.0;
    out.push_back(p[j] + f * (p[j + 1] - p[j]));
  }
  return out;
}

}  // namespace

StatusOr<World> BuildLaneletWorld(std::string_view osm_xml, const LaneletWorldOptions& options) {
  RL_ASSIGN_OR_RETURN(const OsmData d, ParseOsm(osm_xml));
  if (d.nodes.empty()) return InvalidArgumentError("OSM file has no nodes");
  double lat_lo = 1e9, lat_hi = -1e9, lon_lo = 1e9, lon_hi = -1e9;
  for (const auto& [id, n] : d.nodes) {
    lat_lo = std::min(lat_lo, n.lat);
    lat_hi = std::max(lat_hi, n.lat);
    lon_lo = std::min(lon_lo, n.lon);
    lon_hi = std::max(lon_hi, n.lon);
  }
  World world;
  world.name = "karlsruhe";
  world.origin = {0.5 * (lat_lo + lat_hi), 0.5 * (lon_lo + lon_hi)};
  // The example map's lanelet graph is small and has many dead ends at its edges; the route
  // walks the undirected graph of lane centrelines (shared end points) instead, so the drive
  // can be long. The ego may drive a one-way lane against its direction.
  world.directed_roads = false;
  RL_ASSIGN_OR_RETURN(auto proj, Projection::LocalTransverseMercator(world.origin));
  std::map<int64_t, std::vector<Eigen::Vector2d>> way_points;
  for (const auto& w : d.ways) {
    std::vector<Eigen::Vector2d> pts;
    for (int64_t ref : w.nodes) {
      auto it = d.nodes.find(ref);
      if (it == d.nodes.end()) {
        return InvalidArgumentError("way " + std::to_string(w.id) + " references missing node " + std::to_string(ref));
      }
      RL_ASSIGN_OR_RETURN(Eigen::Vector2d p, proj->Forward({it->second.lat, it->second.lon}));
      pts.push_back(p);
    }
    way_points[w.id] = pts;
  }
  Rng rng(options.seed, 0x6b61726cull);
  for (const auto& w : d.ways) {
    const std::string type = TagOf(w.tags, "type");
    const auto& pts = way_points[w.id];
    if (!UsedWayType(type) || pts.empty()) continue;
    const std::string id = "way/" + std::to_string(w.id);
    if (type == "traffic_sign" || type == "traffic_light") {
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& p : pts) c += p;
      world.points.push_back({id, LandmarkClass::kPole, c / static_cast<double>(pts.size()), 0.08});
      continue;
    }
    if (pts.size() < 2) continue;
    LandmarkClass cls = LandmarkClass::kCurb;
    bool occludes = false;
    if (type == "line_thin" || type == "line_thick") cls = LandmarkClass::kLaneMarking;
    if (type == "wall") { cls = LandmarkClass::kWall; occludes = true; }
    if (type == "fence") cls = LandmarkClass::kFence;
    if (type == "guard_rail") cls = LandmarkClass::kGuardrail;
    world.lines.push_back({id, cls, pts, occludes});
    // Radar-visible extras: guard-rail posts every 2 m, kerb stones and vegetation along curbs.
    const double step = cls == LandmarkClass::kGuardrail ? 2.0 : (cls == LandmarkClass::kCurb ? options.scatterer_spacing_m : 0.0);
    if (step > 0.0) {
      double carry = 0.0;
      for (size_t i = 1; i < pts.size(); ++i) {
        const Eigen::Vector2d dd = pts[i] - pts[i - 1];
        const double len = dd.norm();
        for (double s = carry; s < len; s += step) {
          world.scatterers.push_back({pts[i - 1] + s / len * dd, cls == LandmarkClass::kGuardrail ? 1.0 : rng.Uniform(0.2, 0.8)});
        }
        carry = std::fmod(carry + step - std::fmod(len, step), step);
      }
    }
  }
  // Lanelet centrelines in driving direction.
  for (const auto& r : d.relations) {
    if (!IsDrivableLanelet(r)) continue;
    int64_t left = -1, right = -1;
    for (const auto& m : r.members) {
      if (m.type == "way" && m.role == "left") left = m.ref;
      if (m.type == "way" && m.role == "right") right = m.ref;
    }
    if (!way_points.count(left) || !way_points.count(right)) continue;
    std::vector<Eigen::Vector2d> lp = way_points[left], rp = way_points[right];
    if (lp.size() < 2 || rp.size() < 2) continue;
    if ((lp.front() - rp.front()).norm() + (lp.back() - rp.back()).norm() >
        (lp.front() - rp.back()).norm() + (lp.back() - rp.front()).norm()) {
      std::reverse(rp.begin(), rp.end());
    }
    double bound_len = 0.0;
    for (size_t k = 1; k < lp.size(); ++k) bound_len += (lp[k] - lp[k - 1]).norm();
    const int n = std::clamp(static_cast<int>(bound_len), 5, 400);  // About 1 m spacing.
    const auto ls = Resample(lp, n), rs = Resample(rp, n);
    std::vector<Eigen::Vector2d> centre(n);
    double width = 0.0;
    for (int k = 0; k < n; ++k) {
      centre[k] = 0.5 * (ls[k] + rs[k]);
      width += (ls[k] - rs[k]).norm() / n;
    }
    // The left bound must lie to the left of the direction of travel.
    const Eigen::Vector2d dir = centre[n / 2 + 1] - centre[n / 2 - 1];
    const Eigen::Vector2d to_left = ls[n / 2] - rs[n / 2];
    if (dir.x() * to_left.y() - dir.y() * to_left.x() < 0.0) std::reverse(centre.begin(), centre.end());
    Road road{"relation/" + std::to_string(r.id), "lanelet", centre, width, 8.3, false, false};
    world.roads.push_back(road);
  }
  if (world.roads.empty()) return InvalidArgumentError("OSM file has no drivable lanelet (relation type=lanelet, subtype road)");
  return world;
}

StatusOr<std::string> MakeLaneletExcerpt(std::string_view osm_xml, const std::string& source) {
  RL_ASSIGN_OR_RETURN(const OsmData d, ParseOsm(osm_xml));
  std::set<int64_t> ways_used, nodes_used;
  std::vector<const OsmRelation*> lanelets;
  for (const auto& r : d.relations) {
    if (!IsDrivableLanelet(r)) continue;
    lanelets.push_back(&r);
    for (const auto& m : r.members) {
      if (m.type == "way" && (m.role == "left" || m.role == "right")) ways_used.insert(m.ref);
    }
  }
  for (const auto& w : d.ways) {
    if (UsedWayType(TagOf(w.tags, "type"))) ways_used.insert(w.id);
  }
  for (const auto& w : d.ways) {
    if (ways_used.count(w.id)) nodes_used.insert(w.nodes.begin(), w.nodes.end());
  }
  auto esc = [](const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '\'') o += "&apos;";
      else if (c == '&') o += "&amp;";
      else if (c == '<') o += "&lt;";
      else o += c;
    }
    return o;
  };
  std::string out = "<?xml version='1.0' encoding='UTF-8'?>\n";
  out += "<!-- Excerpt of " + esc(source) + " made by `drivesim make-world --lanelet`: the nodes, ways and lanelets the\n"
         "     simulator uses, tags type/subtype/one_way only. Lanelet2 (c) 2018 FZI Forschungszentrum Informatik, BSD 3-clause. -->\n";
  out += "<osm version='0.6' generator='drivesim make-world'>\n";
  char buf[160];
  for (const auto& [id, n] : d.nodes) {
    if (!nodes_used.count(id)) continue;
    std::snprintf(buf, sizeof(buf), "  <node id='%lld' lat='%.9f' lon='%.9f' />\n", static_cast<long long>(id), n.lat, n.lon);
    out += buf;
  }
  for (const auto& w : d.ways) {
    if (!ways_used.count(w.id)) continue;
    out += "  <way id='" + std::to_string(w.id) + "'>\n";
    for (int64_t ref : w.nodes) out += "    <nd ref='" + std::to_string(ref) + "' />\n";
    for (const char* k : {"type", "subtype"}) {
      const std::string v = TagOf(w.tags, k);
      if (!v.empty()) out += std::string("    <tag k='") + k + "' v='" + esc(v) + "' />\n";
    }
    out += "  </way>\n";
  }
  for (const OsmRelation* r : lanelets) {
    out += "  <relation id='" + std::to_string(r->id) + "'>\n";
    for (const auto& m : r->members) {
      if (m.type == "way" && (m.role == "left" || m.role == "right")) {
        out += "    <member type='way' ref='" + std::to_string(m.ref) + "' role='" + m.role + "' />\n";
      }
    }
    for (const char* k : {"type", "subtype", "one_way"}) {
      const std::string v = TagOf(r->tags, k);
      if (!v.empty()) out += std::string("    <tag k='") + k + "' v='" + esc(v) + "' />\n";
    }
    out += "  </relation>\n";
  }
  out += "</osm>\n";
  return out;
}

}  // namespace rl::sim
