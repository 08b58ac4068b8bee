#pragma once

// The row formats of the drive-log streams (drive-log spec, "Streams" and "Outputs of the
// localizer"): for each stream its file name, its required and optional columns, and the
// conversion between a CSV row and a record of common/drive_data.h. StreamReader/StreamWriter
// (stream_io.h) are templates over these traits.

#include <bitset>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/io/csv_reader.h"
#include "localizer/io/csv_writer.h"

namespace rl::io {

enum class Stream { kRadar, kWheel, kImu, kGnss, kLandmarks, kTruth, kPoses, kOdometry, kFeatures };
inline constexpr Stream kAllStreams[] = {Stream::kRadar,     Stream::kWheel, Stream::kImu,
                                         Stream::kGnss,      Stream::kLandmarks,
                                         Stream::kTruth,     Stream::kPoses, Stream::kOdometry,
                                         Stream::kFeatures};
// "radar.csv", "wheel.csv", ...
std::string_view StreamFileName(Stream s);
// "radar", "wheel", ...
std::string_view StreamName(Stream s);

// The sensors of drive.json by id, for checking the `sensor` column of a stream.
class SensorTable {
 public:
  SensorTable() = default;
  explicit SensorTable(const DriveInfo& info);
  // Ok when `id` is in drive.json and its type may write the stream; the message says which
  // check failed ("sensor 7 is not in drive.json", "sensor 10 is a lidar, not a radar").
  Status Check(SensorId id, Stream stream) const;

 private:
  std::vector<std::pair<SensorId, SensorType>> sensors_;
};

// Which optional columns a writer emits, by index into the stream's optional column list.
using OptionalColumnMask = std::bitset<16>;

// One radar.csv row; RadarScanReader groups consecutive rows into RadarScans.
struct RadarRow {
  Timestamp t;
  SensorId sensor;
  RadarDetection detection;
};

// The traits of a stream, one struct per file:
//   Record               the record type,
//   kStream              which stream,
//   Columns()            required and optional columns (slot order, see CsvColumns),
//   Parse(reader, sensors, &record)  the current row of `reader` into a record,
//   Format(record, mask, &writer)    a record into a row (optional columns as in `mask`);
//                                    fails for a record the chosen columns cannot hold.
#define RL_IO_STREAM_TRAITS(Name, RecordType, StreamValue)                                  \
  struct Name {                                                                           \
    using Record = RecordType;                                                            \
    static constexpr Stream kStream = StreamValue;                                        \
    static const CsvColumns& Columns();                                                   \
    static Status Parse(const CsvReader& reader, const SensorTable& sensors, Record* out); \
    static Status Format(const Record& record, const OptionalColumnMask& mask,            \
                         CsvWriter* writer);                                              \
  }

RL_IO_STREAM_TRAITS(RadarCsv, RadarRow, Stream::kRadar);
RL_IO_STREAM_TRAITS(WheelCsv, WheelSample, Stream::kWheel);
RL_IO_STREAM_TRAITS(ImuCsv, ImuSample, Stream::kImu);
RL_IO_STREAM_TRAITS(GnssCsv, GnssFix, Stream::kGnss);
RL_IO_STREAM_TRAITS(LandmarksCsv, LandmarkObservation, Stream::kLandmarks);
RL_IO_STREAM_TRAITS(TruthCsv, TruthSample, Stream::kTruth);
RL_IO_STREAM_TRAITS(PosesCsv, PoseEstimate, Stream::kPoses);
RL_IO_STREAM_TRAITS(OdometryCsv, OdometrySample, Stream::kOdometry);
RL_IO_STREAM_TRAITS(FeaturesCsv, FeatureRecord, Stream::kFeatures);

#undef RL_IO_STREAM_TRAITS

// "static"/"moving" (radar.csv `label`); kUnknown is written as an empty field.
std::string_view RadarLabelName(RadarDetection::Label label);
// "point"/"line" (`kind` of landmarks.csv and features.csv).
std::string_view ObservationKindName(ObservationKind kind);

}  // namespace rl::io
