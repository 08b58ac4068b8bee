#pragma once

// Streaming readers and writers of the drive-log CSV streams. A reader holds one buffer and one
// row, never the whole file, so a drive of any length reads in constant memory.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/io/csv_reader.h"
#include "localizer/io/csv_writer.h"
#include "localizer/io/stream_formats.h"

namespace rl::io {

namespace internal {
// "<path>:<line>: column 't': 12.5 is earlier than 13 on line 41 (<rule>)".
Status TimeWentBackwards(const CsvReader& csv, double t, double previous_t, int64_t previous_line,
                         const std::string& rule);
// Resolves writer column names to a mask over Traits' optional columns (nullopt = all).
StatusOr<OptionalColumnMask> OptionalMask(const std::string& path, const CsvColumns& columns,
                                          const std::optional<std::vector<std::string>>& names);
std::vector<std::string> HeaderOf(const CsvColumns& columns, const OptionalColumnMask& mask);
}  // namespace internal

// Reads one stream record by record. Times must not go backwards (equal times are allowed);
// for radar.csv the order is checked per sensor by RadarScanReader instead.
// Streams with a `sensor` column check it against `sensors` (drive.json): unknown ids and
// sensors of the wrong type are errors.
template <typename Traits>
class StreamReader {
 public:
  using Record = typename Traits::Record;

  static StatusOr<StreamReader> Open(const std::string& path, SensorTable sensors = {}) {
    RL_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path, Traits::Columns()));
    return StreamReader(std::move(csv), std::move(sensors));
  }

  // Reads the next record: true when there is one, false at the end of the stream.
  StatusOr<bool> Next(Record* out) {
    RL_ASSIGN_OR_RETURN(const bool has_row, csv_.Next());
    if (!has_row) return false;
    RL_RETURN_IF_ERROR(Traits::Parse(csv_, sensors_, out));
    if constexpr (Traits::kStream != Stream::kRadar) {
      if (last_line_ > 0 && out->t.seconds < last_t_) {
        return internal::TimeWentBackwards(
            csv_, out->t.seconds, last_t_, last_line_,
            "times must not go backwards in " + std::string(StreamFileName(Traits::kStream)));
      }
      last_t_ = out->t.seconds;
      last_line_ = csv_.line_number();
    }
    return true;
  }

  const CsvReader& csv() const { return csv_; }
  // The optional columns of the file (pass them to a StreamWriter to keep the layout).
  std::vector<std::string> PresentOptionalColumns() const { return csv_.PresentOptionalColumns(); }

 private:
  StreamReader(CsvReader csv, SensorTable sensors)
      : csv_(std::move(csv)), sensors_(std::move(sensors)) {}

  CsvReader csv_;
  SensorTable sensors_;
  double last_t_ = 0.0;
  int64_t last_line_ = 0;
};

using WheelReader = StreamReader<WheelCsv>;
using ImuReader = StreamReader<ImuCsv>;
using GnssReader = StreamReader<GnssCsv>;
using LandmarkReader = StreamReader<LandmarksCsv>;
using TruthReader = StreamReader<TruthCsv>;
using PoseReader = StreamReader<PosesCsv>;
using OdometryReader = StreamReader<OdometryCsv>;
using FeatureReader = StreamReader<FeaturesCsv>;
using RadarRowReader = StreamReader<RadarCsv>;

// Reads radar.csv scan by scan: consecutive rows with the same `t` and `sensor` form one
// RadarScan. Scan times must increase within each sensor (radars are not synchronised, so
// rows of different sensors may interleave in time); the rows of one scan must be consecutive.
class RadarScanReader {
 public:
  static StatusOr<RadarScanReader> Open(const std::string& path, SensorTable sensors);

  // Reads the next scan (detections in file order): true when there is one, false at the end.
  StatusOr<bool> Next(RadarScan* scan);

  const CsvReader& csv() const { return rows_.csv(); }
  std::vector<std::string> PresentOptionalColumns() const { return rows_.PresentOptionalColumns(); }

 private:
  struct LastScan {
    SensorId sensor;
    double t = 0.0;
    int64_t line = 0;
  };
  explicit RadarScanReader(RadarRowReader rows) : rows_(std::move(rows)) {}
  // Checks the first row of a new scan against the previous scan of its sensor.
  Status CheckScanStart(const RadarRow& row);

  RadarRowReader rows_;
  bool has_pending_ = false;  // pending_ is the first row of the next scan.
  RadarRow pending_;
  std::vector<LastScan> last_scan_;
};

// Writes one stream record by record, with the spec's header. `optional_columns` chooses the
// optional columns (written in the spec's order; nullopt = all of them); an absent optional
// value is an empty field. Times must not go backwards (as for reading); a record that cannot
// be written is an error naming the file, row and column, and nothing of it is written.
template <typename Traits>
class StreamWriter {
 public:
  using Record = typename Traits::Record;

  static StatusOr<StreamWriter> Open(
      const std::string& path,
      const std::optional<std::vector<std::string>>& optional_columns = std::nullopt) {
    RL_ASSIGN_OR_RETURN(const OptionalColumnMask mask,
                        internal::OptionalMask(path, Traits::Columns(), optional_columns));
    RL_ASSIGN_OR_RETURN(CsvWriter csv,
                        CsvWriter::Open(path, internal::HeaderOf(Traits::Columns(), mask)));
    return StreamWriter(std::move(csv), mask);
  }

  Status Write(const Record& record) {
    if constexpr (Traits::kStream != Stream::kRadar) {
      if (csv_.rows_written() > 0 && record.t.seconds < last_t_) {
        return InvalidArgumentError(csv_.path() + ": row " +
                                    std::to_string(csv_.rows_written() + 1) + ": t=" +
                                    ShortestDouble(record.t.seconds) + " is earlier than t=" +
                                    ShortestDouble(last_t_) + " of the previous row");
      }
    }
    const Status formatted = Traits::Format(record, mask_, &csv_);
    if (!formatted.ok()) {
      csv_.AbortRow();
      return formatted.WithContext(csv_.path() + ": row " +
                                   std::to_string(csv_.rows_written() + 1));
    }
    RL_RETURN_IF_ERROR(csv_.EndRow());
    last_t_ = record.t.seconds;
    return Status::Ok();
  }

  // Flushes and closes; the file is complete only after an Ok Close().
  Status Close() { return csv_.Close(); }
  int64_t rows_written() const { return csv_.rows_written(); }

 private:
  StreamWriter(CsvWriter csv, OptionalColumnMask mask) : csv_(std::move(csv)), mask_(mask) {}

  CsvWriter csv_;
  OptionalColumnMask mask_;
  double last_t_ = 0.0;
};

using WheelWriter = StreamWriter<WheelCsv>;
using ImuWriter = StreamWriter<ImuCsv>;
using GnssWriter = StreamWriter<GnssCsv>;
using LandmarkWriter = StreamWriter<LandmarksCsv>;
using TruthWriter = StreamWriter<TruthCsv>;
using PoseWriter = StreamWriter<PosesCsv>;
using OdometryWriter = StreamWriter<OdometryCsv>;
using FeatureWriter = StreamWriter<FeaturesCsv>;
using RadarRowWriter = StreamWriter<RadarCsv>;

// Writes radar.csv scan by scan (one row per detection). Scan times must increase within each
// sensor, as RadarScanReader requires. A scan without detections has no rows: the format
// cannot hold it, so it is skipped (and still counts for the time order).
class RadarScanWriter {
 public:
  static StatusOr<RadarScanWriter> Open(
      const std::string& path,
      const std::optional<std::vector<std::string>>& optional_columns = std::nullopt);

  Status Write(const RadarScan& scan);
  Status Close() { return rows_.Close(); }
  int64_t rows_written() const { return rows_.rows_written(); }

 private:
  explicit RadarScanWriter(RadarRowWriter rows) : rows_(std::move(rows)) {}
  RadarRowWriter rows_;
  std::vector<std::pair<SensorId, double>> last_scan_t_;
  int64_t scans_written_ = 0;
  std::string path_;
};

// Reads a whole stream (for small streams; large ones stream through a reader).
template <typename Traits>
StatusOr<std::vector<typename Traits::Record>> ReadAll(const std::string& path,
                                                       SensorTable sensors = {}) {
  RL_ASSIGN_OR_RETURN(StreamReader<Traits> reader,
                      StreamReader<Traits>::Open(path, std::move(sensors)));
  std::vector<typename Traits::Record> records;
  typename Traits::Record record;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool more, reader.Next(&record));
    if (!more) break;
    records.push_back(record);
  }
  return records;
}

// Writes a whole stream and closes the file.
template <typename Traits>
Status WriteAll(const std::string& path, const std::vector<typename Traits::Record>& records,
                const std::optional<std::vector<std::string>>& optional_columns = std::nullopt) {
  RL_ASSIGN_OR_RETURN(StreamWriter<Traits> writer,
                      StreamWriter<Traits>::Open(path, optional_columns));
  for (const auto& record : records) RL_RETURN_IF_ERROR(writer.Write(record));
  return writer.Close();
}

}  // namespace rl::io
