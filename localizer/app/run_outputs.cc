#include "localizer/app/run_outputs.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace rl::app {
namespace {

json::Value LonLat(const LatLon& p) {
  json::Value a = json::Value::MakeArray();
  a.push_back(p.lon_deg);
  a.push_back(p.lat_deg);
  return a;
}

}  // namespace

std::string MapEventsToCsv(const std::vector<slam::MapAssociationEvent>& events) {
  std::string out = "t,event,state,kind,map_id,chi2,observations,ax,ay,bx,by,max,may,mbx,mby,east,north,yaw_rad\n";
  char buf[512];
  for (const slam::MapAssociationEvent& e : events) {
    const char* event = e.kind == slam::MapAssociationEvent::Kind::kAssociated ? "associated" : "rejected_inconsistent";
    const char* kind = e.state_kind == ObservationKind::kPoint ? "point" : "line";
    std::snprintf(buf, sizeof(buf), "%.6f,%s,%lld,%s,", e.t.seconds, event, static_cast<long long>(e.state), kind);
    out += buf;
    if (e.map_id.find_first_of(",\"\n") == std::string::npos) {
      out += e.map_id;
    } else {  // RFC 4180 quoting.
      out += '"';
      for (char c : e.map_id) out += c == '"' ? std::string("\"\"") : std::string(1, c);
      out += '"';
    }
    std::snprintf(buf, sizeof(buf), ",%.4f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f\n", e.chi2,
                  e.num_observations, e.state_in_map.a.x(), e.state_in_map.a.y(), e.state_in_map.b.x(),
                  e.state_in_map.b.y(), e.map_geometry.a.x(), e.map_geometry.a.y(), e.map_geometry.b.x(),
                  e.map_geometry.b.y(), e.T_map_node.translation().x(), e.T_map_node.translation().y(),
                  e.T_map_node.yaw());
    out += buf;
  }
  return out;
}

StatusOr<std::string> LandmarksToGeoJson(const std::vector<slam::LandmarkState>& landmarks,
                                         const Projection& projection) {
  json::Value features = json::Value::MakeArray();
  for (const slam::LandmarkState& s : landmarks) {
    json::Value geometry = json::Value::MakeObject();
    if (s.kind == ObservationKind::kPoint) {
      RL_ASSIGN_OR_RETURN(LatLon p, projection.Inverse(s.value));
      geometry["type"] = "Point";
      geometry["coordinates"] = LonLat(p);
    } else {
      const auto [a, b] = slam::LineExtentEndpoints(s);
      RL_ASSIGN_OR_RETURN(LatLon pa, projection.Inverse(a));
      RL_ASSIGN_OR_RETURN(LatLon pb, projection.Inverse(b));
      json::Value coords = json::Value::MakeArray();
      coords.push_back(LonLat(pa));
      coords.push_back(LonLat(pb));
      geometry["type"] = "LineString";
      geometry["coordinates"] = coords;
    }
    json::Value props = json::Value::MakeObject();
    props["id"] = "slam-" + std::to_string(s.id);
    props["kind"] = s.kind == ObservationKind::kPoint ? "point" : "line";
    props["class"] = s.landmark_class ? std::string(LandmarkClassName(*s.landmark_class)) : std::string("unknown");
    props["map_id"] = s.map_id ? json::Value(*s.map_id) : json::Value(nullptr);
    props["new"] = !s.map_id.has_value();
    props["observations"] = s.num_observations;
    props["sigma"] = std::sqrt(std::max(0.0, 0.5 * s.covariance.trace()));
    props["source"] = std::string(slam::MeasurementSourceName(s.first_source));
    if (s.sensor_id) props["sensor_id"] = *s.sensor_id;
    props["first_seen"] = s.first_seen.seconds;
    props["last_seen"] = s.last_seen.seconds;
    json::Value f = json::Value::MakeObject();
    f["type"] = "Feature";
    f["geometry"] = geometry;
    f["properties"] = props;
    features.push_back(f);
  }
  json::Value fc = json::Value::MakeObject();
  fc["type"] = "FeatureCollection";
  fc["features"] = features;
  return json::Serialize(fc, 1);
}

json::Value TimeDistribution(std::vector<double> ms) {
  json::Value v = json::Value::MakeObject();
  v["count"] = static_cast<int64_t>(ms.size());
  if (ms.empty()) return v;
  std::sort(ms.begin(), ms.end());
  auto q = [&](double p) { return ms[static_cast<size_t>(p * (ms.size() - 1))]; };
  v["median_ms"] = q(0.5);
  v["p90_ms"] = q(0.9);
  v["p99_ms"] = q(0.99);
  v["max_ms"] = ms.back();
  double sum = 0.0;
  for (double x : ms) sum += x;
  v["mean_ms"] = sum / ms.size();
  return v;
}

json::Value SummaryToJson(const slam::GraphLocalizerSummary& s) {
  json::Value v = json::Value::MakeObject();
  v["initialised_by"] = s.initialised_by;
  v["initialised_at"] = s.initialised_at ? json::Value(s.initialised_at->seconds) : json::Value(nullptr);
  v["updates"] = s.updates;
  v["nodes"] = s.nodes;
  v["solves"] = s.solves;
  v["solver_iterations"] = s.solver_iterations;
  v["marginalised_poses"] = s.marginalised_poses;
  v["reinitialisations"] = s.reinitialisations;
  v["gnss_far_fixes_map_supported"] = s.gnss_far_fixes_map_supported;
  v["observations"] = s.observations;
  v["observations_associated"] = s.observations_associated;
  v["observations_new_landmark"] = s.observations_new_landmark;
  v["observations_ambiguous"] = s.observations_ambiguous;
  v["observations_dropped"] = s.observations_dropped;
  v["identified_outliers"] = s.identified_outliers;
  v["gnss_fixes"] = s.gnss_fixes;
  v["map_associations"] = s.map_associations;
  v["map_ambiguous"] = s.map_ambiguous;
  v["map_rejected_inconsistent"] = s.map_rejected_inconsistent;
  if (s.radar_yaw_rate_bias_rad_per_m) v["radar_yaw_rate_bias_rad_per_m"] = *s.radar_yaw_rate_bias_rad_per_m;
  if (s.radar_side_bias_rad) v["radar_side_bias_rad"] = *s.radar_side_bias_rad;
  v["map_consensus_too_few"] = s.map_consensus_too_few;
  v["map_consensus_ambiguous"] = s.map_consensus_ambiguous;
  v["landmarks_forgotten"] = s.landmarks_forgotten;
  v["init_map_attempts"] = s.init_map_attempts;
  json::Value outcomes = json::Value::MakeObject();
  for (const auto& [name, n] : s.init_map_outcomes) outcomes[name] = n;
  v["init_map_outcomes"] = outcomes;
  v["init_map_best_inliers"] = s.init_map_best_inliers;
  return v;
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) return UnavailableError(path + ": cannot write");
  f << text;
  f.close();
  if (!f) return UnavailableError(path + ": write failed");
  return Status::Ok();
}

}  // namespace rl::app
