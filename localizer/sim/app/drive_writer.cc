#include "localizer/sim/app/drive_writer.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include "common/geodesy.h"
#include "common/landmark_map.h"
#include "localizer/io/drive_log.h"

namespace rl::sim {
namespace {

// Rounds to a multiple of q (a power of ten): scaling by the exact integer 1/q keeps the result
// the double nearest to the decimal, so the files print it short.
double Round(double v, double q) {
  const double inv = std::round(1.0 / q);
  return std::round(v * inv) / inv;
}

json::Value Position(const LatLon& p) {
  json::Value a = json::Value::MakeArray();
  a.push_back(Round(p.lon_deg, 1e-9));
  a.push_back(Round(p.lat_deg, 1e-9));
  return a;
}

StatusOr<std::vector<LatLon>> ToLatLon(const Projection& proj, const std::vector<Eigen::Vector2d>& pts) {
  std::vector<LatLon> out;
  for (const auto& p : pts) {
    RL_ASSIGN_OR_RETURN(LatLon q, proj.Inverse(p));
    out.push_back(q);
  }
  return out;
}

json::Value Feature(const std::vector<LatLon>& geometry, bool closed, json::Value properties) {
  json::Value f = json::Value::MakeObject();
  f["type"] = "Feature";
  f["properties"] = std::move(properties);
  json::Value g = json::Value::MakeObject();
  json::Value coords = json::Value::MakeArray();
  if (geometry.size() == 1) {
    g["type"] = "Point";
    coords = Position(geometry[0]);
  } else {
    for (const auto& p : geometry) coords.push_back(Position(p));
    if (closed) {
      coords.push_back(Position(geometry[0]));
      json::Value ring = json::Value::MakeArray();
      ring.push_back(coords);
      coords = ring;
    }
    g["type"] = closed ? "Polygon" : "LineString";
  }
  g["coordinates"] = coords;
  f["geometry"] = g;
  return f;
}

StatusOr<std::string> PriorMapGeoJson(const SimulatedDrive& drive, const Projection& proj) {
  LandmarkMap map;
  for (const auto& lm : drive.prior_map.map) {
    MapFeature f;
    f.id = lm.id;
    f.landmark_class = lm.landmark_class;
    RL_ASSIGN_OR_RETURN(f.geometry, ToLatLon(proj, lm.points_m));
    for (auto& p : f.geometry) p = {Round(p.lat_deg, 1e-9), Round(p.lon_deg, 1e-9)};
    f.sigma_m = lm.sigma_m;
    f.properties["id"] = lm.id;
    f.properties["class"] = std::string(LandmarkClassName(lm.landmark_class));
    f.properties["sigma"] = lm.sigma_m;
    map.features.push_back(std::move(f));
  }
  return LandmarkMapToGeoJson(map, -1);
}

StatusOr<std::string> WorldGeoJson(const SimulatedDrive& drive, const Projection& proj) {
  const World& w = drive.world;
  json::Value features = json::Value::MakeArray();
  size_t k = 0;
  auto landmark_props = [&](const std::string& id, LandmarkClass c) {
    json::Value p = json::Value::MakeObject();
    p["id"] = id;
    p["class"] = std::string(LandmarkClassName(c));
    const auto& st = drive.prior_map.status[k++];
    p["in_prior_map"] = st.in_map;
    p["moved_after_survey"] = st.moved;
    return p;
  };
  for (const auto& p : w.points) {
    RL_ASSIGN_OR_RETURN(auto g, ToLatLon(proj, {p.position_m}));
    features.push_back(Feature(g, false, landmark_props(p.id, p.landmark_class)));
  }
  for (const auto& l : w.lines) {
    RL_ASSIGN_OR_RETURN(auto g, ToLatLon(proj, l.points_m));
    features.push_back(Feature(g, false, landmark_props(l.id, l.landmark_class)));
  }
  for (const auto& b : w.boxes) {
    RL_ASSIGN_OR_RETURN(auto g, ToLatLon(proj, BoxCorners(b.T_map_box, b.length_m, b.width_m)));
    json::Value p = json::Value::MakeObject();
    p["id"] = b.id;
    p["object"] = b.kind;
    p["landmark"] = false;
    p["length_m"] = b.length_m;
    p["width_m"] = b.width_m;
    features.push_back(Feature(g, true, p));
  }
  json::Value doc = json::Value::MakeObject();
  doc["type"] = "FeatureCollection";
  doc["description"] =
      "True world of the simulated drive: landmarks (class, in_prior_map, moved_after_survey) and "
      "non-map objects (object, landmark=false). Landmarks gone from the world are in map.geojson only.";
  doc["features"] = features;
  return json::Serialize(doc, -1);
}

json::Value CalibrationJson(const SimulatedDrive& drive) {
  json::Value doc = json::Value::MakeObject();
  // The calibration file format of localizer/radar (rl-radar-calibration/1), so that an estimate
  // and the truth compare member by member; the *_error members are extra.
  doc["format"] = "rl-radar-calibration/1";
  doc["reference"] = "simulator truth";
  doc["model"] =
      "theta = yaw + alpha_azimuth * azimuth (vehicle frame); -alpha_doppler * doppler = cos(theta) (vx - "
      "yaw_rate y) + sin(theta) (vy + yaw_rate x) for static targets, at the true x, y, yaw";
  json::Value sensors = json::Value::MakeArray();
  for (const auto& c : drive.true_calibration) {
    const SensorInfo* nominal = drive.info.FindSensor(c.sensor);
    json::Value s = json::Value::MakeObject();
    s["id"] = static_cast<int>(c.sensor.value());
    s["x"] = c.T_vehicle_sensor.x();
    s["y"] = c.T_vehicle_sensor.y();
    s["yaw"] = c.T_vehicle_sensor.yaw();
    s["alpha_doppler"] = c.doppler_scale;
    s["alpha_azimuth"] = c.azimuth_scale;
    if (nominal != nullptr) {
      s["yaw_error_rad"] = WrapAngle(c.T_vehicle_sensor.yaw() - nominal->T_vehicle_sensor.yaw());
      s["x_error_m"] = c.T_vehicle_sensor.x() - nominal->T_vehicle_sensor.x();
      s["y_error_m"] = c.T_vehicle_sensor.y() - nominal->T_vehicle_sensor.y();
    }
    sensors.push_back(s);
  }
  doc["sensors"] = sensors;
  return doc;
}

}  // namespace

Status WriteSimulatedDrive(const std::string& dir, const SimulatedDrive& drive, const json::Value& provenance) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return UnavailableError(dir + ": cannot create the folder: " + ec.message());
  RL_ASSIGN_OR_RETURN(auto proj, Projection::LocalTransverseMercator(drive.info.origin));
  auto at = [&](const char* file) { return (std::filesystem::path(dir) / file).string(); };
  RL_RETURN_IF_ERROR(io::WriteDriveInfo(dir, drive.info));
  RL_RETURN_IF_ERROR(io::WriteAllRadarScans(at("radar.csv"), drive.radar));
  RL_RETURN_IF_ERROR(io::WriteAllWheel(at("wheel.csv"), drive.wheel));
  RL_RETURN_IF_ERROR(io::WriteAllImu(at("imu.csv"), drive.imu));
  std::vector<GnssFix> fixes;
  for (const auto& f : drive.gnss) {
    RL_ASSIGN_OR_RETURN(LatLon p, proj->Inverse(f.position_m));
    fixes.push_back({Timestamp(f.t_s), {Round(p.lat_deg, 1e-9), Round(p.lon_deg, 1e-9)}, f.sigma_h_m});
  }
  RL_RETURN_IF_ERROR(io::WriteAllGnss(at("gnss.csv"), fixes));
  RL_RETURN_IF_ERROR(io::WriteAllLandmarks(at("landmarks.csv"), drive.landmarks));
  RL_RETURN_IF_ERROR(io::WriteAllTruth(at("truth.csv"), drive.truth));
  RL_ASSIGN_OR_RETURN(const std::string map_text, PriorMapGeoJson(drive, *proj));
  RL_RETURN_IF_ERROR(io::WriteTextFile(at("map.geojson"), map_text));
  RL_ASSIGN_OR_RETURN(const std::string world_text, WorldGeoJson(drive, *proj));
  RL_RETURN_IF_ERROR(io::WriteTextFile(at("world.geojson"), world_text));
  RL_RETURN_IF_ERROR(io::WriteTextFile(at("truth_calibration.json"), json::Serialize(CalibrationJson(drive), 2) + "\n"));
  RL_RETURN_IF_ERROR(io::WriteTextFile(at("sim.json"), json::Serialize(provenance, 2) + "\n"));
  return Status::Ok();
}

}  // namespace rl::sim
