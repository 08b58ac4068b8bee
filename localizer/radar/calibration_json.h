#pragma once

// The calibration file (JSON, format "rl-radar-calibration/1"), as text: the app reads and
// writes the file, this converts. Layout:
//   {"format": "rl-radar-calibration/1", "reference": "truth",
//    "sensors": [{"id": 1, "x": 3.66, "y": -0.87, "yaw": -1.484, "alpha_doppler": 1.0,
//                 "alpha_azimuth": 1.0, "time_offset_s": 0.0, "estimated": ["yaw", "alpha_doppler", ...],
//                 "num_detections": 12000, "residual_rms_mps": 0.08}]}
// x, y (m) and yaw (rad) are the mounting in the vehicle frame, as in drive.json; time_offset_s
// (optional, default 0) is added to the radar's scan stamps (its latency against the reference).

#include <string>
#include <string_view>

#include "common/json.h"
#include "common/status.h"
#include "localizer/radar/calibration.h"

namespace rl::radar {

json::Value CalibrationToJson(const Calibration& calibration);
std::string CalibrationToJsonText(const Calibration& calibration);

// Parses and validates; errors name the member ("sensors[2].yaw: ...") or the JSON position.
StatusOr<Calibration> CalibrationFromJson(const json::Value& value);
StatusOr<Calibration> CalibrationFromJsonText(std::string_view text);

}  // namespace rl::radar
