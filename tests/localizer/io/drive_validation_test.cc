// ValidateDrive and the `localizer validate-drive` command on valid and broken drives.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "localizer/io/drive_validation.h"
#include "tests/helpers/drive_log_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::io {
namespace {

using ::testing::HasSubstr;

const StreamSummary& SummaryOf(const DriveValidation& v, Stream s) {
  for (const StreamSummary& summary : v.streams) {
    if (summary.stream == s) return summary;
  }
  ADD_FAILURE() << "no summary";
  return v.streams.front();
}

TEST(DriveValidation, SmallDriveCountsEveryStreamAndSensor) {
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_validate"));
  const DriveValidation v = ValidateDrive(dir);
  ASSERT_TRUE(v.ok()) << FormatValidationReport(v);
  const StreamSummary& radar = SummaryOf(v, Stream::kRadar);
  EXPECT_EQ(radar.rows, 7);
  EXPECT_EQ(radar.scans, 4);
  ASSERT_EQ(radar.sensors.size(), 2u);
  EXPECT_EQ(radar.sensors[0].sensor, SensorId(1));
  EXPECT_EQ(radar.sensors[0].rows, 5);
  EXPECT_EQ(radar.sensors[0].scans, 2);
  EXPECT_EQ(radar.sensors[1].rows, 2);
  EXPECT_EQ(*radar.first_t, 10.0);
  EXPECT_EQ(*radar.last_t, 10.07);
  const StreamSummary& landmarks = SummaryOf(v, Stream::kLandmarks);
  EXPECT_EQ(landmarks.rows, 3);
  ASSERT_EQ(landmarks.sensors.size(), 2u);  // Lidar 10 and camera 20.
  EXPECT_EQ(SummaryOf(v, Stream::kFeatures).rows, 3);
  EXPECT_EQ(*v.first_t(), 10.0);
  EXPECT_EQ(*v.last_t(), 11.0);
  const std::string report = FormatValidationReport(v);
  EXPECT_THAT(report, HasSubstr("radar.csv"));
  EXPECT_THAT(report, HasSubstr("  sensor 1"));
  EXPECT_THAT(report, HasSubstr("time span 10.000 .. 11.000 s (1.000 s)"));
  EXPECT_THAT(report, HasSubstr("\nOK\n"));
}

TEST(DriveValidation, ReportsTheFirstErrorOfEachBrokenFile) {
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_validate_bad"));
  testing::WriteFileOrDie(dir + "/wheel.csv", "t,speed\n1,2\n2,x\n3,y\n");
  testing::WriteFileOrDie(dir + "/truth.csv", "t,east,north\n1,2,3\n");
  const DriveValidation v = ValidateDrive(dir);
  ASSERT_FALSE(v.ok());
  ASSERT_EQ(v.errors.size(), 2u);
  EXPECT_THAT(v.errors[0].message(), HasSubstr("wheel.csv:3: column 'speed': 'x' is not a number"));
  EXPECT_THAT(v.errors[1].message(), HasSubstr("truth.csv:1: missing required column 'yaw'"));
  EXPECT_EQ(SummaryOf(v, Stream::kWheel).rows, 1);  // Rows before the error.
  EXPECT_EQ(SummaryOf(v, Stream::kRadar).rows, 7);  // Other streams are still read.
  EXPECT_THAT(FormatValidationReport(v), HasSubstr("FAILED: 2 error(s)"));
}

TEST(DriveValidation, MissingMapIsAnError) {
  const std::string dir = testing::MakeTempDir("io_validate_map");
  testing::WriteFileOrDie(dir + "/drive.json", R"({"format": "rl-drive/1",
      "origin": {"lat": 1, "lon": 2}, "sensors": [], "map": "map.geojson"})");
  const DriveValidation v = ValidateDrive(dir);
  ASSERT_EQ(v.errors.size(), 1u);
  EXPECT_THAT(v.errors[0].message(), HasSubstr("map.geojson: cannot open"));
}

TEST(DriveValidation, RealDrivesAreValid) {
  RL_REQUIRE_SHARED_DATA();
  for (const std::string& dir : testing::RealDriveDirs()) {
    const DriveValidation v = ValidateDrive(dir);
    EXPECT_TRUE(v.ok()) << FormatValidationReport(v);
    if (v.map_path) {
      EXPECT_EQ(v.map_features, 15) << dir;  // The MRCLAM maps.
    }
  }
}

#ifdef RL_IO_HAVE_LOCALIZER_BINARY
// Runs `localizer validate-drive`; its exit code and output.
int RunValidate(const std::string& args, std::string* output) {
  const std::string command =
      testing::BinaryDir() + "/bin/localizer validate-drive " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buf[4096];
  output->clear();
  while (size_t n = fread(buf, 1, sizeof(buf), pipe)) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ValidateDriveCommand, ExitsZeroOnAValidDriveAndOneOnABrokenOne) {
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_cmd"));
  std::string out;
  EXPECT_EQ(RunValidate("--drive " + dir, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("OK"));
  testing::WriteFileOrDie(dir + "/radar.csv", "t,sensor,range,azimuth,doppler\n1,9,1,0,0\n");
  EXPECT_EQ(RunValidate("--drive " + dir, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("radar.csv:2: column 'sensor': sensor 9 is not in drive.json"));
  EXPECT_EQ(RunValidate("", &out), 2) << out;
  EXPECT_EQ(RunValidate("--help", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("--drive"));
}
#endif

}  // namespace
}  // namespace rl::io
