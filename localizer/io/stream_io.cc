#include "localizer/io/stream_io.h"

#include <cmath>

namespace rl::io {
namespace internal {

Status TimeWentBackwards(const CsvReader& csv, double t, double previous_t, int64_t previous_line,
                         const std::string& rule) {
  return csv.FieldError(0, ShortestDouble(t) + " is earlier than " + ShortestDouble(previous_t) +
                               " on line " + std::to_string(previous_line) + " (" + rule + ")");
}

StatusOr<OptionalColumnMask> OptionalMask(const std::string& path, const CsvColumns& columns,
                                          const std::optional<std::vector<std::string>>& names) {
  RL_CHECK(columns.optional.size() <= OptionalColumnMask().size());
  OptionalColumnMask mask;
  if (!names) {
    for (size_t i = 0; i < columns.optional.size(); ++i) mask.set(i);
    return mask;
  }
  for (const std::string& name : *names) {
    bool found = false;
    for (size_t i = 0; i < columns.optional.size(); ++i) {
      if (columns.optional[i] == name) {
        mask.set(i);
        found = true;
      }
    }
    if (!found) {
      std::string known;
      for (const auto c : columns.optional) known += (known.empty() ? "" : ", ") + std::string(c);
      return InvalidArgumentError(path + ": '" + name + "' is not an optional column of this " +
                                  "stream (" + known + ")");
    }
  }
  return mask;
}

std::vector<std::string> HeaderOf(const CsvColumns& columns, const OptionalColumnMask& mask) {
  std::vector<std::string> header(columns.required.begin(), columns.required.end());
  for (size_t i = 0; i < columns.optional.size(); ++i) {
    if (mask[i]) header.emplace_back(columns.optional[i]);
  }
  return header;
}

}  // namespace internal

StatusOr<RadarScanReader> RadarScanReader::Open(const std::string& path, SensorTable sensors) {
  RL_ASSIGN_OR_RETURN(RadarRowReader rows, RadarRowReader::Open(path, std::move(sensors)));
  return RadarScanReader(std::move(rows));
}

Status RadarScanReader::CheckScanStart(const RadarRow& row) {
  for (LastScan& last : last_scan_) {
    if (last.sensor != row.sensor) continue;
    const std::string sensor = "sensor " + std::to_string(row.sensor.value());
    if (row.t.seconds < last.t) {
      return internal::TimeWentBackwards(rows_.csv(), row.t.seconds, last.t, last.line,
                                         "times must not go backwards within " + sensor);
    }
    if (row.t.seconds == last.t) {
      return rows_.csv().FieldError(
          0, "the scan of " + sensor + " at t=" + ShortestDouble(row.t.seconds) +
                 " continues after rows of other scans (the rows of one scan must be "
                 "consecutive; its earlier rows end on line " + std::to_string(last.line) + ")");
    }
    last.t = row.t.seconds;
    last.line = rows_.csv().line_number();
    return Status::Ok();
  }
  last_scan_.push_back({row.sensor, row.t.seconds, rows_.csv().line_number()});
  return Status::Ok();
}

StatusOr<bool> RadarScanReader::Next(RadarScan* scan) {
  if (!has_pending_) {
    RL_ASSIGN_OR_RETURN(const bool has_row, rows_.Next(&pending_));
    if (!has_row) return false;
    has_pending_ = true;
  }
  // pending_ is the row just read; the reader's line number is still its line.
  RL_RETURN_IF_ERROR(CheckScanStart(pending_));
  scan->t = pending_.t;
  scan->sensor = pending_.sensor;
  scan->detections.clear();
  scan->detections.push_back(pending_.detection);
  has_pending_ = false;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool has_row, rows_.Next(&pending_));
    if (!has_row) break;
    if (pending_.t != scan->t || pending_.sensor != scan->sensor) {
      has_pending_ = true;
      break;
    }
    scan->detections.push_back(pending_.detection);
  }
  // The last row of the scan started on this line: remember where the scan ended.
  for (LastScan& last : last_scan_) {
    if (last.sensor == scan->sensor) {
      last.line = rows_.csv().line_number() - (has_pending_ ? 1 : 0);
    }
  }
  return true;
}

StatusOr<RadarScanWriter> RadarScanWriter::Open(
    const std::string& path, const std::optional<std::vector<std::string>>& optional_columns) {
  RL_ASSIGN_OR_RETURN(RadarRowWriter rows, RadarRowWriter::Open(path, optional_columns));
  RadarScanWriter writer(std::move(rows));
  writer.path_ = path;
  return writer;
}

Status RadarScanWriter::Write(const RadarScan& scan) {
  ++scans_written_;
  bool seen = false;
  for (auto& [sensor, t] : last_scan_t_) {
    if (sensor != scan.sensor) continue;
    seen = true;
    if (!(scan.t.seconds > t)) {
      return InvalidArgumentError(path_ + ": scan " + std::to_string(scans_written_) +
                                  " of sensor " + std::to_string(scan.sensor.value()) + ": t=" +
                                  ShortestDouble(scan.t.seconds) +
                                  " is not later than the sensor's previous scan at t=" +
                                  ShortestDouble(t));
    }
    t = scan.t.seconds;
  }
  if (!seen) last_scan_t_.emplace_back(scan.sensor, scan.t.seconds);
  // Check every value first, so that a bad detection leaves no partial scan in the file.
  for (size_t i = 0; i < scan.detections.size(); ++i) {
    const RadarDetection& d = scan.detections[i];
    const bool finite = std::isfinite(scan.t.seconds) && std::isfinite(d.range_m) &&
                        std::isfinite(d.azimuth_rad) && std::isfinite(d.doppler_mps) &&
                        (!d.rcs_dbsm || std::isfinite(*d.rcs_dbsm));
    if (!finite) {
      return InvalidArgumentError(path_ + ": scan " + std::to_string(scans_written_) +
                                  " of sensor " + std::to_string(scan.sensor.value()) +
                                  ", detection " + std::to_string(i) +
                                  ": NaN or infinity cannot be written");
    }
  }
  RadarRow row{scan.t, scan.sensor, {}};
  for (const RadarDetection& d : scan.detections) {
    row.detection = d;
    RL_RETURN_IF_ERROR(rows_.Write(row));
  }
  return Status::Ok();
}

}  // namespace rl::io
