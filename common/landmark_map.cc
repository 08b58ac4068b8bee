#include "common/landmark_map.h"

#include <cmath>

namespace rl {
namespace {

Status ReadPosition(const json::Value& coord, LatLon* out) {
  if (!coord.is_array() || coord.size() < 2 || !coord.as_array()[0].is_number() ||
      !coord.as_array()[1].is_number()) {
    return InvalidArgumentError("a position must be an array [lon, lat]");
  }
  out->lon_deg = coord.as_array()[0].as_number();
  out->lat_deg = coord.as_array()[1].as_number();
  return ValidateLatLon(*out);
}

Status ReadLine(const json::Value& coords, std::vector<LatLon>* out) {
  if (!coords.is_array() || coords.size() < 2) {
    return InvalidArgumentError("a LineString needs at least two positions");
  }
  for (const auto& c : coords.as_array()) {
    LatLon p;
    RL_RETURN_IF_ERROR(ReadPosition(c, &p));
    out->push_back(p);
  }
  return Status::Ok();
}

}  // namespace

void AppendLandmarkMapFeature(size_t i, const json::Value& f, LandmarkMap* map,
                              std::vector<SkippedFeature>* skipped) {
  auto skip = [&](size_t index, const std::string& id, const std::string& reason) {
    if (skipped != nullptr) skipped->push_back({index, id, reason});
  };
  const json::Value* props = f.Find("properties");
  const json::Value* geometry = f.Find("geometry");
  std::string id;
  if (props != nullptr && props->is_object()) {
    if (const json::Value* v = props->Find("id")) {
      if (v->is_string()) id = v->as_string();
      else if (v->is_number()) id = json::Serialize(*v);
    }
  }
  if (id.empty()) {
    skip(i, id, "no properties.id");
    return;
  }
  const json::Value* cls = props->Find("class");
  if (cls == nullptr || !cls->is_string()) {
    skip(i, id, "no properties.class");
    return;
  }
  const auto landmark_class = ParseLandmarkClass(cls->as_string());
  if (!landmark_class) {
    skip(i, id, "unknown class '" + cls->as_string() + "'");
    return;
  }
  std::optional<double> sigma_m;
  if (const json::Value* s = props->Find("sigma")) {
    if (!s->is_number() || !std::isfinite(s->as_number()) || s->as_number() <= 0.0) {
      skip(i, id, "properties.sigma must be a positive number");
      return;
    }
    sigma_m = s->as_number();
  }
  if (geometry == nullptr || !geometry->is_object()) {
    skip(i, id, "no geometry");
    return;
  }
  const json::Value* gtype = geometry->Find("type");
  const json::Value* coords = geometry->Find("coordinates");
  if (gtype == nullptr || !gtype->is_string() || coords == nullptr) {
    skip(i, id, "geometry without type or coordinates");
    return;
  }
  std::vector<std::vector<LatLon>> parts;
  Status st;
  const std::string& g = gtype->as_string();
  if (g == "Point") {
    LatLon p;
    st = ReadPosition(*coords, &p);
    parts.push_back({p});
  } else if (g == "LineString") {
    parts.emplace_back();
    st = ReadLine(*coords, &parts.back());
  } else if (g == "MultiPoint" && coords->is_array()) {
    for (const auto& c : coords->as_array()) {
      LatLon p;
      st = ReadPosition(c, &p);
      if (!st.ok()) break;
      parts.push_back({p});
    }
  } else if (g == "MultiLineString" && coords->is_array()) {
    for (const auto& c : coords->as_array()) {
      parts.emplace_back();
      st = ReadLine(c, &parts.back());
      if (!st.ok()) break;
    }
  } else {
    st = InvalidArgumentError("unsupported geometry type '" + g + "'");
  }
  if (!st.ok()) {
    skip(i, id, st.message());
    return;
  }
  const bool linear = IsLinearClass(*landmark_class);
  for (size_t k = 0; k < parts.size(); ++k) {
    if (linear != (parts[k].size() >= 2)) {
      skip(i, id, std::string("class '") + cls->as_string() + "' needs a " +
                      (linear ? "LineString" : "Point") + " geometry");
      continue;
    }
    MapFeature feature;
    feature.id = parts.size() == 1 ? id : id + "#" + std::to_string(k);
    feature.landmark_class = *landmark_class;
    feature.geometry = std::move(parts[k]);
    feature.sigma_m = sigma_m;
    feature.properties = *props;
    if (parts.size() > 1) feature.properties["id"] = json::Value(feature.id);
    map->features.push_back(std::move(feature));
  }
}

StatusOr<LandmarkMap> ParseLandmarkMapGeoJson(std::string_view text,
                                              std::vector<SkippedFeature>* skipped) {
  RL_ASSIGN_OR_RETURN(json::Value doc, json::Parse(text));
  const json::Value* type = doc.Find("type");
  if (type == nullptr || !type->is_string() || type->as_string() != "FeatureCollection") {
    return InvalidArgumentError("not a GeoJSON FeatureCollection (member 'type')");
  }
  const json::Value* features = doc.Find("features");
  if (features == nullptr || !features->is_array()) {
    return InvalidArgumentError("FeatureCollection without a 'features' array");
  }
  LandmarkMap map;
  const auto& list = features->as_array();
  for (size_t i = 0; i < list.size(); ++i) AppendLandmarkMapFeature(i, list[i], &map, skipped);
  return map;
}

std::string LandmarkMapToGeoJson(const LandmarkMap& map, int indent) {
  json::Value doc = json::Value::MakeObject();
  doc["type"] = "FeatureCollection";
  json::Value features = json::Value::MakeArray();
  for (const MapFeature& f : map.features) {
    json::Value feature = json::Value::MakeObject();
    feature["type"] = "Feature";
    json::Value props = f.properties.is_object() ? f.properties : json::Value::MakeObject();
    props["id"] = json::Value(f.id);
    props["class"] = json::Value(std::string(LandmarkClassName(f.landmark_class)));
    if (f.sigma_m) props["sigma"] = json::Value(*f.sigma_m);
    json::Value geometry = json::Value::MakeObject();
    auto position = [](const LatLon& p) {
      json::Value c = json::Value::MakeArray();
      c.push_back(p.lon_deg);
      c.push_back(p.lat_deg);
      return c;
    };
    if (f.geometry.size() == 1) {
      geometry["type"] = "Point";
      geometry["coordinates"] = position(f.geometry[0]);
    } else {
      geometry["type"] = "LineString";
      json::Value coords = json::Value::MakeArray();
      for (const auto& p : f.geometry) coords.push_back(position(p));
      geometry["coordinates"] = std::move(coords);
    }
    feature["geometry"] = std::move(geometry);
    feature["properties"] = std::move(props);
    features.push_back(std::move(feature));
  }
  doc["features"] = std::move(features);
  return json::Serialize(doc, indent);
}

StatusOr<std::vector<LocalMapLandmark>> ToLocalFrame(const LandmarkMap& map,
                                                     const Projection& projection) {
  std::vector<LocalMapLandmark> out;
  out.reserve(map.features.size());
  for (const MapFeature& f : map.features) {
    LocalMapLandmark l;
    l.id = f.id;
    l.landmark_class = f.landmark_class;
    l.sigma_m = f.sigma_m;
    for (const LatLon& p : f.geometry) {
      auto en = projection.Forward(p);
      if (!en.ok()) return en.status().WithContext("landmark '" + f.id + "'");
      l.points_m.push_back(*en);
    }
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace rl
