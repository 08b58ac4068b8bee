#pragma once

// Small hand-written drive logs for tests: a valid drive folder with every stream, and helpers
// to write (broken) files into it.

#include <string>
#include <vector>

#include "common/drive_data.h"

namespace rl::testing {

// Sensors of the small drive: radars 1 and 2, lidar 10, camera 20, gnss 30, wheel 40, imu 41.
DriveInfo SmallDriveInfo();

// The CSV text of each stream of the small drive (header + a few rows), as written by hand.
std::string SmallRadarCsv();      // 2 sensors, 4 scans, 7 detections.
std::string SmallWheelCsv();      // 3 rows.
std::string SmallImuCsv();        // 3 rows.
std::string SmallGnssCsv();       // 2 rows.
std::string SmallLandmarksCsv();  // 3 rows (points and a line).
std::string SmallTruthCsv();      // 3 rows.
std::string SmallPosesCsv();      // 2 rows.
std::string SmallOdometryCsv();   // 3 rows.
std::string SmallFeaturesCsv();   // 3 rows.

// Writes drive.json (SmallDriveInfo()) and every stream above into `dir` (created if needed);
// returns `dir`.
std::string WriteSmallDrive(const std::string& dir);

// Writes `text` to `path` (aborts on failure: tests only).
void WriteFileOrDie(const std::string& path, const std::string& text);
// Reads a whole file (aborts on failure).
std::string ReadFileOrDie(const std::string& path);

// The folders of the real drives under ../shared/data/drives (sorted), or none without the data.
std::vector<std::string> RealDriveDirs();

}  // namespace rl::testing
