#include "localizer/io/stream_formats.h"

#include <cmath>

#include "localizer/io/field_codecs.h"

namespace rl::io {

using internal::AddEndpoints;
using internal::AddOptional;
using internal::ReadEndpoints;
using internal::ReadKind;
using internal::ReadNonNegative;
using internal::ReadSensor;
using internal::ReadTime;

std::string_view StreamFileName(Stream s) {
  switch (s) {
    case Stream::kRadar: return "radar.csv";
    case Stream::kWheel: return "wheel.csv";
    case Stream::kImu: return "imu.csv";
    case Stream::kGnss: return "gnss.csv";
    case Stream::kLandmarks: return "landmarks.csv";
    case Stream::kTruth: return "truth.csv";
    case Stream::kPoses: return "poses.csv";
    case Stream::kOdometry: return "odometry.csv";
    case Stream::kFeatures: return "features.csv";
  }
  return "";
}

std::string_view StreamName(Stream s) {
  std::string_view file = StreamFileName(s);
  return file.substr(0, file.size() - 4);
}

std::string_view RadarLabelName(RadarDetection::Label label) {
  switch (label) {
    case RadarDetection::Label::kStatic: return "static";
    case RadarDetection::Label::kMoving: return "moving";
    case RadarDetection::Label::kUnknown: return "";
  }
  return "";
}

std::string_view ObservationKindName(ObservationKind kind) {
  return kind == ObservationKind::kLine ? "line" : "point";
}

SensorTable::SensorTable(const DriveInfo& info) {
  for (const SensorInfo& s : info.sensors) sensors_.emplace_back(s.id, s.type);
}

Status SensorTable::Check(SensorId id, Stream stream) const {
  for (const auto& [sid, type] : sensors_) {
    if (sid != id) continue;
    bool fits = true;
    std::string_view expected;
    if (stream == Stream::kRadar) {
      fits = type == SensorType::kRadar;
      expected = "a radar";
    } else if (stream == Stream::kLandmarks) {
      // "Observations already extracted by a sensor (lidar, camera, or any other)": any sensor
      // that sees the surroundings; wheel, imu and gnss do not.
      fits = type != SensorType::kWheel && type != SensorType::kImu && type != SensorType::kGnss;
      expected = "a sensor that observes landmarks";
    }
    if (!fits) {
      return InvalidArgumentError("sensor " + std::to_string(id.value()) + " is a " +
                                  std::string(SensorTypeName(type)) + ", not " +
                                  std::string(expected));
    }
    return Status::Ok();
  }
  return NotFoundError("sensor " + std::to_string(id.value()) + " is not in drive.json");
}

// ---- radar.csv: t, sensor, range, azimuth, doppler [, rcs, label]

const CsvColumns& RadarCsv::Columns() {
  static const CsvColumns c{{"t", "sensor", "range", "azimuth", "doppler"}, {"rcs", "label"}};
  return c;
}

Status RadarCsv::Parse(const CsvReader& r, const SensorTable& sensors, RadarRow* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(ReadSensor(r, 1, sensors, Stream::kRadar, &out->sensor));
  RadarDetection& d = out->detection;
  RL_RETURN_IF_ERROR(r.RequiredDouble(2, &d.range_m));
  if (d.range_m < 0.0) return r.FieldError(2, ShortestDouble(d.range_m) + " is negative");
  RL_RETURN_IF_ERROR(r.RequiredDouble(3, &d.azimuth_rad));
  RL_RETURN_IF_ERROR(r.RequiredDouble(4, &d.doppler_mps));
  RL_RETURN_IF_ERROR(r.OptionalDouble(5, &d.rcs_dbsm));
  const std::string_view label = r.Field(6);
  if (label.empty()) {
    d.label = RadarDetection::Label::kUnknown;
  } else if (label == "static") {
    d.label = RadarDetection::Label::kStatic;
  } else if (label == "moving") {
    d.label = RadarDetection::Label::kMoving;
  } else {
    return r.FieldError(6, "'" + std::string(label) + "' is not a label (static, moving)");
  }
  return Status::Ok();
}

Status RadarCsv::Format(const RadarRow& row, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(row.t.seconds);
  w->AddInt(row.sensor.value());
  w->AddDouble(row.detection.range_m);
  w->AddDouble(row.detection.azimuth_rad);
  w->AddDouble(row.detection.doppler_mps);
  AddOptional(row.detection.rcs_dbsm, mask[0], w);
  if (mask[1]) w->AddText(RadarLabelName(row.detection.label));
  return Status::Ok();
}

// ---- wheel.csv: t, speed [, yaw_rate]

const CsvColumns& WheelCsv::Columns() {
  static const CsvColumns c{{"t", "speed"}, {"yaw_rate"}};
  return c;
}

Status WheelCsv::Parse(const CsvReader& r, const SensorTable&, WheelSample* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(r.RequiredDouble(1, &out->speed_mps));
  return r.OptionalDouble(2, &out->yaw_rate_radps);
}

Status WheelCsv::Format(const WheelSample& s, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(s.t.seconds);
  w->AddDouble(s.speed_mps);
  AddOptional(s.yaw_rate_radps, mask[0], w);
  return Status::Ok();
}

// ---- imu.csv: t, yaw_rate [, ax, ay]

const CsvColumns& ImuCsv::Columns() {
  static const CsvColumns c{{"t", "yaw_rate"}, {"ax", "ay"}};
  return c;
}

Status ImuCsv::Parse(const CsvReader& r, const SensorTable&, ImuSample* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(r.RequiredDouble(1, &out->yaw_rate_radps));
  RL_RETURN_IF_ERROR(r.OptionalDouble(2, &out->ax_mps2));
  return r.OptionalDouble(3, &out->ay_mps2);
}

Status ImuCsv::Format(const ImuSample& s, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(s.t.seconds);
  w->AddDouble(s.yaw_rate_radps);
  AddOptional(s.ax_mps2, mask[0], w);
  AddOptional(s.ay_mps2, mask[1], w);
  return Status::Ok();
}

// ---- gnss.csv: t, lat, lon [, sigma_h]

const CsvColumns& GnssCsv::Columns() {
  static const CsvColumns c{{"t", "lat", "lon"}, {"sigma_h"}};
  return c;
}

Status GnssCsv::Parse(const CsvReader& r, const SensorTable&, GnssFix* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(r.RequiredDouble(1, &out->position.lat_deg));
  if (std::abs(out->position.lat_deg) > 90.0) return r.FieldError(1, "latitude beyond +-90");
  RL_RETURN_IF_ERROR(r.RequiredDouble(2, &out->position.lon_deg));
  if (std::abs(out->position.lon_deg) > 180.0) return r.FieldError(2, "longitude beyond +-180");
  return ReadNonNegative(r, 3, &out->sigma_h_m);
}

Status GnssCsv::Format(const GnssFix& f, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(f.t.seconds);
  w->AddDouble(f.position.lat_deg);
  w->AddDouble(f.position.lon_deg);
  AddOptional(f.sigma_h_m, mask[0], w);
  return Status::Ok();
}

// ---- landmarks.csv: t, sensor, kind, x0, y0 [, x1, y1, sigma, class, id]

const CsvColumns& LandmarksCsv::Columns() {
  static const CsvColumns c{{"t", "sensor", "kind", "x0", "y0"},
                            {"x1", "y1", "sigma", "class", "id"}};
  return c;
}

Status LandmarksCsv::Parse(const CsvReader& r, const SensorTable& sensors,
                           LandmarkObservation* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(ReadSensor(r, 1, sensors, Stream::kLandmarks, &out->sensor));
  RL_RETURN_IF_ERROR(ReadKind(r, 2, &out->kind));
  RL_RETURN_IF_ERROR(
      ReadEndpoints(r, 3, 5, out->kind, &out->p0_in_vehicle, &out->p1_in_vehicle));
  RL_RETURN_IF_ERROR(ReadNonNegative(r, 7, &out->sigma_m));
  const std::string_view cls = r.Field(8);
  out->landmark_class.reset();
  if (!cls.empty()) {
    out->landmark_class = ParseLandmarkClass(cls);
    if (!out->landmark_class) {
      std::string names;
      for (LandmarkClass c : AllLandmarkClasses()) {
        names += (names.empty() ? "" : ", ") + std::string(LandmarkClassName(c));
      }
      return r.FieldError(8, "'" + std::string(cls) + "' is not a class (" + names + ")");
    }
  }
  const std::string_view id = r.Field(9);
  out->id = id.empty() ? std::nullopt : std::optional<std::string>(std::string(id));
  return Status::Ok();
}

Status LandmarksCsv::Format(const LandmarkObservation& o, const OptionalColumnMask& mask,
                          CsvWriter* w) {
  w->AddDouble(o.t.seconds);
  w->AddInt(o.sensor.value());
  w->AddText(ObservationKindName(o.kind));
  RL_RETURN_IF_ERROR(AddEndpoints(o.kind, o.p0_in_vehicle, o.p1_in_vehicle, mask, 0, w));
  AddOptional(o.sigma_m, mask[2], w);
  if (mask[3]) w->AddText(o.landmark_class ? LandmarkClassName(*o.landmark_class) : "");
  if (mask[4]) w->AddText(o.id.value_or(""));
  return Status::Ok();
}

// ---- truth.csv: t, east, north, yaw [, vx, vy, yaw_rate]

const CsvColumns& TruthCsv::Columns() {
  static const CsvColumns c{{"t", "east", "north", "yaw"}, {"vx", "vy", "yaw_rate"}};
  return c;
}

Status TruthCsv::Parse(const CsvReader& r, const SensorTable&, TruthSample* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  double east = 0.0, north = 0.0, yaw = 0.0;
  RL_RETURN_IF_ERROR(r.RequiredDouble(1, &east));
  RL_RETURN_IF_ERROR(r.RequiredDouble(2, &north));
  RL_RETURN_IF_ERROR(r.RequiredDouble(3, &yaw));
  out->T_map_vehicle = SE2(east, north, yaw);
  RL_RETURN_IF_ERROR(r.OptionalDouble(4, &out->vx_mps));
  RL_RETURN_IF_ERROR(r.OptionalDouble(5, &out->vy_mps));
  return r.OptionalDouble(6, &out->yaw_rate_radps);
}

Status TruthCsv::Format(const TruthSample& s, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(s.t.seconds);
  w->AddDouble(s.T_map_vehicle.x());
  w->AddDouble(s.T_map_vehicle.y());
  w->AddDouble(s.T_map_vehicle.yaw());
  AddOptional(s.vx_mps, mask[0], w);
  AddOptional(s.vy_mps, mask[1], w);
  AddOptional(s.yaw_rate_radps, mask[2], w);
  return Status::Ok();
}

}  // namespace rl::io
