#include "localizer/io/drive_validation.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "common/landmark_map.h"
#include "localizer/io/drive_log.h"

namespace rl::io {
namespace {

void AddTime(StreamSummary* s, double t) {
  s->first_t = s->first_t ? std::min(*s->first_t, t) : t;
  s->last_t = s->last_t ? std::max(*s->last_t, t) : t;
}

SensorCounts* CountsOf(StreamSummary* s, SensorId id, double t) {
  for (SensorCounts& c : s->sensors) {
    if (c.sensor == id) return &c;
  }
  s->sensors.push_back({id, 0, 0, t, t});
  return &s->sensors.back();
}

void ReadRadar(const DriveLog& log, StreamSummary* s) {
  StatusOr<RadarScanReader> reader = log.OpenRadar();
  if (!reader.ok()) {
    s->error = reader.status();
    return;
  }
  s->optional_columns = reader->PresentOptionalColumns();
  RadarScan scan;
  while (true) {
    StatusOr<bool> more = reader->Next(&scan);
    if (!more.ok()) {
      s->error = more.status();
      return;
    }
    if (!*more) return;
    const auto n = static_cast<int64_t>(scan.detections.size());
    s->rows += n;
    ++s->scans;
    AddTime(s, scan.t.seconds);
    SensorCounts* c = CountsOf(s, scan.sensor, scan.t.seconds);
    c->rows += n;
    ++c->scans;
    c->first_t = std::min(c->first_t, scan.t.seconds);
    c->last_t = std::max(c->last_t, scan.t.seconds);
  }
}

template <typename Traits>
void ReadStream(const DriveLog& log, StreamSummary* s) {
  StatusOr<StreamReader<Traits>> reader =
      StreamReader<Traits>::Open(log.PathOf(Traits::kStream), SensorTable(log.info()));
  if (!reader.ok()) {
    s->error = reader.status();
    return;
  }
  s->optional_columns = reader->PresentOptionalColumns();
  typename Traits::Record record;
  while (true) {
    StatusOr<bool> more = reader->Next(&record);
    if (!more.ok()) {
      s->error = more.status();
      return;
    }
    if (!*more) return;
    ++s->rows;
    AddTime(s, record.t.seconds);
    if constexpr (std::is_same_v<typename Traits::Record, LandmarkObservation>) {
      SensorCounts* c = CountsOf(s, record.sensor, record.t.seconds);
      ++c->rows;
      c->first_t = std::min(c->first_t, record.t.seconds);
      c->last_t = std::max(c->last_t, record.t.seconds);
    }
  }
}

void ReadMap(const std::string& path, DriveValidation* v) {
  StatusOr<std::string> text = ReadTextFile(path);
  if (!text.ok()) {
    v->errors.push_back(text.status().WithContext("map named in drive.json"));
    return;
  }
  std::vector<SkippedFeature> skipped;
  StatusOr<LandmarkMap> map = ParseLandmarkMapGeoJson(*text, &skipped);
  if (!map.ok()) {
    v->errors.push_back(map.status().WithContext(path));
    return;
  }
  v->map_features = static_cast<int64_t>(map->features.size());
  v->map_skipped_features = static_cast<int64_t>(skipped.size());
}

std::string Fixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  return buf;
}

std::string Pad(std::string s, size_t width) {
  if (s.size() < width) s.insert(0, width - s.size(), ' ');
  return s;
}

std::string PadRight(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

}  // namespace

std::optional<double> DriveValidation::first_t() const {
  std::optional<double> t;
  for (const StreamSummary& s : streams) {
    if (s.first_t) t = t ? std::min(*t, *s.first_t) : *s.first_t;
  }
  return t;
}

std::optional<double> DriveValidation::last_t() const {
  std::optional<double> t;
  for (const StreamSummary& s : streams) {
    if (s.last_t) t = t ? std::max(*t, *s.last_t) : *s.last_t;
  }
  return t;
}

DriveValidation ValidateDrive(const std::string& dir) {
  DriveValidation v;
  v.dir = dir;
  StatusOr<DriveLog> log = DriveLog::Open(dir);
  if (!log.ok()) {
    v.errors.push_back(log.status());
    return v;
  }
  v.info = log->info();
  for (const Stream stream : kAllStreams) {
    StreamSummary s;
    s.stream = stream;
    s.present = log->Has(stream);
    if (s.present) {
      switch (stream) {
        case Stream::kRadar: ReadRadar(*log, &s); break;
        case Stream::kWheel: ReadStream<WheelCsv>(*log, &s); break;
        case Stream::kImu: ReadStream<ImuCsv>(*log, &s); break;
        case Stream::kGnss: ReadStream<GnssCsv>(*log, &s); break;
        case Stream::kLandmarks: ReadStream<LandmarksCsv>(*log, &s); break;
        case Stream::kTruth: ReadStream<TruthCsv>(*log, &s); break;
        case Stream::kPoses: ReadStream<PosesCsv>(*log, &s); break;
        case Stream::kOdometry: ReadStream<OdometryCsv>(*log, &s); break;
        case Stream::kFeatures: ReadStream<FeaturesCsv>(*log, &s); break;
      }
      if (!s.error.ok()) v.errors.push_back(s.error);
    }
    v.streams.push_back(std::move(s));
  }
  if (const std::optional<std::string> map = log->MapPath()) {
    v.map_path = *map;
    ReadMap(*map, &v);
  }
  return v;
}

std::string FormatValidationReport(const DriveValidation& v) {
  std::string out = "drive " + v.dir + "\n";
  if (v.info) {
    const DriveInfo& info = *v.info;
    out += "  name '" + info.name + "', format " + info.format + ", origin lat " +
           ShortestDouble(info.origin.lat_deg) + " lon " + ShortestDouble(info.origin.lon_deg) +
           ", vehicle " + info.vehicle.kind + "\n  sensors:";
    for (const SensorInfo& s : info.sensors) {
      out += " " + std::to_string(s.id.value()) + " " + std::string(SensorTypeName(s.type)) + ";";
    }
    if (info.sensors.empty()) out += " none";
    out += "\n\n";
    out += PadRight("stream", 15) + Pad("rows", 10) + Pad("scans", 8) + Pad("first t (s)", 14) +
           Pad("last t (s)", 14) + Pad("span (s)", 10) + "  optional columns\n";
    for (const StreamSummary& s : v.streams) {
      const std::string name(StreamFileName(s.stream));
      if (!s.present) {
        out += PadRight(name, 15) + "  absent\n";
        continue;
      }
      out += PadRight(name, 15) + Pad(std::to_string(s.rows), 10) +
             Pad(s.stream == Stream::kRadar ? std::to_string(s.scans) : "", 8);
      if (s.first_t) {
        out += Pad(Fixed(*s.first_t, 3), 14) + Pad(Fixed(*s.last_t, 3), 14) +
               Pad(Fixed(*s.last_t - *s.first_t, 3), 10);
      } else {
        out += Pad("-", 14) + Pad("-", 14) + Pad("-", 10);
      }
      std::string columns;
      for (const auto& c : s.optional_columns) columns += (columns.empty() ? "" : ",") + c;
      out += "  " + (columns.empty() ? std::string("-") : columns) + "\n";
      for (const SensorCounts& c : s.sensors) {
        out += PadRight("  sensor " + std::to_string(c.sensor.value()), 15) +
               Pad(std::to_string(c.rows), 10) +
               Pad(s.stream == Stream::kRadar ? std::to_string(c.scans) : "", 8) +
               Pad(Fixed(c.first_t, 3), 14) + Pad(Fixed(c.last_t, 3), 14) +
               Pad(Fixed(c.last_t - c.first_t, 3), 10);
        if (s.stream == Stream::kRadar && c.last_t > c.first_t && c.scans > 1) {
          out += "  " + Fixed((c.scans - 1) / (c.last_t - c.first_t), 1) + " Hz, " +
                 Fixed(static_cast<double>(c.rows) / c.scans, 1) + " detections/scan";
        }
        out += "\n";
      }
    }
    if (v.map_path) {
      out += "\nmap " + *v.map_path;
      if (v.map_features >= 0) {
        out += ": " + std::to_string(v.map_features) + " features";
        if (v.map_skipped_features > 0) {
          out += ", " + std::to_string(v.map_skipped_features) + " skipped";
        }
      }
      out += "\n";
    }
    if (const auto first = v.first_t()) {
      out += "\ntime span " + Fixed(*first, 3) + " .. " + Fixed(*v.last_t(), 3) + " s (" +
             Fixed(*v.last_t() - *first, 3) + " s)\n";
    }
  }
  if (v.ok()) {
    out += "\nOK\n";
  } else {
    out += "\nFAILED: " + std::to_string(v.errors.size()) +
           " error(s), the first one of each file:\n";
    for (const Status& e : v.errors) out += "  " + e.message() + "\n";
  }
  return out;
}

}  // namespace rl::io
