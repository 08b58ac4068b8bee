// Reads every real drive under ../shared/data/drives and checks counts, time ranges and sensor
// ids against a naive line-by-line scan of the same files (std::getline + std::stod) and
// against the figures of the data README.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "localizer/io/drive_log.h"
#include "tests/helpers/drive_log_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::io {
namespace {

// What a naive reading of a CSV file finds.
struct NaiveScan {
  int64_t rows = 0;
  double min_t = INFINITY;
  double max_t = -INFINITY;
  std::set<int> sensors;
  std::set<std::pair<int, double>> scans;  // (sensor, t) of radar rows.
};

NaiveScan ScanFile(const std::string& path) {
  NaiveScan scan;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) header.push_back(f);
  const int t_col = 0;
  int sensor_col = -1;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "sensor") sensor_col = static_cast<int>(i);
  }
  EXPECT_EQ(header[t_col], "t") << path;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    const double t = std::stod(fields[t_col]);
    ++scan.rows;
    scan.min_t = std::min(scan.min_t, t);
    scan.max_t = std::max(scan.max_t, t);
    if (sensor_col >= 0) {
      const int sensor = std::stoi(fields[sensor_col]);
      scan.sensors.insert(sensor);
      scan.scans.insert({sensor, t});
    }
  }
  return scan;
}

// Times and sensors of the records a reader gave.
struct Seen {
  int64_t rows = 0;
  double min_t = INFINITY;
  double max_t = -INFINITY;
  std::set<int> sensors;
  void Add(double t) {
    ++rows;
    min_t = std::min(min_t, t);
    max_t = std::max(max_t, t);
  }
};

template <typename Reader, typename Record>
Seen ReadStream(StatusOr<Reader> reader_or) {
  Seen seen;
  EXPECT_TRUE(reader_or.ok()) << reader_or.status().ToString();
  if (!reader_or.ok()) return seen;
  Reader reader = std::move(reader_or).value();
  Record record;
  while (true) {
    StatusOr<bool> more = reader.Next(&record);
    EXPECT_TRUE(more.ok()) << more.status().ToString();
    if (!more.ok() || !*more) break;
    seen.Add(record.t.seconds);
    if constexpr (std::is_same_v<Record, LandmarkObservation>) {
      seen.sensors.insert(record.sensor.value());
    }
  }
  return seen;
}

void ExpectMatches(const Seen& seen, const NaiveScan& naive, const std::string& what) {
  EXPECT_EQ(seen.rows, naive.rows) << what;
  EXPECT_EQ(seen.min_t, naive.min_t) << what;
  EXPECT_EQ(seen.max_t, naive.max_t) << what;
}

// The facts of ../shared/data/drives/README.md.
struct Expected {
  std::set<Stream> streams;
  std::set<int> sensor_ids_in_stream;  // radar.csv or landmarks.csv sensors.
  double duration_s;                   // Of the longest stream, +-1 s.
  int64_t truth_rows = -1;             // -1: not stated.
  bool has_map = false;
};

const std::map<std::string, Expected>& ExpectedDrives() {
  using S = Stream;
  static const std::map<std::string, Expected> k = {
      {"radarscenes_seq105", {{S::kRadar, S::kTruth}, {1, 2, 3, 4}, 14.0}},
      {"radarscenes_seq108", {{S::kRadar, S::kTruth}, {1, 2, 3, 4}, 12.0}},
      {"nuscenes_scene0061",
       {{S::kRadar, S::kWheel, S::kImu, S::kTruth}, {1, 2, 3, 4, 5}, 10.0}},
      {"mrclam1_robot1", {{S::kWheel, S::kLandmarks, S::kTruth}, {10}, 1490.5, 128, true}},
      {"mrclam1_robot2", {{S::kWheel, S::kLandmarks, S::kTruth}, {10}, 1489.4, 139, true}},
      {"mrclam1_robot3", {{S::kWheel, S::kLandmarks, S::kTruth}, {10}, 1487.8, 261, true}},
      {"mrclam1_robot4", {{S::kWheel, S::kLandmarks, S::kTruth}, {10}, 1490.6, 30, true}},
      {"mrclam1_robot5", {{S::kWheel, S::kLandmarks, S::kTruth}, {10}, 1489.1, 257, true}},
      {"victoria_park", {{S::kWheel, S::kGnss, S::kLandmarks}, {10}, 1549.6}},
  };
  return k;
}

TEST(RealDrives, EveryDriveFolderIsKnownToTheseTests) {
  RL_REQUIRE_SHARED_DATA();
  const auto dirs = testing::RealDriveDirs();
  ASSERT_FALSE(dirs.empty());
  for (const auto& dir : dirs) {
    const std::string name = std::filesystem::path(dir).filename().string();
    EXPECT_TRUE(ExpectedDrives().count(name)) << "new drive " << name << ": add its facts";
  }
}

class RealDriveTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RealDriveTest, EveryStreamReadsAndAgreesWithANaiveScan) {
  RL_REQUIRE_SHARED_DATA();
  const std::string dir = testing::SharedDataDir() + "/drives/" + GetParam();
  const Expected& expected = ExpectedDrives().at(GetParam());
  StatusOr<DriveLog> log_or = DriveLog::Open(dir);
  ASSERT_TRUE(log_or.ok()) << log_or.status().ToString();
  const DriveLog& log = *log_or;
  EXPECT_EQ(log.info().format, "rl-drive/1");
  EXPECT_EQ(log.info().name, GetParam());
  EXPECT_EQ(log.MapPath().has_value(), expected.has_map);
  if (log.MapPath()) {
    EXPECT_TRUE(std::filesystem::exists(*log.MapPath()));
  }

  for (const Stream s : kAllStreams) {
    EXPECT_EQ(log.Has(s), expected.streams.count(s) == 1) << StreamFileName(s);
  }
  double min_t = INFINITY, max_t = -INFINITY;
  for (const Stream s : expected.streams) {
    const std::string what = GetParam() + "/" + std::string(StreamFileName(s));
    const NaiveScan naive = ScanFile(log.PathOf(s));
    ASSERT_GT(naive.rows, 0) << what;
    min_t = std::min(min_t, naive.min_t);
    max_t = std::max(max_t, naive.max_t);
    Seen seen;
    switch (s) {
      case Stream::kRadar: {
        StatusOr<RadarScanReader> reader = log.OpenRadar();
        ASSERT_TRUE(reader.ok()) << reader.status().ToString();
        RadarScan scan;
        int64_t scans = 0;
        while (true) {
          StatusOr<bool> more = reader->Next(&scan);
          ASSERT_TRUE(more.ok()) << more.status().ToString();
          if (!*more) break;
          ++scans;
          ASSERT_FALSE(scan.detections.empty());
          for (size_t i = 0; i < scan.detections.size(); ++i) seen.Add(scan.t.seconds);
          seen.sensors.insert(scan.sensor.value());
          EXPECT_EQ(log.info().FindSensor(scan.sensor)->type, SensorType::kRadar);
        }
        // One scan per distinct (sensor, t): the rows of each scan are consecutive.
        EXPECT_EQ(scans, static_cast<int64_t>(naive.scans.size())) << what;
        break;
      }
      case Stream::kWheel: seen = ReadStream<WheelReader, WheelSample>(log.OpenWheel()); break;
      case Stream::kImu: seen = ReadStream<ImuReader, ImuSample>(log.OpenImu()); break;
      case Stream::kGnss: seen = ReadStream<GnssReader, GnssFix>(log.OpenGnss()); break;
      case Stream::kLandmarks:
        seen = ReadStream<LandmarkReader, LandmarkObservation>(log.OpenLandmarks());
        break;
      case Stream::kTruth:
        seen = ReadStream<TruthReader, TruthSample>(log.OpenTruth());
        if (expected.truth_rows >= 0) {
          EXPECT_EQ(seen.rows, expected.truth_rows) << what;
        }
        break;
      default: FAIL() << "no real drive has " << what;
    }
    ExpectMatches(seen, naive, what);
    if (s == Stream::kRadar || s == Stream::kLandmarks) {
      EXPECT_EQ(seen.sensors, naive.sensors) << what;
      EXPECT_EQ(seen.sensors, expected.sensor_ids_in_stream) << what;
    }
  }
  EXPECT_NEAR(max_t - min_t, expected.duration_s, 1.0) << GetParam();
}

TEST_P(RealDriveTest, ReadAllGivesTheSameRecordsAsStreaming) {
  RL_REQUIRE_SHARED_DATA();
  StatusOr<DriveLog> log = DriveLog::Open(testing::SharedDataDir() + "/drives/" + GetParam());
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto radar = log->ReadAllRadar();
  ASSERT_TRUE(radar.ok()) << radar.status().ToString();
  int64_t detections = 0;
  for (const RadarScan& scan : *radar) detections += static_cast<int64_t>(scan.detections.size());
  if (log->Has(Stream::kRadar)) {
    EXPECT_EQ(detections, ScanFile(log->PathOf(Stream::kRadar)).rows);
  } else {
    EXPECT_TRUE(radar->empty());
  }
  auto truth = log->ReadAllTruth();
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  if (log->Has(Stream::kTruth)) {
    EXPECT_EQ(static_cast<int64_t>(truth->size()), ScanFile(log->PathOf(Stream::kTruth)).rows);
  }
  auto wheel = log->ReadAllWheel();
  ASSERT_TRUE(wheel.ok()) << wheel.status().ToString();
  auto imu = log->ReadAllImu();
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  auto gnss = log->ReadAllGnss();
  ASSERT_TRUE(gnss.ok()) << gnss.status().ToString();
  auto landmarks = log->ReadAllLandmarks();
  ASSERT_TRUE(landmarks.ok()) << landmarks.status().ToString();
  // Localizer outputs are not part of the real drives.
  EXPECT_FALSE(log->OpenPoses().ok());
  auto poses = log->ReadAllPoses();
  ASSERT_TRUE(poses.ok());
  EXPECT_TRUE(poses->empty());
}

std::vector<std::string> DriveNames() {
  std::vector<std::string> names;
  for (const auto& [name, expected] : ExpectedDrives()) names.push_back(name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(AllDrives, RealDriveTest, ::testing::ValuesIn(DriveNames()),
                         [](const auto& info) { return info.param; });

TEST(RealDrives, RadarScenesValuesMatchTheFirstAndLastRows) {
  RL_REQUIRE_SHARED_DATA();
  StatusOr<DriveLog> log =
      DriveLog::Open(testing::SharedDataDir() + "/drives/radarscenes_seq105");
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto scans = log->ReadAllRadar();
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  ASSERT_FALSE(scans->empty());
  // First data rows: "25.025747,3,15.654987,0.14686526,-13.48209,-14.952122,static".
  const RadarScan& first = scans->front();
  EXPECT_EQ(first.t.seconds, 25.025747);
  EXPECT_EQ(first.sensor, SensorId(3));
  EXPECT_EQ(first.detections[0].range_m, 15.654987);
  EXPECT_EQ(first.detections[0].azimuth_rad, 0.14686526);
  EXPECT_EQ(first.detections[0].doppler_mps, -13.48209);
  EXPECT_EQ(*first.detections[0].rcs_dbsm, -14.952122);
  EXPECT_EQ(first.detections[0].label, RadarDetection::Label::kStatic);
  // Last row: "38.998425999999995,4,15.816223,0.7089965,10.854987,-19.966793,static".
  const RadarScan& last = scans->back();
  EXPECT_EQ(last.t.seconds, 38.998425999999995);
  EXPECT_EQ(last.sensor, SensorId(4));
  EXPECT_EQ(last.detections.back().doppler_mps, 10.854987);

  auto truth = log->ReadAllTruth();
  ASSERT_TRUE(truth.ok());
  // "25.02998,2097.60009765625,501.8999938964844,-0.163013756275177,15.994999885559082,..."
  EXPECT_EQ(truth->front().T_map_vehicle.x(), 2097.60009765625);
  EXPECT_EQ(truth->front().T_map_vehicle.yaw(), -0.163013756275177);
  EXPECT_EQ(*truth->front().vx_mps, 15.994999885559082);
}

}  // namespace
}  // namespace rl::io
