#include "localizer/io/drive_info_io.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace rl::io {
namespace {

constexpr std::string_view kFormat = "rl-drive/1";

// Member checks; `where` is the path of the enclosing object ("", "origin", "sensors[2] (id 3)").
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  Status Error(const std::string& where, const std::string& message) const {
    return InvalidArgumentError(file_ + ": " + (where.empty() ? "" : where + ": ") + message);
  }

  Status Number(const json::Value& obj, const std::string& where, std::string_view key,
                std::optional<double>* out) const {
    out->reset();
    const json::Value* v = obj.Find(key);
    if (v == nullptr) return Status::Ok();
    if (!v->is_number() || !std::isfinite(v->as_number())) {
      return Error(where, "'" + std::string(key) + "' is a " + json::TypeName(v->type()) +
                              ", expected a number");
    }
    *out = v->as_number();
    return Status::Ok();
  }

  Status RequiredNumber(const json::Value& obj, const std::string& where, std::string_view key,
                        double* out) const {
    std::optional<double> v;
    RL_RETURN_IF_ERROR(Number(obj, where, key, &v));
    if (!v) return Error(where, "missing member '" + std::string(key) + "'");
    *out = *v;
    return Status::Ok();
  }

  Status Positive(const json::Value& obj, const std::string& where, std::string_view key,
                  std::optional<double>* out) const {
    RL_RETURN_IF_ERROR(Number(obj, where, key, out));
    if (*out && !(**out > 0.0)) {
      return Error(where, "'" + std::string(key) + "' must be positive, not " +
                              json::Serialize(json::Value(**out)));
    }
    return Status::Ok();
  }

  Status String(const json::Value& obj, const std::string& where, std::string_view key,
                std::optional<std::string>* out) const {
    out->reset();
    const json::Value* v = obj.Find(key);
    if (v == nullptr) return Status::Ok();
    if (!v->is_string()) {
      return Error(where, "'" + std::string(key) + "' is a " + json::TypeName(v->type()) +
                              ", expected a string");
    }
    *out = v->as_string();
    return Status::Ok();
  }

 private:
  std::string file_;
};

std::string SensorTypeList() {
  std::string list;
  for (SensorType t : {SensorType::kRadar, SensorType::kLidar, SensorType::kCamera,
                       SensorType::kGnss, SensorType::kWheel, SensorType::kImu}) {
    list += (list.empty() ? "" : ", ") + std::string(SensorTypeName(t));
  }
  return list;
}

Status ParseSensor(const Checker& c, const json::Value& v, size_t index, SensorInfo* s) {
  std::string where = "sensors[" + std::to_string(index) + "]";
  if (!v.is_object()) return c.Error(where, "is a " + std::string(json::TypeName(v.type())) +
                                                ", expected an object");
  double id = 0.0;
  RL_RETURN_IF_ERROR(c.RequiredNumber(v, where, "id", &id));
  if (id != std::floor(id) || id < std::numeric_limits<int32_t>::min() ||
      id > std::numeric_limits<int32_t>::max()) {
    return c.Error(where, "'id' must be an integer, not " + json::Serialize(json::Value(id)));
  }
  s->id = SensorId(static_cast<int32_t>(id));
  where += " (id " + std::to_string(s->id.value()) + ")";

  std::optional<std::string> type;
  RL_RETURN_IF_ERROR(c.String(v, where, "type", &type));
  if (!type) return c.Error(where, "missing member 'type'");
  const std::optional<SensorType> parsed = ParseSensorType(*type);
  if (!parsed) {
    return c.Error(where, "'" + *type + "' is not a sensor type (" + SensorTypeList() + ")");
  }
  s->type = *parsed;
  s->type_name = *type;

  std::optional<double> x, y, yaw;
  RL_RETURN_IF_ERROR(c.Number(v, where, "x", &x));
  RL_RETURN_IF_ERROR(c.Number(v, where, "y", &y));
  RL_RETURN_IF_ERROR(c.Number(v, where, "yaw", &yaw));
  s->T_vehicle_sensor = SE2(x.value_or(0.0), y.value_or(0.0), yaw.value_or(0.0));
  RL_RETURN_IF_ERROR(c.Positive(v, where, "fov_rad", &s->fov_rad));
  if (s->fov_rad && *s->fov_rad > 2.0 * M_PI + 1e-9) {
    return c.Error(where, "'fov_rad' is more than 2 pi");
  }
  RL_RETURN_IF_ERROR(c.Positive(v, where, "max_range_m", &s->max_range_m));
  RL_RETURN_IF_ERROR(c.Positive(v, where, "sigma_range_m", &s->sigma_range_m));
  RL_RETURN_IF_ERROR(c.Positive(v, where, "sigma_azimuth_rad", &s->sigma_azimuth_rad));
  RL_RETURN_IF_ERROR(c.Positive(v, where, "sigma_doppler_mps", &s->sigma_doppler_mps));
  return Status::Ok();
}

}  // namespace

StatusOr<DriveInfo> ParseDriveInfo(std::string_view json_text, const std::string& file_name) {
  const Checker c(file_name);
  StatusOr<json::Value> doc = json::Parse(json_text);
  if (!doc.ok()) return doc.status().WithContext(file_name);
  const json::Value& root = *doc;
  if (!root.is_object()) return c.Error("", "the document is not a JSON object");

  DriveInfo info;
  std::optional<std::string> format;
  RL_RETURN_IF_ERROR(c.String(root, "", "format", &format));
  if (!format) return c.Error("", "missing member 'format' (expected \"rl-drive/1\")");
  if (*format != kFormat) {
    return c.Error("", "format '" + *format + "' is not supported (expected 'rl-drive/1')");
  }
  info.format = *format;

  std::optional<std::string> name;
  RL_RETURN_IF_ERROR(c.String(root, "", "name", &name));
  info.name = name.value_or("");

  const json::Value* origin = root.Find("origin");
  if (origin == nullptr) return c.Error("", "missing member 'origin'");
  if (!origin->is_object()) return c.Error("origin", "expected an object with 'lat' and 'lon'");
  RL_RETURN_IF_ERROR(c.RequiredNumber(*origin, "origin", "lat", &info.origin.lat_deg));
  RL_RETURN_IF_ERROR(c.RequiredNumber(*origin, "origin", "lon", &info.origin.lon_deg));
  const Status valid_origin = ValidateLatLon(info.origin);
  if (!valid_origin.ok()) return c.Error("origin", valid_origin.message());

  if (const json::Value* vehicle = root.Find("vehicle"); vehicle != nullptr) {
    if (!vehicle->is_object()) return c.Error("vehicle", "expected an object");
    std::optional<std::string> kind;
    RL_RETURN_IF_ERROR(c.String(*vehicle, "vehicle", "kind", &kind));
    if (kind) info.vehicle.kind = *kind;
    RL_RETURN_IF_ERROR(c.Positive(*vehicle, "vehicle", "wheelbase_m", &info.vehicle.wheelbase_m));
  }

  const json::Value* sensors = root.Find("sensors");
  if (sensors == nullptr) return c.Error("", "missing member 'sensors'");
  if (!sensors->is_array()) return c.Error("sensors", "expected an array");
  for (size_t i = 0; i < sensors->as_array().size(); ++i) {
    SensorInfo s;
    RL_RETURN_IF_ERROR(ParseSensor(c, sensors->as_array()[i], i, &s));
    for (size_t j = 0; j < info.sensors.size(); ++j) {
      if (info.sensors[j].id == s.id) {
        return c.Error("sensors[" + std::to_string(i) + "]",
                       "id " + std::to_string(s.id.value()) + " is already used by sensors[" +
                           std::to_string(j) + "] (sensor ids must be unique)");
      }
    }
    info.sensors.push_back(std::move(s));
  }

  RL_RETURN_IF_ERROR(c.String(root, "", "map", &info.map));
  if (info.map && (info.map->empty() || info.map->front() == '/')) {
    return c.Error("", "'map' must be a relative path, not '" + *info.map + "'");
  }
  return info;
}

json::Value DriveInfoToJson(const DriveInfo& info) {
  json::Value root = json::Value::MakeObject();
  root["format"] = info.format;
  root["name"] = info.name;
  root["origin"]["lat"] = info.origin.lat_deg;
  root["origin"]["lon"] = info.origin.lon_deg;
  root["vehicle"]["kind"] = info.vehicle.kind;
  if (info.vehicle.wheelbase_m) root["vehicle"]["wheelbase_m"] = *info.vehicle.wheelbase_m;
  root["sensors"] = json::Value::MakeArray();
  for (const SensorInfo& s : info.sensors) {
    json::Value v = json::Value::MakeObject();
    v["id"] = static_cast<int64_t>(s.id.value());
    v["type"] = std::string(SensorTypeName(s.type));
    // Wheel and IMU have no mounting in the spec's example; write one only where it says something.
    const bool mounted = s.type != SensorType::kWheel && s.type != SensorType::kImu;
    const SE2& T = s.T_vehicle_sensor;
    if (mounted || T.x() != 0.0 || T.y() != 0.0 || T.yaw() != 0.0) {
      v["x"] = T.x();
      v["y"] = T.y();
      v["yaw"] = T.yaw();
    }
    if (s.fov_rad) v["fov_rad"] = *s.fov_rad;
    if (s.max_range_m) v["max_range_m"] = *s.max_range_m;
    if (s.sigma_range_m) v["sigma_range_m"] = *s.sigma_range_m;
    if (s.sigma_azimuth_rad) v["sigma_azimuth_rad"] = *s.sigma_azimuth_rad;
    if (s.sigma_doppler_mps) v["sigma_doppler_mps"] = *s.sigma_doppler_mps;
    root["sensors"].push_back(std::move(v));
  }
  if (info.map) root["map"] = *info.map;
  return root;
}

StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return DataLossError(path + ": read error");
  return text.str();
}

Status WriteTextFile(const std::string& path, std::string_view text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    return PermissionDeniedError(path + ": cannot create: " + std::strerror(errno));
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !written) return DataLossError(path + ": write failed");
  return Status::Ok();
}

StatusOr<DriveInfo> ReadDriveInfo(const std::string& drive_dir) {
  const std::string path = drive_dir + "/drive.json";
  RL_ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path));
  return ParseDriveInfo(text, path);
}

Status WriteDriveInfo(const std::string& drive_dir, const DriveInfo& info) {
  const std::string path = drive_dir + "/drive.json";
  const std::string text = json::Serialize(DriveInfoToJson(info), 2) + "\n";
  // The same checks as reading, so that what is written can be read.
  const StatusOr<DriveInfo> check = ParseDriveInfo(text, path);
  if (!check.ok()) return check.status().WithContext("cannot write");
  return WriteTextFile(path, text);
}

}  // namespace rl::io
