// drive.json: the spec's example reads, bad documents are rejected with the member named, and a
// written drive.json reads back to the same DriveInfo and the same bytes.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "localizer/io/drive_info_io.h"
#include "tests/helpers/drive_log_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::io {
namespace {

using ::testing::HasSubstr;

// The example of the spec (../shared/spec/drive-log.md), verbatim.
constexpr char kSpecExample[] = R"({
  "format": "rl-drive/1",
  "name": "hamburg-eimsbuettel-001",
  "origin": {"lat": 53.5760, "lon": 9.9558},
  "vehicle": {"kind": "car", "wheelbase_m": 2.6},
  "sensors": [
    {"id": 1, "type": "radar", "x": 3.66, "y": -0.87, "yaw": -1.484,
     "fov_rad": 2.09, "max_range_m": 100.0,
     "sigma_range_m": 0.15, "sigma_azimuth_rad": 0.0087, "sigma_doppler_mps": 0.03},
    {"id": 10, "type": "lidar",  "x": 1.2, "y": 0.0, "yaw": 0.0, "max_range_m": 60.0},
    {"id": 20, "type": "camera", "x": 1.8, "y": 0.0, "yaw": 0.0},
    {"id": 30, "type": "gnss",   "x": 1.0, "y": 0.0, "yaw": 0.0},
    {"id": 40, "type": "wheel"}, {"id": 41, "type": "imu"}
  ],
  "map": "map.geojson"
})";

std::string ErrorOf(const std::string& text) {
  StatusOr<DriveInfo> info = ParseDriveInfo(text, "d/drive.json");
  return info.ok() ? "OK" : info.status().message();
}

// The spec example with `from` replaced by `to` (which must occur).
std::string Edited(const std::string& from, const std::string& to) {
  std::string text = kSpecExample;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(DriveInfo, SpecExampleReads) {
  StatusOr<DriveInfo> info = ParseDriveInfo(kSpecExample, "drive.json");
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->name, "hamburg-eimsbuettel-001");
  EXPECT_EQ(info->origin.lat_deg, 53.576);
  EXPECT_EQ(info->origin.lon_deg, 9.9558);
  EXPECT_EQ(info->vehicle.kind, "car");
  EXPECT_EQ(info->vehicle.wheelbase_m, 2.6);
  ASSERT_EQ(info->sensors.size(), 6u);
  const SensorInfo& radar = info->sensors[0];
  EXPECT_EQ(radar.id, SensorId(1));
  EXPECT_EQ(radar.type, SensorType::kRadar);
  EXPECT_EQ(radar.T_vehicle_sensor.x(), 3.66);
  EXPECT_EQ(radar.T_vehicle_sensor.y(), -0.87);
  EXPECT_EQ(radar.T_vehicle_sensor.yaw(), -1.484);
  EXPECT_EQ(radar.fov_rad, 2.09);
  EXPECT_EQ(radar.sigma_doppler_mps, 0.03);
  EXPECT_EQ(info->sensors[1].type, SensorType::kLidar);
  EXPECT_EQ(info->sensors[1].max_range_m, 60.0);
  EXPECT_FALSE(info->sensors[1].sigma_range_m.has_value());
  EXPECT_EQ(info->sensors[4].type, SensorType::kWheel);
  EXPECT_EQ(info->sensors[5].id, SensorId(41));
  EXPECT_EQ(info->map, "map.geojson");
  EXPECT_EQ(info->FindSensor(SensorId(20))->type, SensorType::kCamera);
}

TEST(DriveInfo, OptionalMembersMayBeAbsent) {
  StatusOr<DriveInfo> info = ParseDriveInfo(
      R"({"format": "rl-drive/1", "origin": {"lat": -33.9, "lon": 151.2},
          "sensors": [{"id": 5, "type": "radar"}]})",
      "drive.json");
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->name, "");
  EXPECT_FALSE(info->map.has_value());
  EXPECT_FALSE(info->sensors[0].fov_rad.has_value());
  EXPECT_EQ(info->sensors[0].T_vehicle_sensor.x(), 0.0);
}

TEST(DriveInfo, BadDocumentsAreRejectedWithTheMemberNamed) {
  EXPECT_THAT(ErrorOf(Edited("rl-drive/1", "rl-drive/2")),
              HasSubstr("d/drive.json: format 'rl-drive/2' is not supported"));
  EXPECT_THAT(ErrorOf(Edited("\"format\": \"rl-drive/1\",", "")),
              HasSubstr("d/drive.json: missing member 'format'"));
  EXPECT_THAT(ErrorOf(Edited("\"lat\": 53.5760", "\"lat\": 95.0")),
              HasSubstr("d/drive.json: origin: "));
  EXPECT_THAT(ErrorOf(Edited("\"lon\": 9.9558", "\"lon\": \"east\"")),
              HasSubstr("d/drive.json: origin: 'lon' is a string, expected a number"));
  EXPECT_THAT(ErrorOf(Edited(R"("origin": {"lat": 53.5760, "lon": 9.9558},)", "")),
              HasSubstr("missing member 'origin'"));
  EXPECT_THAT(ErrorOf(Edited("{\"id\": 41,", "{\"id\": 40,")),
              HasSubstr("d/drive.json: sensors[5]: id 40 is already used by sensors[4]"));
  EXPECT_THAT(ErrorOf(Edited("\"type\": \"camera\"", "\"type\": \"sonar\"")),
              HasSubstr("sensors[2] (id 20): 'sonar' is not a sensor type (radar, lidar"));
  EXPECT_THAT(ErrorOf(Edited("{\"id\": 10,", "{\"id\": 10.5,")),
              HasSubstr("sensors[1]: 'id' must be an integer, not 10.5"));
  EXPECT_THAT(ErrorOf(Edited("\"max_range_m\": 60.0", "\"max_range_m\": -60.0")),
              HasSubstr("sensors[1] (id 10): 'max_range_m' must be positive, not -60"));
  EXPECT_THAT(ErrorOf(Edited("{\"id\": 41, \"type\": \"imu\"}", "{\"id\": 41}")),
              HasSubstr("sensors[5] (id 41): missing member 'type'"));
  EXPECT_THAT(ErrorOf(Edited("\"map\": \"map.geojson\"", "\"map\": \"/etc/map.geojson\"")),
              HasSubstr("'map' must be a relative path"));
  EXPECT_THAT(ErrorOf("[1, 2]"), HasSubstr("d/drive.json: the document is not a JSON object"));
}

TEST(DriveInfo, MalformedJsonNamesLineAndColumn) {
  const std::string error = ErrorOf(Edited("\"yaw\": -1.484,", "\"yaw\": -1.484,,"));
  EXPECT_THAT(error, HasSubstr("d/drive.json: line 7, column"));
}

TEST(DriveInfo, WrittenDriveJsonReadsBackIdentically) {
  const std::string dir = testing::MakeTempDir("io_drive_json");
  const DriveInfo info = testing::SmallDriveInfo();
  ASSERT_TRUE(WriteDriveInfo(dir, info).ok());
  const std::string first = testing::ReadFileOrDie(dir + "/drive.json");
  StatusOr<DriveInfo> back = ReadDriveInfo(dir);
  ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << first;
  ASSERT_EQ(back->sensors.size(), info.sensors.size());
  for (size_t i = 0; i < info.sensors.size(); ++i) {
    EXPECT_EQ(back->sensors[i].id, info.sensors[i].id);
    EXPECT_EQ(back->sensors[i].type, info.sensors[i].type);
    EXPECT_EQ(back->sensors[i].T_vehicle_sensor.ToVector(),
              info.sensors[i].T_vehicle_sensor.ToVector());
    EXPECT_EQ(back->sensors[i].sigma_azimuth_rad, info.sensors[i].sigma_azimuth_rad);
  }
  EXPECT_EQ(back->vehicle.wheelbase_m, 2.6);
  ASSERT_TRUE(WriteDriveInfo(dir, *back).ok());
  EXPECT_EQ(testing::ReadFileOrDie(dir + "/drive.json"), first);
  // Wheel and IMU carry no mounting, as in the spec's example.
  EXPECT_THAT(first, HasSubstr("\"id\": 40,\n      \"type\": \"wheel\"\n    }"));
}

TEST(DriveInfo, WritingRejectsWhatCannotBeRead) {
  const std::string dir = testing::MakeTempDir("io_drive_json_bad");
  DriveInfo info = testing::SmallDriveInfo();
  info.sensors[1].id = info.sensors[0].id;
  EXPECT_THAT(WriteDriveInfo(dir, info).message(), HasSubstr("already used"));
  info = testing::SmallDriveInfo();
  info.sensors[0].max_range_m = std::nan("");
  EXPECT_THAT(WriteDriveInfo(dir, info).message(), HasSubstr("'max_range_m' is a null"));
  info = testing::SmallDriveInfo();
  info.origin.lat_deg = 100;
  EXPECT_THAT(WriteDriveInfo(dir, info).message(), HasSubstr("origin"));
}

}  // namespace
}  // namespace rl::io
