#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/ids.h"
#include "common/status.h"
#include "localizer/io/stream_formats.h"

namespace rl::io {

// Counts of one sensor within a stream (radar.csv, landmarks.csv).
struct SensorCounts {
  SensorId sensor;
  int64_t rows = 0;    // Detections (radar) or observations (landmarks).
  int64_t scans = 0;   // Radar scans; 0 for other streams.
  double first_t = 0.0;
  double last_t = 0.0;
};

// What reading one stream found.
struct StreamSummary {
  Stream stream = Stream::kRadar;
  bool present = false;
  int64_t rows = 0;                       // Rows read before the end or the first error.
  int64_t scans = 0;                      // Radar only.
  std::optional<double> first_t, last_t;  // Smallest and largest t read.
  std::vector<SensorCounts> sensors;      // In order of first appearance.
  std::vector<std::string> optional_columns;  // The optional columns of the file.
  Status error;                           // First error of the stream (file:line: column ...).
};

// The result of reading every stream of a drive folder.
struct DriveValidation {
  std::string dir;
  std::optional<DriveInfo> info;          // Absent when drive.json could not be read.
  std::vector<StreamSummary> streams;     // One per kAllStreams entry.
  // The prior map named by drive.json, if any.
  std::optional<std::string> map_path;
  int64_t map_features = -1;              // -1: not read.
  int64_t map_skipped_features = 0;
  // drive.json's error, or the first error of each stream, then the map's.
  std::vector<Status> errors;

  bool ok() const { return errors.empty(); }
  // Time span over all streams present, if any rows were read.
  std::optional<double> first_t() const;
  std::optional<double> last_t() const;
};

// Reads drive.json, every stream (streaming, constant memory) and the map of a drive folder.
// Never stops at the first problem of a stream: each stream is read up to its own first error,
// so the report covers the whole drive.
DriveValidation ValidateDrive(const std::string& dir);

// A plain-text report: the drive, counts per stream and per sensor, the time span, and the
// errors with their locations (or "OK").
std::string FormatValidationReport(const DriveValidation& validation);

}  // namespace rl::io
