#include "mapdb/osm_rules.h"

#include <cmath>

namespace rl::mapdb {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMetresPerDegree = 111319.49079327357;  // WGS84 equator, per degree.

bool Is(const OsmTagLookup& tag, std::string_view key, std::string_view value) {
  const std::string* v = tag(key);
  return v != nullptr && *v == value;
}

// The tag that best says what an object is, for skip reasons.
std::string Describe(const OsmTagLookup& tag) {
  for (const char* key : {"highway", "natural", "barrier", "building", "amenity", "man_made",
                          "power", "landuse", "leisure", "shop", "route", "type", "railway",
                          "waterway", "place", "entrance", "kerb"}) {
    const std::string* v = tag(key);
    if (v != nullptr) return std::string(key) + "=" + *v;
  }
  return "no mapped tag";
}

const char* KindName(OsmGeometryKind k) {
  switch (k) {
    case OsmGeometryKind::kPoint: return "point";
    case OsmGeometryKind::kLine: return "line";
    case OsmGeometryKind::kArea: return "area";
  }
  return "?";
}

bool LineRule(const OsmTagLookup& tag, OsmRule* rule) {
  const std::string* barrier = tag("barrier");
  if (barrier != nullptr) {
    if (*barrier == "wall" || *barrier == "retaining_wall" || *barrier == "city_wall") {
      *rule = OsmRule{"barrier=" + *barrier, LandmarkClass::kWall, false};
      return true;
    }
    if (*barrier == "fence") {
      *rule = OsmRule{"barrier=fence", LandmarkClass::kFence, false};
      return true;
    }
    if (*barrier == "kerb") {
      *rule = OsmRule{"barrier=kerb", LandmarkClass::kCurb, false};
      return true;
    }
    if (*barrier == "guard_rail") {
      *rule = OsmRule{"barrier=guard_rail", LandmarkClass::kGuardrail, false};
      return true;
    }
  }
  if (tag("kerb") != nullptr) {
    *rule = OsmRule{"kerb", LandmarkClass::kCurb, false};
    return true;
  }
  return false;
}

}  // namespace

bool ClassifyOsm(const OsmTagLookup& tag, OsmGeometryKind kind, OsmRule* rule,
                 std::string* reason) {
  if (kind == OsmGeometryKind::kPoint) {
    for (const char* v : {"street_lamp", "traffic_signals", "stop", "give_way", "bus_stop"}) {
      if (Is(tag, "highway", v)) {
        *rule = OsmRule{std::string("highway=") + v, LandmarkClass::kPole, false};
        return true;
      }
    }
    if (Is(tag, "barrier", "bollard")) {
      *rule = OsmRule{"barrier=bollard", LandmarkClass::kPole, false};
      return true;
    }
    if (tag("traffic_sign") != nullptr) {
      *rule = OsmRule{"traffic_sign", LandmarkClass::kPole, false};
      return true;
    }
    if (Is(tag, "man_made", "mast") || Is(tag, "power", "pole") || Is(tag, "advertising", "column")) {
      *rule = OsmRule{Is(tag, "man_made", "mast")  ? "man_made=mast"
                      : Is(tag, "power", "pole")   ? "power=pole"
                                                   : "advertising=column",
                      LandmarkClass::kPole, false};
      return true;
    }
    if (Is(tag, "natural", "tree")) {
      *rule = OsmRule{"natural=tree", LandmarkClass::kTree, false};
      return true;
    }
    if (tag("kerb") != nullptr) {
      *reason = "kerb=" + *tag("kerb") + " on a node is a crossing point, not a curb line";
      return false;
    }
  } else {
    const std::string* building = tag("building");
    if (kind == OsmGeometryKind::kArea && building != nullptr && *building != "no") {
      *rule = OsmRule{"building", LandmarkClass::kWall, true};
      return true;
    }
    if (LineRule(tag, rule)) return true;
    if (Is(tag, "natural", "tree_row")) {
      *reason = "natural=tree_row: the trees' positions are not mapped";
      return false;
    }
  }
  *reason = "no landmark class for " + Describe(tag) + " (" + KindName(kind) + ")";
  return false;
}

double TurnDeg(const LatLon& a, const LatLon& v, const LatLon& b) {
  const double coslat = std::cos(v.lat_deg * kPi / 180.0);
  const double a1 = std::atan2(v.lat_deg - a.lat_deg, (v.lon_deg - a.lon_deg) * coslat);
  const double a2 = std::atan2(b.lat_deg - v.lat_deg, (b.lon_deg - v.lon_deg) * coslat);
  double turn = std::abs(a2 - a1);
  if (turn > kPi) turn = 2 * kPi - turn;
  return turn * 180.0 / kPi;
}

double ApproxDistanceM(const LatLon& a, const LatLon& b) {
  const double coslat = std::cos(0.5 * (a.lat_deg + b.lat_deg) * kPi / 180.0);
  const double dx = (b.lon_deg - a.lon_deg) * coslat * kMetresPerDegree;
  const double dy = (b.lat_deg - a.lat_deg) * kMetresPerDegree;
  return std::hypot(dx, dy);
}

std::vector<LatLon> NormaliseRing(const std::vector<LatLon>& ring) {
  std::vector<LatLon> out;
  for (const LatLon& p : ring) {
    if (!out.empty() && out.back().lat_deg == p.lat_deg && out.back().lon_deg == p.lon_deg) continue;
    out.push_back(p);
  }
  while (out.size() > 1 && out.front().lat_deg == out.back().lat_deg &&
         out.front().lon_deg == out.back().lon_deg) {
    out.pop_back();
  }
  return out;
}

BuildingParts SplitBuildingRing(const std::vector<LatLon>& v, const std::vector<bool>& clipped,
                                const BuildingOptions& options) {
  BuildingParts parts;
  const size_t n = v.size();
  if (n < 3) return parts;
  auto is_clipped = [&](size_t edge) { return edge < clipped.size() && clipped[edge % n]; };
  std::vector<bool> corner(n, false);
  for (size_t i = 0; i < n; ++i) {
    const double turn_deg = TurnDeg(v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
    const bool cut = is_clipped((i + n - 1) % n) || is_clipped(i);
    corner[i] = !cut && turn_deg >= options.min_corner_turn_deg;
    if (corner[i]) parts.corners.push_back(BuildingParts::Corner{i, v[i]});
  }
  // Walls: chains of edges between corners (or cut ends), never along a clipped edge.
  size_t start = 0;
  bool any_break = false;
  for (size_t i = 0; i < n; ++i) {
    if (corner[i] || is_clipped(i) || is_clipped((i + n - 1) % n)) {
      start = i;
      any_break = true;
      break;
    }
  }
  auto emit = [&](size_t first, std::vector<LatLon> line) {
    if (line.size() < 2) return;
    double length = 0.0;
    for (size_t k = 1; k < line.size(); ++k) length += ApproxDistanceM(line[k - 1], line[k]);
    if (length < options.min_wall_length_m) {
      ++parts.dropped_short_walls;
      return;
    }
    parts.walls.push_back(BuildingParts::Wall{first, std::move(line)});
  };
  if (!any_break) {  // A round outline: one closed wall.
    std::vector<LatLon> line(v.begin(), v.end());
    line.push_back(v[0]);
    emit(0, std::move(line));
    return parts;
  }
  std::vector<LatLon> line;
  size_t first = start;
  for (size_t k = 0; k < n; ++k) {
    const size_t i = (start + k) % n;  // Edge i: vertex i -> i + 1.
    if (is_clipped(i)) {
      emit(first, std::move(line));
      line.clear();
      first = (i + 1) % n;
      continue;
    }
    if (line.empty()) {
      first = i;
      line.push_back(v[i]);
    }
    line.push_back(v[(i + 1) % n]);
    if (corner[(i + 1) % n]) {
      emit(first, std::move(line));
      line.clear();
    }
  }
  emit(first, std::move(line));
  return parts;
}

}  // namespace rl::mapdb
