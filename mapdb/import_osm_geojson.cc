// OSM GeoJSON (osmtogeojson output, as in ../shared/data/osm_hamburg/) -> landmarks.

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "mapdb/import_osm_geojson.h"

#include "common/json.h"
#include "mapdb/osm_rules.h"

namespace rl::mapdb {
namespace {

// The convex hull of every position in the document. An extract clipped to a convex polygon
// (ogr2ogr -clipsrc) has that polygon as its hull, and the cut edges of clipped features lie on it.
class Hull {
 public:
  void Add(double lon, double lat) {
    points_.emplace_back(lon, lat);
    // The hull of all points is the hull of (the hull so far + the points since), so the
    // points are folded into the hull now and then: memory stays bounded on a large file.
    if (points_.size() >= kFoldEveryPoints + hull_.size()) Build();
  }
  void Build() {  // Andrew's monotone chain.
    points_.insert(points_.end(), hull_.begin(), hull_.end());
    std::sort(points_.begin(), points_.end());
    points_.erase(std::unique(points_.begin(), points_.end()), points_.end());
    if (points_.size() < 3) {  // No hull: kept for the next fold, no boundary.
      hull_ = std::move(points_);
      points_.clear();
      too_few_points_ = true;
      return;
    }
    too_few_points_ = false;
    auto cross = [](const P& o, const P& a, const P& b) {
      return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
    };
    std::vector<P> h(2 * points_.size());
    size_t k = 0;
    for (size_t i = 0; i < points_.size(); ++i) {
      while (k >= 2 && cross(h[k - 2], h[k - 1], points_[i]) <= 0) --k;
      h[k++] = points_[i];
    }
    for (size_t i = points_.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross(h[k - 2], h[k - 1], points_[i - 1]) <= 0) --k;
      h[k++] = points_[i - 1];
    }
    h.resize(k - 1);
    hull_ = std::move(h);
    points_.clear();
  }
  // Both ends within tolerance of one hull edge.
  bool OnBoundary(const LatLon& a, const LatLon& b) const {
    constexpr double kToleranceDeg = 1e-7;  // About 1 cm.
    if (too_few_points_) return false;
    for (size_t i = 0; i < hull_.size(); ++i) {
      const P& p = hull_[i];
      const P& q = hull_[(i + 1) % hull_.size()];
      if (Near(p, q, a, kToleranceDeg) && Near(p, q, b, kToleranceDeg)) return true;
    }
    return false;
  }

 private:
  using P = std::pair<double, double>;
  static constexpr size_t kFoldEveryPoints = size_t{1} << 20;  // 16 MiB of positions.
  static bool Near(const P& p, const P& q, const LatLon& x, double tol) {
    const double dx = q.first - p.first, dy = q.second - p.second;
    const double len2 = dx * dx + dy * dy;
    if (len2 == 0.0) return false;
    double t = ((x.lon_deg - p.first) * dx + (x.lat_deg - p.second) * dy) / len2;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.first + t * dx - x.lon_deg, p.second + t * dy - x.lat_deg) <= tol;
  }
  std::vector<P> points_;
  std::vector<P> hull_;
  bool too_few_points_ = false;  // Fewer than 3 distinct positions.
};

// The outlines of all buildings, to tell party walls (an edge of two buildings: hidden inside a
// terrace) from facades, and to find the corners of a block where buildings meet.
struct BlockIndex {
  using Point = std::pair<double, double>;  // (lon, lat), exact.
  using Edge = std::pair<Point, Point>;     // Ordered end points.
  static Point Key(const LatLon& p) { return {p.lon_deg, p.lat_deg}; }
  static Edge EdgeKey(const LatLon& a, const LatLon& b) {
    const Point pa = Key(a), pb = Key(b);
    return pa < pb ? Edge{pa, pb} : Edge{pb, pa};
  }
  void AddRing(const std::vector<LatLon>& ring) {
    const size_t n = ring.size();
    for (size_t i = 0; i < n; ++i) {
      const LatLon& a = ring[i];
      const LatLon& b = ring[(i + 1) % n];
      if (++edge_count[EdgeKey(a, b)] == 1) {
        neighbours[Key(a)].push_back(b);
        neighbours[Key(b)].push_back(a);
      }
    }
  }
  bool Shared(const LatLon& a, const LatLon& b) const {
    auto it = edge_count.find(EdgeKey(a, b));
    return it != edge_count.end() && it->second >= 2;
  }
  // The facade (unshared) edges at a vertex: their other ends.
  std::vector<LatLon> FacadeNeighbours(const LatLon& v) const {
    std::vector<LatLon> out;
    auto it = neighbours.find(Key(v));
    if (it == neighbours.end()) return out;
    for (const LatLon& o : it->second) {
      if (!Shared(v, o)) out.push_back(o);
    }
    return out;
  }
  std::map<Edge, int> edge_count;
  std::map<Point, std::vector<LatLon>> neighbours;
};

// Extent of every position in the document: an extract clipped to a box has its cut edges on it.
void CollectExtent(const json::Value& coords, Hull* e) {
  if (!coords.is_array()) return;
  const auto& a = coords.as_array();
  if (a.size() >= 2 && a[0].is_number() && a[1].is_number()) {
    if (std::isfinite(a[0].as_number()) && std::isfinite(a[1].as_number())) {
      e->Add(a[0].as_number(), a[1].as_number());
    }
    return;
  }
  for (const json::Value& c : a) CollectExtent(c, e);
}

Status ReadPosition(const json::Value& c, LatLon* out) {
  if (!c.is_array() || c.as_array().size() < 2 || !c.as_array()[0].is_number() ||
      !c.as_array()[1].is_number()) {
    return InvalidArgumentError("a position must be an array [lon, lat] of numbers");
  }
  out->lon_deg = c.as_array()[0].as_number();
  out->lat_deg = c.as_array()[1].as_number();
  return ValidateLatLon(*out);
}

Status ReadPositions(const json::Value& c, std::vector<LatLon>* out) {
  if (!c.is_array()) return InvalidArgumentError("coordinates must be an array of positions");
  for (const json::Value& p : c.as_array()) {
    LatLon q;
    RL_RETURN_IF_ERROR(ReadPosition(p, &q));
    out->push_back(q);
  }
  return Status::Ok();
}

// Polygon: rings; MultiPolygon: polygons of rings.
Status ReadPolygons(const std::string& type, const json::Value& c,
                    std::vector<std::vector<std::vector<LatLon>>>* out) {
  if (!c.is_array()) return InvalidArgumentError("coordinates must be an array");
  auto read_polygon = [](const json::Value& rings, std::vector<std::vector<LatLon>>* poly) {
    if (!rings.is_array()) return InvalidArgumentError("a polygon must be an array of rings");
    for (const json::Value& r : rings.as_array()) {
      poly->emplace_back();
      RL_RETURN_IF_ERROR(ReadPositions(r, &poly->back()));
    }
    return Status::Ok();
  };
  if (type == "Polygon") {
    out->emplace_back();
    return read_polygon(c, &out->back());
  }
  for (const json::Value& p : c.as_array()) {
    out->emplace_back();
    RL_RETURN_IF_ERROR(read_polygon(p, &out->back()));
  }
  return Status::Ok();
}

// Pass 2: one feature at a time into landmarks, with the document's extent and building
// outlines from pass 1.
class OsmFeatureReader {
 public:
  OsmFeatureReader(const std::string& dataset, const ImportOptions& options,
                   const BlockIndex& blocks)
      : dataset_(dataset), options_(options), blocks_(blocks) {}

  void Feature(size_t index, const json::Value& f, const Hull& extent, ParsedMap* out) {
    out_ = out;
    std::string osm_id;
    const json::Value* id = f.Find("id");
    const json::Value* props = f.Find("properties");
    if (props != nullptr && !props->is_object()) props = nullptr;
    if (id != nullptr && id->is_string()) {
      osm_id = id->as_string();
    } else if (props != nullptr && props->Find("@id") != nullptr && props->Find("@id")->is_string()) {
      osm_id = props->Find("@id")->as_string();
    }
    if (osm_id.empty()) return Skip("feature " + std::to_string(index), "no OSM id ('id' or properties '@id')");
    const std::string source_id = "osm:" + osm_id;
    const json::Value* geometry = f.Find("geometry");
    if (geometry == nullptr || !geometry->is_object()) return Skip(source_id, "no geometry");
    const json::Value* type = geometry->Find("type");
    const json::Value* coords = geometry->Find("coordinates");
    if (type == nullptr || !type->is_string() || coords == nullptr) {
      return Skip(source_id, "geometry without type or coordinates");
    }
    const std::string& g = type->as_string();
    const OsmTagLookup tag = [props](std::string_view key) -> const std::string* {
      if (props == nullptr) return nullptr;
      const json::Value* v = props->Find(key);
      return v != nullptr && v->is_string() ? &v->as_string() : nullptr;
    };
    OsmGeometryKind kind;
    if (g == "Point" || g == "MultiPoint") kind = OsmGeometryKind::kPoint;
    else if (g == "LineString" || g == "MultiLineString") kind = OsmGeometryKind::kLine;
    else if (g == "Polygon" || g == "MultiPolygon") kind = OsmGeometryKind::kArea;
    else return Skip(source_id, "unsupported geometry type '" + g + "'");
    OsmRule rule;
    std::string reason;
    if (!ClassifyOsm(tag, kind, &rule, &reason)) return Skip(source_id, reason);
    const std::string properties =
        props != nullptr ? json::Serialize(*props) : std::string("{}");
    if (kind == OsmGeometryKind::kPoint) {
      std::vector<LatLon> points;
      Status st;
      if (g == "Point") {
        LatLon p;
        st = ReadPosition(*coords, &p);
        points.push_back(p);
      } else {
        st = ReadPositions(*coords, &points);
      }
      if (!st.ok()) return Skip(source_id, st.message());
      for (size_t k = 0; k < points.size(); ++k) {
        Add(points.size() == 1 ? source_id : source_id + "#" + std::to_string(k), rule.landmark_class,
            {points[k]}, properties);
      }
      ++out_->rule_counts[rule.name];
      return;
    }
    if (kind == OsmGeometryKind::kLine) {
      std::vector<std::vector<LatLon>> lines;
      Status st;
      if (g == "LineString") {
        lines.emplace_back();
        st = ReadPositions(*coords, &lines.back());
      } else if (coords->is_array()) {
        for (const json::Value& part : coords->as_array()) {
          lines.emplace_back();
          st = ReadPositions(part, &lines.back());
          if (!st.ok()) break;
        }
      } else {
        st = InvalidArgumentError("coordinates must be an array");
      }
      if (!st.ok()) return Skip(source_id, st.message());
      int made = 0;
      for (size_t k = 0; k < lines.size(); ++k) {
        std::vector<LatLon> line = NormaliseLine(lines[k]);
        if (line.size() < 2) continue;
        Add(lines.size() == 1 ? source_id : source_id + "#part" + std::to_string(k),
            rule.landmark_class, std::move(line), properties);
        ++made;
      }
      if (made == 0) return Skip(source_id, "line has fewer than 2 distinct positions");
      ++out_->rule_counts[rule.name];
      return;
    }
    std::vector<std::vector<std::vector<LatLon>>> polygons;
    Status st = ReadPolygons(g, *coords, &polygons);
    if (!st.ok()) return Skip(source_id, st.message());
    if (!rule.building) {  // A barrier drawn as an area: its rings are the lines.
      int made = 0;
      for (size_t p = 0; p < polygons.size(); ++p) {
        for (size_t r = 0; r < polygons[p].size(); ++r) {
          std::vector<LatLon> ring = NormaliseLine(polygons[p][r]);
          if (ring.size() < 2) continue;
          const bool single = polygons.size() == 1 && polygons[p].size() == 1;
          Add(single ? source_id : source_id + "#" + PartName(p, r) + "ring", rule.landmark_class,
              std::move(ring), properties);
          ++made;
        }
      }
      if (made == 0) return Skip(source_id, "area has no ring with 2 distinct positions");
      ++out_->rule_counts[rule.name];
      return;
    }
    Building(source_id, osm_id, tag, polygons, extent);
  }

  void Skip(const std::string& source_id, const std::string& reason) {
    out_->skipped.push_back(SkippedFeature{source_id, reason});
  }

 private:
  static std::vector<LatLon> NormaliseLine(const std::vector<LatLon>& in) {
    std::vector<LatLon> out;
    for (const LatLon& p : in) {
      if (!out.empty() && out.back().lat_deg == p.lat_deg && out.back().lon_deg == p.lon_deg) continue;
      out.push_back(p);
    }
    return out;
  }

  static std::string PartName(size_t polygon, size_t ring) {
    if (polygon == 0 && ring == 0) return "";
    if (polygon == 0) return "r" + std::to_string(ring) + ".";
    return "p" + std::to_string(polygon) + "r" + std::to_string(ring) + ".";
  }

  void Building(const std::string& source_id, const std::string& osm_id, const OsmTagLookup& tag,
                const std::vector<std::vector<std::vector<LatLon>>>& polygons, const Hull& e) {
    json::Value props = json::Value::MakeObject();
    props["osm_id"] = json::Value(osm_id);
    props["building"] = json::Value(*tag("building"));
    const std::string properties = json::Serialize(props);
    BuildingOptions bo;
    bo.min_corner_turn_deg = options_.min_corner_turn_deg;
    int made = 0;
    for (size_t p = 0; p < polygons.size(); ++p) {
      for (size_t r = 0; r < polygons[p].size(); ++r) {
        const std::vector<LatLon> ring = NormaliseRing(polygons[p][r]);
        if (ring.size() < 3) continue;
        const size_t n = ring.size();
        std::vector<bool> clipped(n, false), no_wall(n, false);
        for (size_t i = 0; i < n; ++i) {
          const LatLon& a = ring[i];
          const LatLon& b = ring[(i + 1) % n];
          clipped[i] = e.OnBoundary(a, b);
          const bool shared = !clipped[i] && blocks_.Shared(a, b);
          no_wall[i] = clipped[i] || shared;
          if (clipped[i]) ++out_->rule_counts["building edges cut by the extract's box (no wall)"];
          if (shared) ++out_->rule_counts["building edges shared with a neighbour (party wall, no wall)"];
        }
        const BuildingParts parts = SplitBuildingRing(ring, no_wall, bo);
        const std::string prefix = source_id + "#" + PartName(p, r);
        auto add_corner = [&](size_t vertex) {
          if (!corners_made_.insert(BlockIndex::Key(ring[vertex])).second) return;
          Add(prefix + "corner" + std::to_string(vertex), LandmarkClass::kCorner, {ring[vertex]},
              properties);
          ++made;
        };
        for (const auto& c : parts.corners) add_corner(c.vertex);
        // Vertices at a party wall: a corner when the block's outline turns there.
        for (size_t i = 0; i < n; ++i) {
          const size_t prev = (i + n - 1) % n;
          if (clipped[i] || clipped[prev] || !(no_wall[i] || no_wall[prev])) continue;
          const std::vector<LatLon> facade = blocks_.FacadeNeighbours(ring[i]);
          if (facade.size() != 2) continue;  // Inside the block, or a junction of many.
          if (TurnDeg(facade[0], ring[i], facade[1]) >= options_.min_corner_turn_deg) add_corner(i);
        }
        for (const auto& w : parts.walls) {
          Add(prefix + "wall" + std::to_string(w.first_vertex), LandmarkClass::kWall, w.polyline,
              properties);
          ++made;
        }
        if (parts.dropped_short_walls > 0) {
          out_->rule_counts["building walls shorter than 1 m (dropped)"] += parts.dropped_short_walls;
        }
      }
    }
    ++out_->rule_counts["building"];
    if (made == 0) {
      Skip(source_id, "building without facade: every edge is shared with a neighbour or cut");
    }
  }

  void Add(std::string source_id, LandmarkClass c, std::vector<LatLon> geometry,
           const std::string& properties) {
    Landmark l;
    l.landmark_class = c;
    l.geometry_wgs84 = std::move(geometry);
    l.covariance_en_m2 = IsotropicCovariance(options_.osm_sigma_m);
    l.provenance.source = LandmarkSource::kImport;
    l.provenance.source_id = std::move(source_id);
    l.provenance.dataset = dataset_;
    l.properties_json = properties;
    out_->landmarks.push_back(std::move(l));
  }

  const std::string& dataset_;
  const ImportOptions& options_;
  const BlockIndex& blocks_;
  std::set<BlockIndex::Point> corners_made_;  // A corner shared by buildings is made once.
  ParsedMap* out_ = nullptr;  // Of the current Feature call.
};

}  // namespace

struct OsmGeoJsonReader::Impl {
  Hull extent;
  BlockIndex blocks;
  std::unique_ptr<OsmFeatureReader> reader;
};

OsmGeoJsonReader::OsmGeoJsonReader(const std::string& dataset, const ImportOptions& options)
    : dataset_(dataset), options_(options), impl_(std::make_unique<Impl>()) {}

OsmGeoJsonReader::~OsmGeoJsonReader() = default;

void OsmGeoJsonReader::Survey(const json::Value& f) {
  RL_CHECK(impl_->reader == nullptr);  // Pass 1 comes before pass 2.
  const json::Value* g = f.Find("geometry");
  if (g != nullptr && g->is_object() && g->Find("coordinates") != nullptr) {
    CollectExtent(*g->Find("coordinates"), &impl_->extent);
  }
  // Building outlines: party walls are only known from both neighbours.
  const json::Value* props = f.Find("properties");
  if (props == nullptr || g == nullptr || !g->is_object()) return;
  const json::Value* b = props->Find("building");
  const json::Value* type = g->Find("type");
  const json::Value* coords = g->Find("coordinates");
  if (b == nullptr || !b->is_string() || b->as_string() == "no" || type == nullptr ||
      !type->is_string() || coords == nullptr) {
    return;
  }
  if (type->as_string() != "Polygon" && type->as_string() != "MultiPolygon") return;
  std::vector<std::vector<std::vector<LatLon>>> polygons;
  if (!ReadPolygons(type->as_string(), *coords, &polygons).ok()) return;
  for (const auto& poly : polygons) {
    for (const auto& ring : poly) {
      const std::vector<LatLon> r = NormaliseRing(ring);
      if (r.size() >= 3) impl_->blocks.AddRing(r);
    }
  }
}

void OsmGeoJsonReader::Read(size_t index, const json::Value& f, ParsedMap* out) {
  if (impl_->reader == nullptr) {
    impl_->extent.Build();
    impl_->reader = std::make_unique<OsmFeatureReader>(dataset_, options_, impl_->blocks);
  }
  if (!f.is_object()) {
    out->skipped.push_back(SkippedFeature{"feature " + std::to_string(index), "not a JSON object"});
    return;
  }
  impl_->reader->Feature(index, f, impl_->extent, out);
}

}  // namespace rl::mapdb
