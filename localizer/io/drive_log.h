#pragma once

// Entry header of the drive-log I/O (format rl-drive/1, ../shared/spec/drive-log.md):
//   DriveLog log = *DriveLog::Open(dir);          // drive.json + which streams exist
//   RadarScanReader radar = *log.OpenRadar();     // streaming, scan by scan
//   std::vector<TruthSample> truth = *log.ReadAllTruth();
// and writers for every stream (stream_io.h) plus WriteDriveInfo (drive_info_io.h).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/status.h"
#include "localizer/io/drive_info_io.h"
#include "localizer/io/stream_formats.h"
#include "localizer/io/stream_io.h"

namespace rl::io {

// A drive folder: its drive.json and the streams whose files exist (an absent file is an
// absent stream: a drive without radar.csv is a drive without radar). Opening reads only
// drive.json; streams are read when asked for. Readers of streams with a `sensor` column check
// it against drive.json.
class DriveLog {
 public:
  // Reads <dir>/drive.json (required) and looks up which stream files are there.
  static StatusOr<DriveLog> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  const DriveInfo& info() const { return info_; }
  bool Has(Stream s) const { return present_[static_cast<int>(s)]; }
  std::string PathOf(Stream s) const;
  // The prior map's path (drive.json `map`, relative to the folder), if the drive names one.
  std::optional<std::string> MapPath() const;

  // Streaming readers; NotFound for an absent stream.
  StatusOr<RadarScanReader> OpenRadar() const;
  StatusOr<WheelReader> OpenWheel() const { return OpenStream<WheelCsv>(); }
  StatusOr<ImuReader> OpenImu() const { return OpenStream<ImuCsv>(); }
  StatusOr<GnssReader> OpenGnss() const { return OpenStream<GnssCsv>(); }
  StatusOr<LandmarkReader> OpenLandmarks() const { return OpenStream<LandmarksCsv>(); }
  StatusOr<TruthReader> OpenTruth() const { return OpenStream<TruthCsv>(); }
  StatusOr<PoseReader> OpenPoses() const { return OpenStream<PosesCsv>(); }
  StatusOr<OdometryReader> OpenOdometry() const { return OpenStream<OdometryCsv>(); }
  StatusOr<FeatureReader> OpenFeatures() const { return OpenStream<FeaturesCsv>(); }

  // Whole streams, for the small ones; an absent stream gives an empty vector.
  StatusOr<std::vector<RadarScan>> ReadAllRadar() const;
  StatusOr<std::vector<WheelSample>> ReadAllWheel() const { return ReadStream<WheelCsv>(); }
  StatusOr<std::vector<ImuSample>> ReadAllImu() const { return ReadStream<ImuCsv>(); }
  StatusOr<std::vector<GnssFix>> ReadAllGnss() const { return ReadStream<GnssCsv>(); }
  StatusOr<std::vector<LandmarkObservation>> ReadAllLandmarks() const {
    return ReadStream<LandmarksCsv>();
  }
  StatusOr<std::vector<TruthSample>> ReadAllTruth() const { return ReadStream<TruthCsv>(); }
  StatusOr<std::vector<PoseEstimate>> ReadAllPoses() const { return ReadStream<PosesCsv>(); }
  StatusOr<std::vector<OdometrySample>> ReadAllOdometry() const {
    return ReadStream<OdometryCsv>();
  }
  StatusOr<std::vector<FeatureRecord>> ReadAllFeatures() const {
    return ReadStream<FeaturesCsv>();
  }

 private:
  template <typename Traits>
  StatusOr<StreamReader<Traits>> OpenStream() const {
    RL_RETURN_IF_ERROR(RequirePresent(Traits::kStream));
    return StreamReader<Traits>::Open(PathOf(Traits::kStream), SensorTable(info_));
  }
  template <typename Traits>
  StatusOr<std::vector<typename Traits::Record>> ReadStream() const {
    if (!Has(Traits::kStream)) return std::vector<typename Traits::Record>{};
    return ReadAll<Traits>(PathOf(Traits::kStream), SensorTable(info_));
  }
  Status RequirePresent(Stream s) const;

  std::string dir_;
  DriveInfo info_;
  std::array<bool, std::size(kAllStreams)> present_{};
};

// Whole-stream reads of one file (the drive's sensors check the `sensor` column).
StatusOr<std::vector<RadarScan>> ReadAllRadarScans(const std::string& path,
                                                   const DriveInfo& info);
inline StatusOr<std::vector<WheelSample>> ReadAllWheel(const std::string& path) {
  return ReadAll<WheelCsv>(path);
}
inline StatusOr<std::vector<ImuSample>> ReadAllImu(const std::string& path) {
  return ReadAll<ImuCsv>(path);
}
inline StatusOr<std::vector<GnssFix>> ReadAllGnss(const std::string& path) {
  return ReadAll<GnssCsv>(path);
}
inline StatusOr<std::vector<LandmarkObservation>> ReadAllLandmarks(const std::string& path,
                                                                   const DriveInfo& info) {
  return ReadAll<LandmarksCsv>(path, SensorTable(info));
}
inline StatusOr<std::vector<TruthSample>> ReadAllTruth(const std::string& path) {
  return ReadAll<TruthCsv>(path);
}
inline StatusOr<std::vector<PoseEstimate>> ReadAllPoses(const std::string& path) {
  return ReadAll<PosesCsv>(path);
}
inline StatusOr<std::vector<OdometrySample>> ReadAllOdometry(const std::string& path) {
  return ReadAll<OdometryCsv>(path);
}
inline StatusOr<std::vector<FeatureRecord>> ReadAllFeatures(const std::string& path) {
  return ReadAll<FeaturesCsv>(path);
}

// Whole-stream writes (all optional columns unless `optional_columns` says otherwise).
Status WriteAllRadarScans(const std::string& path, const std::vector<RadarScan>& scans,
                          const std::optional<std::vector<std::string>>& optional_columns =
                              std::nullopt);
inline Status WriteAllWheel(const std::string& path, const std::vector<WheelSample>& samples) {
  return WriteAll<WheelCsv>(path, samples);
}
inline Status WriteAllImu(const std::string& path, const std::vector<ImuSample>& samples) {
  return WriteAll<ImuCsv>(path, samples);
}
inline Status WriteAllGnss(const std::string& path, const std::vector<GnssFix>& fixes) {
  return WriteAll<GnssCsv>(path, fixes);
}
inline Status WriteAllLandmarks(const std::string& path,
                                const std::vector<LandmarkObservation>& observations) {
  return WriteAll<LandmarksCsv>(path, observations);
}
inline Status WriteAllTruth(const std::string& path, const std::vector<TruthSample>& samples) {
  return WriteAll<TruthCsv>(path, samples);
}
inline Status WriteAllPoses(const std::string& path, const std::vector<PoseEstimate>& poses) {
  return WriteAll<PosesCsv>(path, poses);
}
inline Status WriteAllOdometry(const std::string& path,
                               const std::vector<OdometrySample>& samples) {
  return WriteAll<OdometryCsv>(path, samples);
}
inline Status WriteAllFeatures(const std::string& path,
                               const std::vector<FeatureRecord>& features) {
  return WriteAll<FeaturesCsv>(path, features);
}

}  // namespace rl::io
