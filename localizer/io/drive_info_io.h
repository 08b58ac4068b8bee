#pragma once

#include <string>
#include <string_view>

#include "common/drive_data.h"
#include "common/json.h"
#include "common/status.h"

namespace rl::io {

// drive.json (drive-log spec, "drive.json (required)"). Checked on reading:
// - `format` is "rl-drive/1"; `origin` has a valid WGS84 `lat`/`lon`;
// - `sensors` is an array of objects with an integer `id` (unique) and a known `type`
//   (radar, lidar, camera, gnss, wheel, imu); `x`, `y`, `yaw` default to 0; `fov_rad`,
//   `max_range_m`, `sigma_range_m`, `sigma_azimuth_rad`, `sigma_doppler_mps` are optional and
//   positive where given;
// - `name`, `vehicle` (`kind`, `wheelbase_m` > 0) and `map` (a relative path) are optional.
// Unknown members are ignored (and not written back). Errors name the file and the member:
//   "<dir>/drive.json: sensors[2] (id 3): 'sonar' is not a sensor type (radar, ...)".
StatusOr<DriveInfo> ParseDriveInfo(std::string_view json_text, const std::string& file_name);
// The JSON document of a DriveInfo (members in the spec's order).
json::Value DriveInfoToJson(const DriveInfo& info);

// Reads and checks <drive_dir>/drive.json.
StatusOr<DriveInfo> ReadDriveInfo(const std::string& drive_dir);
// Writes <drive_dir>/drive.json (2-space indent; numbers in shortest round-trip form). Fails
// for values that drive.json cannot hold (the same checks as reading).
Status WriteDriveInfo(const std::string& drive_dir, const DriveInfo& info);

// Whole-file helpers for small text files (drive.json, maps).
StatusOr<std::string> ReadTextFile(const std::string& path);
Status WriteTextFile(const std::string& path, std::string_view text);

}  // namespace rl::io
