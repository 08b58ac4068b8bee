#pragma once

// Field conversions shared by the stream formats (stream_formats.cc, output_formats.cc).
// Parse errors name the file, line and column through the reader.

#include <optional>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/io/csv_reader.h"
#include "localizer/io/csv_writer.h"
#include "localizer/io/stream_formats.h"

namespace rl::io::internal {

Status ReadTime(const CsvReader& r, int slot, Timestamp* t);
// An integer sensor id that drive.json has, of a type that may write `stream`.
Status ReadSensor(const CsvReader& r, int slot, const SensorTable& sensors, Stream stream,
                  SensorId* out);
// An optional number that must not be negative (sigmas).
Status ReadNonNegative(const CsvReader& r, int slot, std::optional<double>* out);
// `point` or `line`.
Status ReadKind(const CsvReader& r, int slot, ObservationKind* kind);
// x0,y0 (slots x0, x0+1) always; x1,y1 (slots x1, x1+1) required for kind=line.
Status ReadEndpoints(const CsvReader& r, int x0, int x1, ObservationKind kind,
                     Eigen::Vector2d* p0, Eigen::Vector2d* p1);

// An optional value in an optional column: nothing when the column is not written, an empty
// field when the value is absent.
void AddOptional(const std::optional<double>& v, bool enabled, CsvWriter* w);
// x0,y0 and, where the mask has them (bits mask_x1, mask_x1+1), x1,y1 (empty for a point).
// A line needs both columns.
Status AddEndpoints(ObservationKind kind, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                    const OptionalColumnMask& mask, int mask_x1, CsvWriter* w);

}  // namespace rl::io::internal
