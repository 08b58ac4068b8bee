// Broken drive logs are rejected with a message that names the file, the line and the column.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "localizer/io/drive_log.h"
#include "tests/helpers/drive_log_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::io {
namespace {

using ::testing::HasSubstr;
using testing::WriteFileOrDie;

// Reads the whole of one stream of a drive; the first error, or Ok.
Status ReadStream(const std::string& dir, Stream s) {
  StatusOr<DriveLog> log = DriveLog::Open(dir);
  if (!log.ok()) return log.status();
  Status status;
  switch (s) {
    case Stream::kRadar: status = log->ReadAllRadar().status(); break;
    case Stream::kWheel: status = log->ReadAllWheel().status(); break;
    case Stream::kImu: status = log->ReadAllImu().status(); break;
    case Stream::kGnss: status = log->ReadAllGnss().status(); break;
    case Stream::kLandmarks: status = log->ReadAllLandmarks().status(); break;
    case Stream::kTruth: status = log->ReadAllTruth().status(); break;
    case Stream::kPoses: status = log->ReadAllPoses().status(); break;
    case Stream::kOdometry: status = log->ReadAllOdometry().status(); break;
    case Stream::kFeatures: status = log->ReadAllFeatures().status(); break;
  }
  return status;
}

// A valid small drive whose `stream` file is replaced by `text`; the error of reading it.
Status ReadBroken(Stream stream, const std::string& text) {
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_broken"));
  WriteFileOrDie(dir + "/" + std::string(StreamFileName(stream)), text);
  return ReadStream(dir, stream);
}

std::string Message(const Status& s) { return s.ok() ? "OK" : s.message(); }

TEST(BrokenFiles, TheSmallDriveItselfIsValid) {
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_valid"));
  for (const Stream s : kAllStreams) {
    EXPECT_TRUE(ReadStream(dir, s).ok()) << Message(ReadStream(dir, s));
  }
}

TEST(BrokenFiles, MissingRequiredColumnIsNamed) {
  const Status s = ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,rcs\n10.0,1,12.5,0.1,-3\n");
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:1: missing required column 'doppler'"));
  const Status t = ReadBroken(Stream::kTruth, "t,east,yaw\n1,2,3\n");
  EXPECT_THAT(Message(t), HasSubstr("truth.csv:1: missing required column 'north'"));
}

TEST(BrokenFiles, TextInANumberNamesLineAndColumn) {
  const Status s = ReadBroken(Stream::kRadar,
                              "t,sensor,range,azimuth,doppler\n10.0,1,12.5,0.1,-3\n"
                              "10.0,1,12.5,0.1,abc\n");
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:3: column 'doppler': 'abc' is not a number"));
  // A number followed by text is not a number either.
  const Status t = ReadBroken(Stream::kWheel, "t,speed\n1.0,5.0m\n");
  EXPECT_THAT(Message(t), HasSubstr("wheel.csv:2: column 'speed': '5.0m' is not a number"));
  const Status sign = ReadBroken(Stream::kWheel, "t,speed\n1.0,+-5\n");
  EXPECT_THAT(Message(sign), HasSubstr("wheel.csv:2: column 'speed': '+-5' is not a number"));
  EXPECT_TRUE(ReadBroken(Stream::kWheel, "t,speed\n+1.0,+5e-1\n").ok());
  const Status hex = ReadBroken(Stream::kImu, "t,yaw_rate\n1.0,0x10\n");
  EXPECT_THAT(Message(hex), HasSubstr("imu.csv:2: column 'yaw_rate': '0x10' is not a number"));
}

TEST(BrokenFiles, NanAndInfinityAreRejected) {
  for (const std::string bad : {"nan", "NaN", "inf", "-inf", "infinity"}) {
    const Status s = ReadBroken(Stream::kWheel, "t,speed,yaw_rate\n1.0,5.0,0\n2.0," + bad + ",0\n");
    EXPECT_THAT(Message(s), HasSubstr("wheel.csv:3: column 'speed': '" + bad +
                                      "' is not a finite number"));
  }
  const Status t = ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,doppler\nnan,1,1,0,0\n");
  EXPECT_THAT(Message(t), HasSubstr("radar.csv:2: column 't': 'nan' is not a finite number"));
}

TEST(BrokenFiles, TimesGoingBackwardsInAStreamAreRejected) {
  const Status s = ReadBroken(Stream::kWheel, "t,speed\n1.0,5\n2.0,5\n1.5,5\n");
  EXPECT_THAT(Message(s), HasSubstr("wheel.csv:4: column 't': 1.5 is earlier than 2 on line 3 "
                                    "(times must not go backwards in wheel.csv)"));
  const Status t = ReadBroken(Stream::kTruth, "t,east,north,yaw\n1,0,0,0\n0.5,0,0,0\n");
  EXPECT_THAT(Message(t), HasSubstr("truth.csv:3: column 't'"));
  EXPECT_THAT(Message(t), HasSubstr("times must not go backwards in truth.csv"));
  // Equal times are fine (several landmarks or features at one instant).
  EXPECT_TRUE(ReadBroken(Stream::kWheel, "t,speed\n1.0,5\n1.0,6\n").ok());
}

TEST(BrokenFiles, RadarTimesGoingBackwardsWithinASensorAreRejected) {
  const Status s = ReadBroken(Stream::kRadar,
                              "t,sensor,range,azimuth,doppler\n"
                              "10.0,1,5,0,0\n10.05,1,5,0,0\n10.02,1,5,0,0\n");
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:4: column 't': 10.02 is earlier than 10.05 on "
                                    "line 3 (times must not go backwards within sensor 1)"));
  // Radars are not synchronised: another sensor may scan at an earlier time.
  EXPECT_TRUE(ReadBroken(Stream::kRadar,
                         "t,sensor,range,azimuth,doppler\n"
                         "10.05,1,5,0,0\n10.02,2,5,0,0\n10.1,1,5,0,0\n10.07,2,5,0,0\n")
                  .ok());
}

TEST(BrokenFiles, RadarScanWhoseRowsAreNotConsecutiveIsRejected) {
  const Status s = ReadBroken(Stream::kRadar,
                              "t,sensor,range,azimuth,doppler\n"
                              "10.0,1,5,0,0\n10.0,2,5,0,0\n10.0,1,6,0,0\n");
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:4: column 't': the scan of sensor 1 at t=10 "
                                    "continues after rows of other scans"));
}

TEST(BrokenFiles, UnknownSensorIdIsRejected) {
  const Status s =
      ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,doppler\n10.0,1,5,0,0\n10.1,7,5,0,0\n");
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:3: column 'sensor': sensor 7 is not in drive.json"));
  const Status l = ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0\n1,99,point,1,2\n");
  EXPECT_THAT(Message(l),
              HasSubstr("landmarks.csv:2: column 'sensor': sensor 99 is not in drive.json"));
  const Status f = ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,doppler\n1,1.5,5,0,0\n");
  EXPECT_THAT(Message(f), HasSubstr("radar.csv:2: column 'sensor': '1.5' is not an integer"));
}

TEST(BrokenFiles, SensorOfTheWrongTypeIsRejected) {
  const Status s = ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,doppler\n10.0,10,5,0,0\n");
  EXPECT_THAT(Message(s),
              HasSubstr("radar.csv:2: column 'sensor': sensor 10 is a lidar, not a radar"));
  const Status l = ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0\n1,40,point,1,2\n");
  EXPECT_THAT(Message(l), HasSubstr("landmarks.csv:2: column 'sensor': sensor 40 is a wheel"));
  // A radar may report landmarks (any sensor that observes the surroundings).
  EXPECT_TRUE(ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0\n1,2,point,1,2\n").ok());
}

TEST(BrokenFiles, TruncatedLastLineIsRejected) {
  const std::string text = testing::SmallRadarCsv();
  const std::string truncated = text.substr(0, text.size() - 17);  // Cut inside the last row.
  const Status s = ReadBroken(Stream::kRadar, truncated);
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:8: 4 fields where the header has 7 (the row ends "
                                    "at column 'azimuth'); the last line has no newline: "
                                    "truncated file?"));
  // A complete last row without its newline is accepted.
  EXPECT_TRUE(ReadBroken(Stream::kRadar, text.substr(0, text.size() - 1)).ok());
}

TEST(BrokenFiles, WrongRowLengthAndEmptyLinesAreRejected) {
  const Status more = ReadBroken(Stream::kWheel, "t,speed\n1,2\n2,3,4\n");
  EXPECT_THAT(Message(more), HasSubstr("wheel.csv:3: 3 fields where the header has 2"));
  const Status fewer = ReadBroken(Stream::kImu, "t,yaw_rate,ax,ay\n1,0.1,0,0\n2,0.1\n");
  EXPECT_THAT(Message(fewer), HasSubstr("imu.csv:3: 2 fields where the header has 4 (the row "
                                        "ends at column 'yaw_rate')"));
  const Status empty = ReadBroken(Stream::kWheel, "t,speed\n1,2\n\n2,3\n");
  EXPECT_THAT(Message(empty), HasSubstr("wheel.csv:3: empty line"));
  const Status nothing = ReadBroken(Stream::kWheel, "");
  EXPECT_THAT(Message(nothing), HasSubstr("wheel.csv:1: empty file, expected a header row"));
  const Status twice = ReadBroken(Stream::kWheel, "t,speed,t\n1,2,1\n");
  EXPECT_THAT(Message(twice), HasSubstr("wheel.csv:1: column 't' appears twice"));
}

TEST(BrokenFiles, EmptyRequiredFieldIsRejected) {
  const Status s = ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,doppler\n1,1,,0,0\n");
  EXPECT_THAT(Message(s), HasSubstr("radar.csv:2: column 'range': empty field"));
  const Status l = ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0\n1,10,,1,2\n");
  EXPECT_THAT(Message(l), HasSubstr("landmarks.csv:2: column 'kind': empty field"));
}

TEST(BrokenFiles, UnknownLabelKindClassAndStatusAreRejected) {
  EXPECT_THAT(Message(ReadBroken(Stream::kRadar,
                                 "t,sensor,range,azimuth,doppler,label\n1,1,5,0,0,parked\n")),
              HasSubstr("radar.csv:2: column 'label': 'parked' is not a label (static, moving)"));
  EXPECT_THAT(Message(ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0\n1,10,circle,1,2\n")),
              HasSubstr("landmarks.csv:2: column 'kind': 'circle' is not a kind (point, line)"));
  EXPECT_THAT(
      Message(ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0,class\n1,10,point,1,2,lamp\n")),
      HasSubstr("landmarks.csv:2: column 'class': 'lamp' is not a class (pole, tree"));
  EXPECT_THAT(Message(ReadBroken(Stream::kOdometry, "t,vx,vy,yaw_rate,status\n1,0,0,0,good\n")),
              HasSubstr("odometry.csv:2: column 'status': 'good' is not a status"));
  EXPECT_THAT(Message(ReadBroken(Stream::kFeatures, "t,kind,x0,y0\n1,plane,0,0\n")),
              HasSubstr("features.csv:2: column 'kind': 'plane' is not a kind"));
}

TEST(BrokenFiles, LineWithoutItsEndPointIsRejected) {
  EXPECT_THAT(Message(ReadBroken(Stream::kLandmarks, "t,sensor,kind,x0,y0\n1,10,line,1,2\n")),
              HasSubstr("landmarks.csv:2: column 'x1': required for kind=line"));
  EXPECT_THAT(Message(ReadBroken(Stream::kFeatures, "t,kind,x0,y0,x1,y1\n1,line,1,2,3,\n")),
              HasSubstr("features.csv:2: column 'y1': required for kind=line"));
}

TEST(BrokenFiles, OutOfRangeValuesAreRejected) {
  EXPECT_THAT(Message(ReadBroken(Stream::kGnss, "t,lat,lon\n1,91.0,9.9\n")),
              HasSubstr("gnss.csv:2: column 'lat': latitude beyond +-90"));
  EXPECT_THAT(Message(ReadBroken(Stream::kRadar, "t,sensor,range,azimuth,doppler\n1,1,-2,0,0\n")),
              HasSubstr("radar.csv:2: column 'range': -2 is negative"));
  EXPECT_THAT(Message(ReadBroken(Stream::kFeatures, "t,kind,x0,y0,n_points\n1,point,1,2,-3\n")),
              HasSubstr("features.csv:2: column 'n_points': -3 is not a point count"));
  EXPECT_THAT(Message(ReadBroken(Stream::kPoses, "t,east,north,yaw,cov_ee,cov_en,cov_nn,cov_yy\n"
                                                 "1,0,0,0,0.1,,0.1,0.01\n")),
              HasSubstr("poses.csv:2: column 'cov_en': empty while other covariance fields"));
}

TEST(BrokenFiles, ColumnsInAnyOrderAndUnknownColumnsAreAccepted) {
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_order"));
  WriteFileOrDie(dir + "/radar.csv",
                 "label,doppler,weather,azimuth,sensor,range,t\r\n"
                 "moving,-1.5,rain,0.25,2,30.5,4.5\r\n"
                 " static , -1.25 ,dry, 0.5,2,31,4.5\r\n");
  StatusOr<DriveLog> log = DriveLog::Open(dir);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto scans = log->ReadAllRadar();
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  ASSERT_EQ(scans->size(), 1u);
  const RadarScan& scan = scans->front();
  EXPECT_EQ(scan.t.seconds, 4.5);
  EXPECT_EQ(scan.sensor, SensorId(2));
  ASSERT_EQ(scan.detections.size(), 2u);
  EXPECT_EQ(scan.detections[0].range_m, 30.5);
  EXPECT_EQ(scan.detections[0].azimuth_rad, 0.25);
  EXPECT_EQ(scan.detections[0].doppler_mps, -1.5);
  EXPECT_EQ(scan.detections[0].label, RadarDetection::Label::kMoving);
  EXPECT_FALSE(scan.detections[0].rcs_dbsm.has_value());
  EXPECT_EQ(scan.detections[1].doppler_mps, -1.25);
  EXPECT_EQ(scan.detections[1].label, RadarDetection::Label::kStatic);
}

TEST(BrokenFiles, AbsentStreamsAreAllowedButDriveJsonIsRequired) {
  const std::string dir = testing::MakeTempDir("io_absent");
  WriteFileOrDie(dir + "/drive.json",
                 R"({"format": "rl-drive/1", "origin": {"lat": 1, "lon": 2}, "sensors": []})");
  StatusOr<DriveLog> log = DriveLog::Open(dir);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  for (const Stream s : kAllStreams) EXPECT_FALSE(log->Has(s));
  EXPECT_TRUE(log->ReadAllRadar()->empty());
  EXPECT_THAT(Message(log->OpenRadar().status()), HasSubstr("the drive has no radar stream"));
  const Status missing = DriveLog::Open(testing::MakeTempDir("io_nojson")).status();
  EXPECT_THAT(Message(missing), HasSubstr("drive.json: cannot open"));
  EXPECT_THAT(Message(DriveLog::Open(dir + "/nope").status()), HasSubstr("not a drive folder"));
}

TEST(BrokenFiles, StreamsLongerThanTheReadBufferReadCompletely) {
  // 40000 rows with an unknown column whose width varies, so that rows straddle every buffer
  // boundary, and one row longer than the whole buffer.
  const std::string dir = testing::WriteSmallDrive(testing::MakeTempDir("io_long"));
  std::string text = "t,speed,note\n";
  for (int i = 0; i < 40000; ++i) {
    text += std::to_string(i) + ".5," + std::to_string(i % 97) + "," +
            std::string(static_cast<size_t>(i % 23), 'x') + "\n";
    if (i == 20000) text += "20000.5,1," + std::string(600000, 'y') + "\n";
  }
  WriteFileOrDie(dir + "/wheel.csv", text);
  StatusOr<DriveLog> log = DriveLog::Open(dir);
  ASSERT_TRUE(log.ok());
  auto wheel = log->ReadAllWheel();
  ASSERT_TRUE(wheel.ok()) << wheel.status().ToString();
  ASSERT_EQ(wheel->size(), 40001u);
  EXPECT_EQ((*wheel)[12345].t.seconds, 12345.5);
  EXPECT_EQ((*wheel)[12345].speed_mps, 12345 % 97);
  EXPECT_EQ((*wheel)[20001].speed_mps, 1.0);
  EXPECT_EQ(wheel->back().t.seconds, 39999.5);
}

}  // namespace
}  // namespace rl::io
