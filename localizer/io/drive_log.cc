#include "localizer/io/drive_log.h"

#include <filesystem>

namespace rl::io {

StatusOr<DriveLog> DriveLog::Open(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return NotFoundError(dir + ": not a drive folder (no such directory)");
  }
  DriveLog log;
  log.dir_ = dir;
  while (log.dir_.size() > 1 && log.dir_.back() == '/') log.dir_.pop_back();
  RL_ASSIGN_OR_RETURN(log.info_, ReadDriveInfo(log.dir_));
  for (const Stream s : kAllStreams) {
    log.present_[static_cast<int>(s)] = std::filesystem::is_regular_file(log.PathOf(s), ec);
  }
  return log;
}

std::string DriveLog::PathOf(Stream s) const { return dir_ + "/" + std::string(StreamFileName(s)); }

std::optional<std::string> DriveLog::MapPath() const {
  if (!info_.map) return std::nullopt;
  return dir_ + "/" + *info_.map;
}

Status DriveLog::RequirePresent(Stream s) const {
  if (Has(s)) return Status::Ok();
  return NotFoundError(PathOf(s) + ": the drive has no " + std::string(StreamName(s)) +
                       " stream");
}

StatusOr<RadarScanReader> DriveLog::OpenRadar() const {
  RL_RETURN_IF_ERROR(RequirePresent(Stream::kRadar));
  return RadarScanReader::Open(PathOf(Stream::kRadar), SensorTable(info_));
}

StatusOr<std::vector<RadarScan>> DriveLog::ReadAllRadar() const {
  if (!Has(Stream::kRadar)) return std::vector<RadarScan>{};
  return ReadAllRadarScans(PathOf(Stream::kRadar), info_);
}

StatusOr<std::vector<RadarScan>> ReadAllRadarScans(const std::string& path,
                                                   const DriveInfo& info) {
  RL_ASSIGN_OR_RETURN(RadarScanReader reader, RadarScanReader::Open(path, SensorTable(info)));
  std::vector<RadarScan> scans;
  RadarScan scan;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool more, reader.Next(&scan));
    if (!more) break;
    scans.push_back(scan);
  }
  return scans;
}

Status WriteAllRadarScans(const std::string& path, const std::vector<RadarScan>& scans,
                          const std::optional<std::vector<std::string>>& optional_columns) {
  RL_ASSIGN_OR_RETURN(RadarScanWriter writer, RadarScanWriter::Open(path, optional_columns));
  for (const RadarScan& scan : scans) RL_RETURN_IF_ERROR(writer.Write(scan));
  return writer.Close();
}

}  // namespace rl::io
