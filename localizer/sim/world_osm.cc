#include "localizer/sim/world_osm.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "localizer/sim/rng.h"
#include "localizer/sim/spatial_index.h"

namespace rl::sim {
namespace {

std::string Tag(const json::Value& props, const char* key) {
  const json::Value* v = props.Find(key);
  return v != nullptr && v->is_string() ? v->as_string() : std::string();
}

struct RoadClass {
  double width_m, speed_mps;
  bool markings, parking;
};

bool RoadClassOf(const std::string& highway, RoadClass* rc) {
  static const std::map<std::string, RoadClass> kClasses = {
      {"primary", {15.0, 13.9, true, true}},      {"secondary", {13.0, 13.9, true, true}},
      {"tertiary", {12.0, 13.9, true, true}},     {"tertiary_link", {8.0, 8.3, false, false}},
      {"residential", {10.0, 8.3, false, true}},  {"unclassified", {8.0, 8.3, false, false}},
      {"living_street", {7.0, 4.0, false, false}}};
  auto it = kClasses.find(highway);
  if (it == kClasses.end()) return false;
  *rc = it->second;
  return true;
}

enum class Use { kNone, kPoint, kBuilding, kWall, kFence, kRoad };

Use Classify(const json::Value& f, LandmarkClass* cls, double* radius) {
  const json::Value* props = f.Find("properties");
  const json::Value* geom = f.Find("geometry");
  if (props == nullptr || !props->is_object() || geom == nullptr || !geom->is_object()) return Use::kNone;
  const std::string type = Tag(*geom, "type");
  if (type == "Point") {
    *cls = LandmarkClass::kPole;
    *radius = 0.08;
    if (Tag(*props, "natural") == "tree") {
      *cls = LandmarkClass::kTree;
      *radius = 0.25;
      return Use::kPoint;
    }
    const std::string hw = Tag(*props, "highway");
    if (hw == "street_lamp" || hw == "traffic_signals" || hw == "traffic_sign" || !Tag(*props, "traffic_sign").empty()) {
      return Use::kPoint;
    }
    if (Tag(*props, "barrier") == "bollard") {
      *radius = 0.1;
      return Use::kPoint;
    }
    if (Tag(*props, "advertising") == "column") {
      *radius = 0.6;
      return Use::kPoint;
    }
    return Use::kNone;
  }
  if ((type == "Polygon" || type == "MultiPolygon") && !Tag(*props, "building").empty()) return Use::kBuilding;
  if (type == "LineString") {
    const std::string barrier = Tag(*props, "barrier");
    if (barrier == "wall" || barrier == "retaining_wall") return Use::kWall;
    if (barrier == "fence") return Use::kFence;
    RoadClass rc;
    if (RoadClassOf(Tag(*props, "highway"), &rc)) return Use::kRoad;
  }
  return Use::kNone;
}

std::string FeatureId(const json::Value& f, size_t index) {
  if (const json::Value* id = f.Find("id"); id != nullptr && id->is_string()) return id->as_string();
  if (const json::Value* props = f.Find("properties")) {
    if (const json::Value* id = props->Find("id"); id != nullptr && id->is_string()) return id->as_string();
  }
  return "feature/" + std::to_string(index);
}

// Positions of a coordinate array [[lon, lat], ...] in frame m.
Status Ring(const json::Value& coords, const Projection& proj, std::vector<Eigen::Vector2d>* out) {
  out->clear();
  if (!coords.is_array()) return InvalidArgumentError("coordinates must be an array");
  for (const auto& c : coords.as_array()) {
    if (!c.is_array() || c.size() < 2 || !c.as_array()[0].is_number() || !c.as_array()[1].is_number()) {
      return InvalidArgumentError("a position must be [lon, lat]");
    }
    RL_ASSIGN_OR_RETURN(Eigen::Vector2d p, proj.Forward({c.as_array()[1].as_number(), c.as_array()[0].as_number()}));
    out->push_back(p);
  }
  return Status::Ok();
}

// Adds a building outline (closed ring) as corner points and wall edges; nearly collinear
// consecutive edges are merged into one wall.
void AddBuilding(const std::string& id, std::vector<Eigen::Vector2d> ring, World* world) {
  if (ring.size() > 1 && (ring.front() - ring.back()).norm() < 1e-6) ring.pop_back();
  const size_t n = ring.size();
  if (n < 3) return;
  std::vector<bool> is_corner(n, false);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
    const double turn = std::abs(WrapAngle(std::atan2((c - b).y(), (c - b).x()) - std::atan2((b - a).y(), (b - a).x())));
    is_corner[i] = turn > 30.0 * M_PI / 180.0 && (b - a).norm() > 0.5 && (c - b).norm() > 0.5;
  }
  size_t first = n;
  for (size_t i = 0; i < n; ++i) {
    if (is_corner[i]) {
      first = i;
      break;
    }
  }
  if (first == n) return;
  int wall_index = 0;
  std::vector<Eigen::Vector2d> wall = {ring[first]};
  for (size_t k = 1; k <= n; ++k) {
    const size_t i = (first + k) % n;
    wall.push_back(ring[i]);
    if (is_corner[i]) {
      double len = 0.0;
      for (size_t j = 1; j < wall.size(); ++j) len += (wall[j] - wall[j - 1]).norm();
      if (len >= 1.0) {
        world->lines.push_back({id + "#w" + std::to_string(wall_index++), LandmarkClass::kWall, wall, true});
      }
      wall = {ring[i]};
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (is_corner[i]) {
      world->points.push_back({id + "#c" + std::to_string(i), LandmarkClass::kCorner, ring[i], 0.0});
    }
  }
}

// Offsets a polyline to the left by d (vertex normals averaged).
std::vector<Eigen::Vector2d> OffsetPolyline(const std::vector<Eigen::Vector2d>& p, double d) {
  std::vector<Eigen::Vector2d> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d t = (p[std::min(i + 1, p.size() - 1)] - p[i == 0 ? 0 : i - 1]).normalized();
    out[i] = p[i] + d * Eigen::Vector2d(-t.y(), t.x());
  }
  return out;
}

// Calls fn(position, tangent) every `step` metres along a polyline, from `start`.
template <typename Fn>
void Walk(const std::vector<Eigen::Vector2d>& p, double start, double step, Fn fn) {
  double s = 0.0, next = start;
  for (size_t i = 1; i < p.size(); ++i) {
    const Eigen::Vector2d d = p[i] - p[i - 1];
    const double len = d.norm();
    if (len < 1e-9) continue;
    while (next <= s + len) {
      fn(p[i - 1] + (next - s) / len * d, Eigen::Vector2d(d / len), next);
      next += step;
    }
    s += len;
  }
}

void AddRoadsideObjects(const CityWorldOptions& options, World* world) {
  Rng rng(options.seed, 0x63697479ull);
  // Junction vertices (shared by 3+ road segments): no parking near them.
  std::map<std::pair<int64_t, int64_t>, int> degree;
  for (const auto& r : world->roads) {
    for (size_t i = 0; i < r.points_m.size(); ++i) {
      const int inc = (i == 0 || i + 1 == r.points_m.size()) ? 1 : 2;
      degree[{std::llround(r.points_m[i].x() * 100), std::llround(r.points_m[i].y() * 100)}] += inc;
    }
  }
  std::vector<Eigen::Vector2d> junctions;
  for (const auto& [k, d] : degree) {
    if (d >= 3) junctions.emplace_back(k.first / 100.0, k.second / 100.0);
  }
  PointGrid junction_grid(20.0);
  junction_grid.Build(junctions);
  SegmentGrid walls(8.0);
  for (const auto& l : world->lines) {
    for (size_t i = 1; i < l.points_m.size(); ++i) walls.Add(l.points_m[i - 1], l.points_m[i], 0);
  }
  for (const auto& r : world->roads) {
    for (size_t i = 1; i < r.points_m.size(); ++i) walls.Add(r.points_m[i - 1], r.points_m[i], 1);
  }
  walls.Build();
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : world->points) pts.push_back(p.position_m);
  PointGrid point_grid(10.0);
  point_grid.Build(pts);
  std::vector<int> near;
  int car_id = 0;
  for (size_t ri = 0; ri < world->roads.size(); ++ri) {
    const Road& road = world->roads[ri];
    RoadClass rc;
    const bool parking = RoadClassOf(road.highway, &rc) && rc.parking;
    for (double side : {-1.0, 1.0}) {
      if (parking) {
        const double lateral = side * (0.5 * road.width_m - 1.1);
        Walk(road.points_m, 3.0, 5.8, [&](const Eigen::Vector2d& c, const Eigen::Vector2d& t, double) {
          if (!rng.Bernoulli(options.parked_car_occupancy)) return;
          const Eigen::Vector2d pos = c + lateral * Eigen::Vector2d(-t.y(), t.x());
          junction_grid.Query(c, 18.0, &near);
          if (!near.empty()) return;
          point_grid.Query(pos, 3.2, &near);
          if (!near.empty()) return;
          const SE2 pose(pos, std::atan2(t.y(), t.x()) + (side > 0 ? M_PI : 0.0));
          const auto corners = BoxCorners(pose, 4.9, 2.2);  // With a margin around the car.
          SegmentGrid::Hit hit;
          for (size_t k = 0; k < 4; ++k) {
            const Eigen::Vector2d d = corners[(k + 2) % 4] - corners[k];
            if (walls.Cast(corners[k], d.normalized(), d.norm(), &hit)) return;
            const Eigen::Vector2d e = corners[(k + 1) % 4] - corners[k];
            if (walls.Cast(corners[k], e.normalized(), e.norm(), &hit)) return;
          }
          world->boxes.push_back({"parked_car_" + std::to_string(++car_id), "parked_car", pose, 4.5, 1.8});
        });
      }
      const double kerb = side * (0.5 * road.width_m + 0.3);
      Walk(road.points_m, rng.Uniform(0.0, options.scatterer_spacing_m), options.scatterer_spacing_m,
           [&](const Eigen::Vector2d& c, const Eigen::Vector2d& t, double) {
             const Eigen::Vector2d n(-t.y(), t.x());
             world->scatterers.push_back({c + (kerb + rng.Normal(0.0, 0.4)) * n + rng.Normal(0.0, 0.8) * t,
                                          rng.Uniform(0.2, 0.7)});
             // A second row on the pavement side: bicycle stands, bins, hedges, front gardens.
             world->scatterers.push_back({c + (kerb + side * rng.Uniform(1.5, 4.0)) * n + rng.Normal(0.0, 0.8) * t,
                                          rng.Uniform(0.3, 1.0)});
           });
    }
    if (road.lane_markings) {
      // Dashed centre line (3 m line, 6 m gap) and solid lines 2.3 m inside the kerbs.
      int dash = 0;
      const std::vector<Eigen::Vector2d>& cl = road.points_m;
      std::vector<Eigen::Vector2d> dash_pts;
      Walk(cl, 0.0, 1.0, [&](const Eigen::Vector2d& c, const Eigen::Vector2d&, double s) {
        const double phase = std::fmod(s, 9.0);
        if (phase < 3.0) {
          dash_pts.push_back(c);
        } else if (!dash_pts.empty()) {
          if (dash_pts.size() >= 2) {
            world->lines.push_back({road.id + "#d" + std::to_string(dash++), LandmarkClass::kLaneMarking, dash_pts, false});
          }
          dash_pts.clear();
        }
      });
      for (double side : {-1.0, 1.0}) {
        world->lines.push_back({road.id + (side > 0 ? "#ml" : "#mr"), LandmarkClass::kLaneMarking,
                                OffsetPolyline(cl, side * (0.5 * road.width_m - 2.3)), false});
      }
    }
  }
}

// Traffic signals are mapped on the road centreline in OSM: move them to the kerb.
void MoveSignalsToKerb(World* world, const std::vector<size_t>& signal_points) {
  for (size_t idx : signal_points) {
    PointLandmark& p = world->points[idx];
    double best = 1e18;
    Eigen::Vector2d foot = p.position_m, tangent = Eigen::Vector2d::UnitX();
    double width = 8.0;
    for (const auto& r : world->roads) {
      for (size_t i = 1; i < r.points_m.size(); ++i) {
        const Eigen::Vector2d d = r.points_m[i] - r.points_m[i - 1];
        const double f = std::clamp((p.position_m - r.points_m[i - 1]).dot(d) / std::max(1e-12, d.squaredNorm()), 0.0, 1.0);
        const Eigen::Vector2d q = r.points_m[i - 1] + f * d;
        const double dist = (q - p.position_m).norm();
        if (dist < best) {
          best = dist;
          foot = q;
          tangent = d.normalized();
          width = r.width_m;
        }
      }
    }
    if (best < 0.5 * width) {
      const Eigen::Vector2d right(tangent.y(), -tangent.x());
      p.position_m = foot + (0.5 * width + 0.6) * right;
    }
  }
}

}  // namespace

StatusOr<LatLon> OsmBoundingBoxCentre(const json::Value& fc) {
  const json::Value* features = fc.Find("features");
  if (features == nullptr || !features->is_array()) return InvalidArgumentError("not a GeoJSON FeatureCollection");
  double lo_lat = 1e9, hi_lat = -1e9, lo_lon = 1e9, hi_lon = -1e9;
  std::vector<const json::Value*> stack;
  for (const auto& f : features->as_array()) {
    const json::Value* g = f.Find("geometry");
    if (g == nullptr || g->Find("coordinates") == nullptr) continue;
    stack.push_back(g->Find("coordinates"));
    while (!stack.empty()) {
      const json::Value* v = stack.back();
      stack.pop_back();
      if (!v->is_array()) continue;
      const auto& a = v->as_array();
      if (a.size() >= 2 && a[0].is_number() && a[1].is_number()) {
        lo_lon = std::min(lo_lon, a[0].as_number());
        hi_lon = std::max(hi_lon, a[0].as_number());
        lo_lat = std::min(lo_lat, a[1].as_number());
        hi_lat = std::max(hi_lat, a[1].as_number());
      } else {
        for (const auto& c : a) stack.push_back(&c);
      }
    }
  }
  if (lo_lat > hi_lat) return InvalidArgumentError("GeoJSON has no coordinates");
  LatLon c{0.5 * (lo_lat + hi_lat), 0.5 * (lo_lon + hi_lon)};
  RL_RETURN_IF_ERROR(ValidateLatLon(c));
  return c;
}

StatusOr<World> BuildCityWorld(const json::Value& fc, const LatLon& origin, const CityWorldOptions& options) {
  const json::Value* features = fc.Find("features");
  if (fc.Find("type") == nullptr || features == nullptr || !features->is_array()) {
    return InvalidArgumentError("not a GeoJSON FeatureCollection (need 'type' and a 'features' array)");
  }
  RL_ASSIGN_OR_RETURN(auto proj, Projection::LocalTransverseMercator(origin));
  World world;
  world.name = "city";
  world.origin = origin;
  std::vector<size_t> signals;
  std::vector<Eigen::Vector2d> ring;
  const auto& list = features->as_array();
  for (size_t i = 0; i < list.size(); ++i) {
    const json::Value& f = list[i];
    LandmarkClass cls;
    double radius = 0.1;
    const Use use = Classify(f, &cls, &radius);
    if (use == Use::kNone) continue;
    const std::string id = FeatureId(f, i);
    const json::Value& geom = *f.Find("geometry");
    const json::Value* coords = geom.Find("coordinates");
    if (coords == nullptr) return InvalidArgumentError("feature " + std::to_string(i) + " (" + id + "): geometry without coordinates");
    auto where = [&](const Status& s) { return s.WithContext("feature " + std::to_string(i) + " (" + id + ")"); };
    if (use == Use::kPoint) {
      json::Value one = json::Value::MakeArray();
      one.push_back(*coords);
      if (Status s = Ring(one, *proj, &ring); !s.ok()) return where(s);
      world.points.push_back({id, cls, ring[0], radius});
      if (Tag(*f.Find("properties"), "highway") == "traffic_signals") signals.push_back(world.points.size() - 1);
    } else if (use == Use::kBuilding) {
      const bool multi = Tag(geom, "type") == "MultiPolygon";
      const json::Value::Array polys = multi ? coords->as_array() : json::Value::Array{*coords};
      int part = 0;
      for (const auto& poly : polys) {
        if (!poly.is_array() || poly.size() == 0) continue;
        if (Status s = Ring(poly.as_array()[0], *proj, &ring); !s.ok()) return where(s);
        AddBuilding(multi ? id + "#" + std::to_string(part) : id, ring, &world);
        ++part;
      }
    } else {
      if (Status s = Ring(*coords, *proj, &ring); !s.ok()) return where(s);
      if (ring.size() < 2) continue;
      if (use == Use::kWall) world.lines.push_back({id, LandmarkClass::kWall, ring, true});
      if (use == Use::kFence) world.lines.push_back({id, LandmarkClass::kFence, ring, false});
      if (use == Use::kRoad) {
        const json::Value& props = *f.Find("properties");
        RoadClass rc;
        RoadClassOf(Tag(props, "highway"), &rc);
        Road road{id, Tag(props, "highway"), ring, rc.width_m, rc.speed_mps, Tag(props, "oneway") != "yes", rc.markings};
        world.roads.push_back(road);
      }
    }
  }
  MoveSignalsToKerb(&world, signals);
  AddRoadsideObjects(options, &world);
  return world;
}

json::Value MakeCityWorldExcerpt(const json::Value& fc, const std::string& source, size_t* kept) {
  static const char* kKeys[] = {"natural", "highway", "barrier", "building", "advertising", "traffic_sign", "oneway"};
  json::Value out = json::Value::MakeObject();
  out["type"] = "FeatureCollection";
  out["attribution"] = "\u00a9 OpenStreetMap contributors, ODbL 1.0";
  out["source"] = source;
  out["conversion"] = "drivesim make-world: features the city world uses, their class tags, coordinates rounded to 1e-7 deg";
  json::Value features = json::Value::MakeArray();
  *kept = 0;
  const json::Value* list = fc.Find("features");
  if (list == nullptr || !list->is_array()) return out;
  std::function<json::Value(const json::Value&)> round = [&](const json::Value& v) -> json::Value {
    if (v.is_number()) return json::Value(std::round(v.as_number() * 1e7) / 1e7);
    if (!v.is_array()) return v;
    json::Value a = json::Value::MakeArray();
    for (const auto& c : v.as_array()) a.push_back(round(c));
    return a;
  };
  for (size_t i = 0; i < list->as_array().size(); ++i) {
    const json::Value& f = list->as_array()[i];
    LandmarkClass cls;
    double radius;
    if (Classify(f, &cls, &radius) == Use::kNone) continue;
    json::Value g = json::Value::MakeObject();
    g["type"] = "Feature";
    g["id"] = FeatureId(f, i);
    json::Value props = json::Value::MakeObject();
    for (const char* k : kKeys) {
      const std::string v = Tag(*f.Find("properties"), k);
      if (!v.empty()) props[k] = v;
    }
    g["properties"] = props;
    json::Value geom = json::Value::MakeObject();
    geom["type"] = Tag(*f.Find("geometry"), "type");
    geom["coordinates"] = round(*f.Find("geometry")->Find("coordinates"));
    g["geometry"] = geom;
    features.push_back(g);
    ++*kept;
  }
  out["features"] = features;
  return out;
}

}  // namespace rl::sim
