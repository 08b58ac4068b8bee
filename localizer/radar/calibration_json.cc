#include "localizer/radar/calibration_json.h"

#include <cmath>

namespace rl::radar {

namespace {
constexpr const char* kFormat = "rl-radar-calibration/1";
}

json::Value CalibrationToJson(const Calibration& calibration) {
  json::Value root = json::Value::MakeObject();
  root["format"] = kFormat;
  root["reference"] = calibration.reference;
  json::Value sensors = json::Value::MakeArray();
  for (const auto& c : calibration.sensors) {
    json::Value s = json::Value::MakeObject();
    s["id"] = static_cast<int>(c.sensor.id.value());
    s["x"] = c.sensor.x_m;
    s["y"] = c.sensor.y_m;
    s["yaw"] = c.sensor.yaw_rad;
    s["alpha_doppler"] = c.sensor.alpha_doppler;
    s["alpha_azimuth"] = c.sensor.alpha_azimuth;
    s["time_offset_s"] = c.sensor.time_offset_s;
    json::Value est = json::Value::MakeArray();
    if (c.yaw_estimated) est.push_back("yaw");
    if (c.position_estimated) est.push_back("position");
    if (c.alpha_doppler_estimated) est.push_back("alpha_doppler");
    if (c.alpha_azimuth_estimated) est.push_back("alpha_azimuth");
    s["estimated"] = std::move(est);
    s["num_detections"] = c.num_detections;
    s["residual_rms_mps"] = c.residual_rms_mps;
    sensors.push_back(std::move(s));
  }
  root["sensors"] = std::move(sensors);
  return root;
}

std::string CalibrationToJsonText(const Calibration& calibration) {
  return json::Serialize(CalibrationToJson(calibration), 2) + "\n";
}

StatusOr<Calibration> CalibrationFromJson(const json::Value& value) {
  if (!value.is_object()) return InvalidArgumentError("calibration: top level is not an object");
  const json::Value* format = value.Find("format");
  if (format == nullptr || !format->is_string() || format->as_string() != kFormat) {
    return InvalidArgumentError(std::string("calibration: format must be \"") + kFormat + "\"");
  }
  Calibration cal;
  if (const json::Value* ref = value.Find("reference"); ref != nullptr && ref->is_string()) {
    cal.reference = ref->as_string();
  }
  const json::Value* sensors = value.Find("sensors");
  if (sensors == nullptr || !sensors->is_array()) {
    return InvalidArgumentError("calibration: sensors must be an array");
  }
  for (size_t i = 0; i < sensors->as_array().size(); ++i) {
    const json::Value& s = sensors->as_array()[i];
    const std::string where = "calibration: sensors[" + std::to_string(i) + "]";
    if (!s.is_object()) return InvalidArgumentError(where + " is not an object");
    SensorCalibration c;
    auto number = [&](const char* key, double* out, bool required) -> Status {
      const json::Value* v = s.Find(key);
      if (v == nullptr) {
        return required ? InvalidArgumentError(where + "." + key + " is missing") : Status::Ok();
      }
      if (!v->is_number() || !std::isfinite(v->as_number())) {
        return InvalidArgumentError(where + "." + key + " must be a finite number");
      }
      *out = v->as_number();
      return Status::Ok();
    };
    double id = 0.0;
    RL_RETURN_IF_ERROR(number("id", &id, true));
    if (id != std::floor(id) || std::abs(id) > 2e9) {
      return InvalidArgumentError(where + ".id must be an integer");
    }
    c.sensor.id = SensorId(static_cast<int32_t>(id));
    RL_RETURN_IF_ERROR(number("x", &c.sensor.x_m, true));
    RL_RETURN_IF_ERROR(number("y", &c.sensor.y_m, true));
    RL_RETURN_IF_ERROR(number("yaw", &c.sensor.yaw_rad, true));
    RL_RETURN_IF_ERROR(number("alpha_doppler", &c.sensor.alpha_doppler, false));
    RL_RETURN_IF_ERROR(number("alpha_azimuth", &c.sensor.alpha_azimuth, false));
    RL_RETURN_IF_ERROR(number("time_offset_s", &c.sensor.time_offset_s, false));
    if (std::abs(c.sensor.time_offset_s) > 10.0) {
      return InvalidArgumentError(where + ".time_offset_s must be within +-10 s");
    }
    if (!(c.sensor.alpha_doppler > 0.0) || !(c.sensor.alpha_azimuth > 0.0)) {
      return InvalidArgumentError(where + ": alpha_doppler and alpha_azimuth must be > 0");
    }
    double num = 0.0, rms = 0.0;
    RL_RETURN_IF_ERROR(number("num_detections", &num, false));
    RL_RETURN_IF_ERROR(number("residual_rms_mps", &rms, false));
    c.num_detections = static_cast<int>(num);
    c.residual_rms_mps = rms;
    if (const json::Value* est = s.Find("estimated"); est != nullptr && est->is_array()) {
      for (const auto& e : est->as_array()) {
        if (!e.is_string()) continue;
        c.yaw_estimated |= e.as_string() == "yaw";
        c.position_estimated |= e.as_string() == "position";
        c.alpha_doppler_estimated |= e.as_string() == "alpha_doppler";
        c.alpha_azimuth_estimated |= e.as_string() == "alpha_azimuth";
      }
    }
    for (const auto& other : cal.sensors) {
      if (other.sensor.id == c.sensor.id) {
        return InvalidArgumentError(where + ".id " + std::to_string(c.sensor.id.value()) +
                                    " appears twice");
      }
    }
    cal.sensors.push_back(c);
  }
  return cal;
}

StatusOr<Calibration> CalibrationFromJsonText(std::string_view text) {
  auto parsed = json::Parse(text);
  if (!parsed.ok()) return parsed.status().WithContext("calibration");
  return CalibrationFromJson(*parsed);
}

}  // namespace rl::radar
