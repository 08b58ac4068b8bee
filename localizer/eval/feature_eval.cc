#include "localizer/eval/feature_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/geodesy.h"

namespace rl::eval {

namespace {

bool IsPointClass(LandmarkClass c) {
  return c == LandmarkClass::kPole || c == LandmarkClass::kTree || c == LandmarkClass::kCorner;
}
bool IsLineClass(LandmarkClass c) {
  return c == LandmarkClass::kWall || c == LandmarkClass::kFence || c == LandmarkClass::kCurb ||
         c == LandmarkClass::kGuardrail;
}

StatusOr<Eigen::Vector2d> ToLocal(const json::Value& position, const Projection& proj,
                                  const std::string& where) {
  if (!position.is_array() || position.as_array().size() < 2 || !position.as_array()[0].is_number() ||
      !position.as_array()[1].is_number()) {
    return InvalidArgumentError(where + ": a position must be [lon, lat]");
  }
  LatLon ll{position.as_array()[1].as_number(), position.as_array()[0].as_number()};
  RL_RETURN_IF_ERROR(ValidateLatLon(ll).WithContext(where));
  return proj.Forward(ll);
}

// Whether segments p-q and a-b cross (proper or touching).
bool SegmentsIntersect(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(q - p, a - p), d2 = cross(q - p, b - p);
  const double d3 = cross(b - a, p - a), d4 = cross(b - a, q - a);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

double DistanceToOutline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& ring) {
  // Zero inside (even-odd rule), else the distance to the nearest edge.
  bool inside = false;
  double best = 1e300;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Eigen::Vector2d& a = ring[i];
    const Eigen::Vector2d& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
    best = std::min(best, Segment2{a, b}.DistanceTo(p));
  }
  return inside ? 0.0 : best;
}

struct Occluders {
  std::vector<Segment2> segments;
};

// Whether any radar sees `target` (within range and field of view, and with a free line of
// sight that stops `stop_m` short of the target, so that a wall's own corner does not hide it).
bool Visible(const Eigen::Vector2d& target, const SE2& T_map_vehicle, const std::vector<SensorInfo>& radars,
             const std::vector<const Segment2*>& occluders, double max_range_m, double stop_m,
             bool line_of_sight) {
  for (const SensorInfo& s : radars) {
    const SE2 T_map_sensor = T_map_vehicle * s.T_vehicle_sensor;
    const Eigen::Vector2d in_sensor = T_map_sensor.Inverse() * target;
    const double range = in_sensor.norm();
    if (range > std::min(max_range_m, s.max_range_m.value_or(max_range_m))) continue;
    if (std::abs(std::atan2(in_sensor.y(), in_sensor.x())) > 0.5 * s.fov_rad.value_or(2.0 * M_PI)) continue;
    if (!line_of_sight) return true;
    const Eigen::Vector2d from = T_map_sensor.translation();
    if (range <= stop_m) return true;
    const Eigen::Vector2d to = target - stop_m * (target - from) / range;
    bool blocked = false;
    for (const Segment2* o : occluders) {
      if (SegmentsIntersect(from, to, o->a, o->b)) {
        blocked = true;
        break;
      }
    }
    if (!blocked) return true;
  }
  return false;
}

bool LineMatches(const Segment2& feature, const Segment2& world, const FeatureEvalOptions& o,
                 double* error_m) {
  if (UndirectedAngleDifference(feature.UndirectedAngle(), world.UndirectedAngle()) > o.line_max_angle_rad) {
    return false;
  }
  const double da = std::abs(world.SignedLineDistance(feature.a));
  const double db = std::abs(world.SignedLineDistance(feature.b));
  if (da > o.line_max_distance_m || db > o.line_max_distance_m) return false;
  const Eigen::Vector2d mid = 0.5 * (feature.a + feature.b);
  const double t = world.Direction().dot(mid - world.a);
  if (t < -o.line_overlap_margin_m || t > world.Length() + o.line_overlap_margin_m) return false;
  *error_m = 0.5 * (da + db);
  return true;
}

FeatureEvalReport::ClassCounts& CountsOf(FeatureEvalReport* r, LandmarkClass c) {
  for (auto& [cls, counts] : r->by_class) {
    if (cls == c) return counts;
  }
  r->by_class.emplace_back(c, FeatureEvalReport::ClassCounts{});
  return r->by_class.back().second;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[k];
}

}  // namespace

std::optional<SE2> InterpolateTruth(const std::vector<TruthSample>& truth, Timestamp t) {
  if (truth.empty() || t < truth.front().t || t > truth.back().t) return std::nullopt;
  const auto it = std::lower_bound(truth.begin(), truth.end(), t,
                                   [](const TruthSample& s, Timestamp v) { return s.t < v; });
  if (it == truth.begin()) return it->T_map_vehicle;
  const TruthSample& b = *it;
  const TruthSample& a = *(it - 1);
  const double span = b.t - a.t;
  return Interpolate(a.T_map_vehicle, b.T_map_vehicle, span > 0.0 ? (t - a.t) / span : 0.0);
}

StatusOr<TrueWorld> ParseTrueWorld(const std::string& geojson_text, const LatLon& origin) {
  RL_ASSIGN_OR_RETURN(const json::Value doc, json::Parse(geojson_text));
  const json::Value* features = doc.Find("features");
  if (features == nullptr || !features->is_array()) {
    return InvalidArgumentError("not a GeoJSON FeatureCollection (no features array)");
  }
  RL_ASSIGN_OR_RETURN(auto proj, Projection::LocalTransverseMercator(origin));
  TrueWorld world;
  for (size_t i = 0; i < features->as_array().size(); ++i) {
    const json::Value& f = features->as_array()[i];
    const std::string where = "feature " + std::to_string(i);
    const json::Value* props = f.Find("properties");
    const json::Value* geom = f.Find("geometry");
    if (props == nullptr || geom == nullptr || !geom->is_object()) {
      ++world.num_skipped;
      continue;
    }
    const json::Value* type = geom->Find("type");
    const json::Value* coords = geom->Find("coordinates");
    if (type == nullptr || !type->is_string() || coords == nullptr) {
      return InvalidArgumentError(where + ": geometry without type or coordinates");
    }
    const json::Value* id = props->Find("id");
    const std::string id_text = id != nullptr && id->is_string() ? id->as_string() : where;
    const json::Value* cls = props->Find("class");
    const json::Value* object = props->Find("object");
    if (type->as_string() == "Polygon" && object != nullptr && object->is_string()) {
      if (!coords->is_array() || coords->as_array().empty() || !coords->as_array()[0].is_array()) {
        return InvalidArgumentError(where + ": Polygon coordinates must be rings");
      }
      TrueWorld::Object o{id_text, object->as_string(), {}};
      for (const json::Value& pos : coords->as_array()[0].as_array()) {
        RL_ASSIGN_OR_RETURN(const Eigen::Vector2d p, ToLocal(pos, *proj, where));
        o.outline_m.push_back(p);
      }
      if (o.outline_m.size() > 1 && (o.outline_m.front() - o.outline_m.back()).norm() < 1e-6) o.outline_m.pop_back();
      if (o.outline_m.size() >= 3) world.objects.push_back(std::move(o));
      continue;
    }
    const std::optional<LandmarkClass> c =
        cls != nullptr && cls->is_string() ? ParseLandmarkClass(cls->as_string()) : std::nullopt;
    if (!c) {
      ++world.num_skipped;
      continue;
    }
    if (type->as_string() == "Point" && IsPointClass(*c)) {
      RL_ASSIGN_OR_RETURN(const Eigen::Vector2d p, ToLocal(*coords, *proj, where));
      world.points.push_back({id_text, *c, p});
    } else if (type->as_string() == "LineString" && IsLineClass(*c)) {
      if (!coords->is_array()) return InvalidArgumentError(where + ": LineString coordinates must be an array");
      std::vector<Eigen::Vector2d> pts;
      for (const json::Value& pos : coords->as_array()) {
        RL_ASSIGN_OR_RETURN(const Eigen::Vector2d p, ToLocal(pos, *proj, where));
        pts.push_back(p);
      }
      for (size_t k = 1; k < pts.size(); ++k) world.lines.push_back({id_text, *c, Segment2{pts[k - 1], pts[k]}});
    } else {
      ++world.num_skipped;
    }
  }
  return world;
}

Status FeatureEvalOptions::Validate() const {
  if (!(point_match_radius_m > 0.0 && line_max_angle_rad > 0.0 && line_max_distance_m > 0.0 &&
        recall_range_m > 0.0)) {
    return InvalidArgumentError("feature evaluation thresholds must be > 0");
  }
  return Status::Ok();
}

FeatureEvalReport EvaluateFeatures(const std::vector<FeatureRecord>& features,
                                   const std::vector<TruthSample>& truth, const TrueWorld& world,
                                   const std::vector<SensorInfo>& sensors,
                                   const FeatureEvalOptions& options) {
  RL_CHECK(options.Validate().ok());
  FeatureEvalReport report;
  std::vector<SensorInfo> radars;
  for (const SensorInfo& s : sensors) {
    if (s.type == SensorType::kRadar) radars.push_back(s);
  }
  for (const auto& o : world.objects) {
    if (o.kind == "parked_car") ++report.num_parked_cars_in_world;
  }
  // Occluders: walls and the outlines of static objects.
  std::vector<Segment2> occluder_segments;
  for (const auto& l : world.lines) {
    if (l.landmark_class == LandmarkClass::kWall) occluder_segments.push_back(l.segment_m);
  }
  for (const auto& o : world.objects) {
    for (size_t i = 0; i < o.outline_m.size(); ++i) {
      occluder_segments.push_back({o.outline_m[i], o.outline_m[(i + 1) % o.outline_m.size()]});
    }
  }

  std::map<double, std::vector<const FeatureRecord*>> windows;
  for (const FeatureRecord& f : features) windows[f.t.seconds].push_back(&f);
  const double near_m = options.recall_range_m + 5.0;
  for (const auto& [t, records] : windows) {
    ++report.num_windows;
    const std::optional<SE2> pose = InterpolateTruth(truth, Timestamp(t));
    if (!pose) {
      ++report.num_windows_without_truth;
      continue;
    }
    const Eigen::Vector2d here = pose->translation();
    std::vector<const Segment2*> occluders;
    for (const Segment2& s : occluder_segments) {
      if (s.DistanceTo(here) < near_m) occluders.push_back(&s);
    }
    std::vector<Eigen::Vector2d> point_features;
    std::vector<Segment2> line_features;
    for (const FeatureRecord* r : records) {
      if (r->kind == ObservationKind::kPoint) {
        point_features.push_back(*pose * r->p0_in_vehicle);
      } else {
        line_features.push_back({*pose * r->p0_in_vehicle, *pose * r->p1_in_vehicle});
      }
    }
    auto on_object = [&](const std::vector<Eigen::Vector2d>& probes, bool* parked_car) {
      for (const auto& o : world.objects) {
        bool all = true;
        for (const auto& p : probes) all = all && DistanceToOutline(p, o.outline_m) <= options.parked_object_margin_m;
        if (all) {
          *parked_car = o.kind == "parked_car";
          return true;
        }
      }
      return false;
    };

    // Precision of point features, and their position errors.
    for (const Eigen::Vector2d& p : point_features) {
      ++report.points.num_features;
      const TrueWorld::Point* best = nullptr;
      double best_d = options.point_match_radius_m;
      for (const auto& w : world.points) {
        const double d = (w.p_m - p).norm();
        if (d <= best_d) {
          best_d = d;
          best = &w;
        }
      }
      if (best != nullptr) {
        ++report.points.num_matched_features;
        report.points.position_errors_m.push_back(best_d);
        ++CountsOf(&report, best->landmark_class).matched_features;
        continue;
      }
      bool parked = false;
      if (on_object({p}, &parked)) {
        ++report.points.num_on_objects;
        if (parked) ++report.num_features_on_parked_cars;
      }
    }
    // Precision of line features.
    for (const Segment2& s : line_features) {
      ++report.lines.num_features;
      double best_err = 1e300;
      const TrueWorld::Line* best = nullptr;
      for (const auto& w : world.lines) {
        double err = 0.0;
        if (LineMatches(s, w.segment_m, options, &err) && err < best_err) {
          best_err = err;
          best = &w;
        }
      }
      if (best != nullptr) {
        ++report.lines.num_matched_features;
        report.lines.position_errors_m.push_back(best_err);
        ++CountsOf(&report, best->landmark_class).matched_features;
        continue;
      }
      bool parked = false;
      if (on_object({s.a, s.b}, &parked)) {
        ++report.lines.num_on_objects;
        if (parked) ++report.num_features_on_parked_cars;
      }
    }
    // Recall: landmarks within range and visible in this window.
    for (const auto& w : world.points) {
      if ((w.p_m - here).norm() > options.recall_range_m) continue;
      if (!Visible(w.p_m, *pose, radars, occluders, options.recall_range_m, 0.5,
                   options.recall_requires_line_of_sight)) {
        continue;
      }
      ++report.points.num_landmark_visits;
      auto& counts = CountsOf(&report, w.landmark_class);
      ++counts.visits;
      for (const Eigen::Vector2d& p : point_features) {
        if ((p - w.p_m).norm() <= options.point_match_radius_m) {
          ++report.points.num_landmark_visits_found;
          ++counts.found;
          break;
        }
      }
    }
    for (const auto& w : world.lines) {
      const Eigen::Vector2d closest = w.segment_m.ClosestPoint(here);
      if ((closest - here).norm() > options.recall_range_m) continue;
      if (!Visible(closest, *pose, radars, occluders, options.recall_range_m, 0.5,
                   options.recall_requires_line_of_sight)) {
        continue;
      }
      ++report.lines.num_landmark_visits;
      auto& counts = CountsOf(&report, w.landmark_class);
      ++counts.visits;
      for (const Segment2& s : line_features) {
        double err = 0.0;
        if (LineMatches(s, w.segment_m, options, &err)) {
          ++report.lines.num_landmark_visits_found;
          ++counts.found;
          break;
        }
      }
    }
  }
  std::sort(report.by_class.begin(), report.by_class.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return report;
}

json::Value FeatureEvalReport::ToJson() const {
  auto stats = [](const MatchStats& m) {
    json::Value v = json::Value::MakeObject();
    v["features"] = m.num_features;
    v["matched"] = m.num_matched_features;
    v["precision"] = m.precision();
    v["on_static_objects"] = m.num_on_objects;
    v["recall_visits"] = m.num_landmark_visits;
    v["recall_found"] = m.num_landmark_visits_found;
    v["recall"] = m.recall();
    v["error_median_m"] = Percentile(m.position_errors_m, 0.5);
    v["error_p95_m"] = Percentile(m.position_errors_m, 0.95);
    return v;
  };
  json::Value v = json::Value::MakeObject();
  v["windows"] = num_windows;
  v["windows_without_truth"] = num_windows_without_truth;
  v["points"] = stats(points);
  v["lines"] = stats(lines);
  v["features_on_parked_cars"] = num_features_on_parked_cars;
  v["parked_cars_in_world"] = num_parked_cars_in_world;
  json::Value classes = json::Value::MakeObject();
  for (const auto& [c, counts] : by_class) {
    json::Value cv = json::Value::MakeObject();
    cv["matched_features"] = counts.matched_features;
    cv["recall_visits"] = counts.visits;
    cv["recall_found"] = counts.found;
    cv["recall"] = counts.visits ? double(counts.found) / counts.visits : 0.0;
    classes[LandmarkClassName(c)] = cv;
  }
  v["by_class"] = classes;
  return v;
}

std::string FeatureEvalReport::ToText() const {
  std::string out;
  char buf[256];
  auto line = [&](const char* name, const MatchStats& m) {
    std::snprintf(buf, sizeof(buf),
                  "%-6s features %6d  precision %.3f (%d matched, %d on static objects)  recall %.3f "
                  "(%d of %d visible landmark-windows)  error median %.3f m, p95 %.3f m\n",
                  name, m.num_features, m.precision(), m.num_matched_features, m.num_on_objects, m.recall(),
                  m.num_landmark_visits_found, m.num_landmark_visits, Percentile(m.position_errors_m, 0.5),
                  Percentile(m.position_errors_m, 0.95));
    out += buf;
  };
  std::snprintf(buf, sizeof(buf), "windows %d (%d without truth)\n", num_windows, num_windows_without_truth);
  out += buf;
  line("points", points);
  line("lines", lines);
  std::snprintf(buf, sizeof(buf), "features on parked cars: %d (%d parked cars in the world)\n",
                num_features_on_parked_cars, num_parked_cars_in_world);
  out += buf;
  for (const auto& [c, counts] : by_class) {
    std::snprintf(buf, sizeof(buf), "  %-10s matched features %6d  recall %.3f (%d of %d)\n",
                  std::string(LandmarkClassName(c)).c_str(), counts.matched_features,
                  counts.visits ? double(counts.found) / counts.visits : 0.0, counts.found, counts.visits);
    out += buf;
  }
  return out;
}

}  // namespace rl::eval
