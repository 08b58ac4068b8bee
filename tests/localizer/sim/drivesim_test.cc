// End-to-end tests of the drivesim command: every scenario writes a drive that the drive-log
// reader accepts; the same seed gives the same bytes, another seed another drive.

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/json.h"
#include "common/landmark_map.h"
#include "localizer/io/drive_log.h"
#include "localizer/io/drive_validation.h"
#include "tests/helpers/sim_scenes.h"
#include "tests/helpers/test_paths.h"

namespace rl::sim {
namespace {

using testing::ReadFileBytes;
using testing::RunDrivesim;

const std::vector<std::string> kFiles = {"drive.json", "radar.csv",  "landmarks.csv", "wheel.csv",
                                         "imu.csv",    "gnss.csv",   "truth.csv",     "map.geojson",
                                         "world.geojson", "truth_calibration.json", "sim.json"};

std::string Generate(const std::string& scenario, const std::string& vehicle, int seed, double duration_s) {
  const std::string dir = rl::testing::MakeTempDir("rl_drivesim") + "/drive";
  std::string output;
  const int rc = RunDrivesim({"--scenario", scenario, "--vehicle", vehicle, "--seed", std::to_string(seed),
                              "--duration", std::to_string(duration_s), "--out", dir},
                             &output);
  EXPECT_EQ(rc, 0) << output;
  return dir;
}

void ExpectReadableDrive(const std::string& dir, int expected_radars) {
  const io::DriveValidation v = io::ValidateDrive(dir);
  for (const auto& e : v.errors) ADD_FAILURE() << e.ToString();
  ASSERT_TRUE(v.info.has_value());
  int radars = 0;
  for (const auto& s : v.info->sensors) radars += s.type == SensorType::kRadar ? 1 : 0;
  EXPECT_EQ(radars, expected_radars);
  auto log = io::DriveLog::Open(dir);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto scans = log->ReadAllRadar();
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  EXPECT_GT(scans->size(), 10u * expected_radars);
  auto truth = log->ReadAllTruth();
  ASSERT_TRUE(truth.ok());
  ASSERT_GT(truth->size(), 100u);
  EXPECT_NEAR((*truth)[1].t.seconds - (*truth)[0].t.seconds, 0.01, 1e-9);  // 100 Hz.
  EXPECT_TRUE((*truth)[0].vx_mps.has_value() && (*truth)[0].vy_mps.has_value() && (*truth)[0].yaw_rate_radps.has_value());
  auto gnss = log->ReadAllGnss();
  ASSERT_TRUE(gnss.ok());
  EXPECT_FALSE(gnss->empty());
  auto landmarks = log->ReadAllLandmarks();
  ASSERT_TRUE(landmarks.ok());
  EXPECT_FALSE(landmarks->empty());
  // The prior map parses; the world file marks the non-map objects.
  std::vector<SkippedFeature> skipped;
  auto map = ParseLandmarkMapGeoJson(ReadFileBytes(dir + "/map.geojson"), &skipped);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_TRUE(skipped.empty());
  EXPECT_GT(map->features.size(), 10u);
  for (const auto& f : map->features) ASSERT_TRUE(f.sigma_m.has_value());
  auto world = json::Parse(ReadFileBytes(dir + "/world.geojson"));
  ASSERT_TRUE(world.ok());
  EXPECT_GT(world->Find("features")->size(), 10u);
  auto cal = json::Parse(ReadFileBytes(dir + "/truth_calibration.json"));
  ASSERT_TRUE(cal.ok());
  EXPECT_EQ(cal->Find("sensors")->size(), static_cast<size_t>(expected_radars));
}

TEST(Drivesim, ShortCityCarDriveIsReadableByTheDriveLogReader) {
  ExpectReadableDrive(Generate("city", "car", 3, 6.0), 6);
}

TEST(Drivesim, ShortTerminalTruckDriveIsReadable) { ExpectReadableDrive(Generate("terminal", "truck", 3, 6.0), 4); }

TEST(Drivesim, ShortKarlsruheDriveIsReadable) { ExpectReadableDrive(Generate("karlsruhe", "car", 3, 6.0), 6); }

TEST(Drivesim, SameSeedGivesTheSameBytes) {
  const std::string a = Generate("city", "car", 5, 4.0);
  const std::string b = Generate("city", "car", 5, 4.0);
  for (const auto& f : kFiles) {
    const std::string fa = ReadFileBytes(a + "/" + f);
    ASSERT_FALSE(fa.empty()) << f;
    EXPECT_TRUE(fa == ReadFileBytes(b + "/" + f)) << f << " differs between two runs with the same seed";
  }
}

TEST(Drivesim, DifferentSeedsGiveDifferentDrives) {
  const std::string a = Generate("terminal", "truck", 1, 3.0);
  const std::string b = Generate("terminal", "truck", 2, 3.0);
  for (const std::string f : {"radar.csv", "truth.csv", "map.geojson", "truth_calibration.json"}) {
    EXPECT_NE(ReadFileBytes(a + "/" + f), ReadFileBytes(b + "/" + f)) << f;
  }
}

TEST(Drivesim, NominalMountingInDriveJsonDiffersFromTheTruth) {
  const std::string dir = Generate("city", "truck", 4, 2.0);
  auto info = io::ReadDriveInfo(dir);
  ASSERT_TRUE(info.ok());
  auto cal = json::Parse(ReadFileBytes(dir + "/truth_calibration.json"));
  ASSERT_TRUE(cal.ok());
  for (const auto& s : cal->Find("sensors")->as_array()) {
    const SensorInfo* nominal = info->FindSensor(SensorId(static_cast<int>(s.Find("id")->as_number())));
    ASSERT_NE(nominal, nullptr);
    const double dyaw = std::abs(s.Find("yaw")->as_number() - nominal->T_vehicle_sensor.yaw());
    EXPECT_GE(dyaw, 0.0087 - 1e-9);
    EXPECT_LE(dyaw, 0.0262);
    const double dpos = std::hypot(s.Find("x")->as_number() - nominal->T_vehicle_sensor.x(),
                                   s.Find("y")->as_number() - nominal->T_vehicle_sensor.y());
    EXPECT_GE(dpos, 0.02 - 1e-9);
    EXPECT_LE(dpos, 0.05 + 1e-9);
  }
}

TEST(Drivesim, BadArgumentsGiveClearErrors) {
  std::string out;
  EXPECT_EQ(RunDrivesim({"--scenario", "moon", "--out", "/tmp/x"}, &out), 2);
  EXPECT_NE(out.find("unknown scenario 'moon'"), std::string::npos) << out;
  EXPECT_EQ(RunDrivesim({"--vehicle", "bike", "--out", "/tmp/x"}, &out), 2);
  EXPECT_NE(out.find("unknown vehicle 'bike'"), std::string::npos) << out;
  EXPECT_EQ(RunDrivesim({"--scenario", "karlsruhe", "--map", "/nonexistent/map.osm", "--out", "/tmp/x"}, &out), 1);
  EXPECT_NE(out.find("/nonexistent/map.osm"), std::string::npos) << out;
  EXPECT_NE(out.find("--map"), std::string::npos) << out;
  EXPECT_EQ(RunDrivesim({"--help"}, &out), 0);
  EXPECT_NE(out.find("--scenario"), std::string::npos);
}

TEST(Drivesim, MakeWorldReproducesTheBundledCityExcerpt) {
  RL_REQUIRE_SHARED_DATA();
  const std::string out = rl::testing::MakeTempDir("rl_make_world") + "/world.geojson";
  std::string log;
  ASSERT_EQ(RunDrivesim({"make-world", "--osm", rl::testing::SharedDataDir() + "/osm_hamburg/hamburg_city_1km2.geojson",
                         "--out", out, "--source",
                         "shared/data/osm_hamburg/hamburg_city_1km2.geojson (OSM, Geofabrik hamburg-latest ~April 2023, "
                         "via hauke96/master-thesis@9f2b2c4)"},
                        &log),
            0)
      << log;
  const std::string bundled = ReadFileBytes(rl::testing::SourceDir() + "/localizer/sim/data/hamburg_1km2_world.geojson");
  EXPECT_LT(bundled.size(), 1500000u);
  EXPECT_TRUE(ReadFileBytes(out) == bundled) << "the bundled excerpt is not what make-world makes from the extract";
}

}  // namespace
}  // namespace rl::sim
