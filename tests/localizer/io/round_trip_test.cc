// Write-then-read round trips: every real drive and the small hand-written one are read, written,
// read and written again; the two writes must be byte-identical and the records equal.

#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "localizer/io/drive_log.h"
#include "tests/helpers/drive_log_fixtures.h"
#include "tests/helpers/test_paths.h"

namespace rl::io {
namespace {

using testing::ReadFileOrDie;

// Copies every stream of `from` into `to_dir` through the readers and writers, keeping the
// optional columns that each file has.
void CopyDrive(const DriveLog& from, const std::string& to_dir) {
  ASSERT_TRUE(WriteDriveInfo(to_dir, from.info()).ok());
  for (const Stream s : kAllStreams) {
    if (!from.Has(s)) continue;
    const std::string out = to_dir + "/" + std::string(StreamFileName(s));
    Status status;
    auto copy = [&](auto reader_or, auto open_writer) {
      ASSERT_TRUE(reader_or.ok()) << reader_or.status().ToString();
      auto reader = std::move(reader_or).value();
      auto writer_or = open_writer(reader.PresentOptionalColumns());
      ASSERT_TRUE(writer_or.ok()) << writer_or.status().ToString();
      auto writer = std::move(writer_or).value();
      typename std::decay_t<decltype(writer)>::Record record;
      while (true) {
        StatusOr<bool> more = reader.Next(&record);
        ASSERT_TRUE(more.ok()) << more.status().ToString();
        if (!*more) break;
        const Status written = writer.Write(record);
        ASSERT_TRUE(written.ok()) << written.ToString();
      }
      ASSERT_TRUE(writer.Close().ok());
    };
    auto opener = [&](auto* tag) {
      using W = std::remove_pointer_t<decltype(tag)>;
      return [&](const std::vector<std::string>& cols) { return W::Open(out, cols); };
    };
    switch (s) {
      case Stream::kRadar: {
        auto reader = from.OpenRadar();
        ASSERT_TRUE(reader.ok()) << reader.status().ToString();
        auto writer = RadarScanWriter::Open(out, reader->PresentOptionalColumns());
        ASSERT_TRUE(writer.ok()) << writer.status().ToString();
        RadarScan scan;
        while (true) {
          StatusOr<bool> more = reader->Next(&scan);
          ASSERT_TRUE(more.ok()) << more.status().ToString();
          if (!*more) break;
          ASSERT_TRUE(writer->Write(scan).ok());
        }
        ASSERT_TRUE(writer->Close().ok());
        break;
      }
      case Stream::kWheel: copy(from.OpenWheel(), opener((WheelWriter*)nullptr)); break;
      case Stream::kImu: copy(from.OpenImu(), opener((ImuWriter*)nullptr)); break;
      case Stream::kGnss: copy(from.OpenGnss(), opener((GnssWriter*)nullptr)); break;
      case Stream::kLandmarks:
        copy(from.OpenLandmarks(), opener((LandmarkWriter*)nullptr));
        break;
      case Stream::kTruth: copy(from.OpenTruth(), opener((TruthWriter*)nullptr)); break;
      case Stream::kPoses: copy(from.OpenPoses(), opener((PoseWriter*)nullptr)); break;
      case Stream::kOdometry: copy(from.OpenOdometry(), opener((OdometryWriter*)nullptr)); break;
      case Stream::kFeatures: copy(from.OpenFeatures(), opener((FeatureWriter*)nullptr)); break;
    }
  }
}

void ExpectSameRecords(const DriveLog& a, const DriveLog& b) {
  auto ra = a.ReadAllRadar(), rb = b.ReadAllRadar();
  ASSERT_TRUE(ra.ok() && rb.ok());
  ASSERT_EQ(ra->size(), rb->size());
  for (size_t i = 0; i < ra->size(); ++i) {
    const RadarScan &x = (*ra)[i], &y = (*rb)[i];
    ASSERT_EQ(x.t, y.t);
    ASSERT_EQ(x.sensor, y.sensor);
    ASSERT_EQ(x.detections.size(), y.detections.size());
    for (size_t j = 0; j < x.detections.size(); ++j) {
      EXPECT_EQ(x.detections[j].range_m, y.detections[j].range_m);
      EXPECT_EQ(x.detections[j].azimuth_rad, y.detections[j].azimuth_rad);
      EXPECT_EQ(x.detections[j].doppler_mps, y.detections[j].doppler_mps);
      EXPECT_EQ(x.detections[j].rcs_dbsm, y.detections[j].rcs_dbsm);
      EXPECT_EQ(x.detections[j].label, y.detections[j].label);
    }
  }
  auto ta = a.ReadAllTruth(), tb = b.ReadAllTruth();
  ASSERT_TRUE(ta.ok() && tb.ok());
  ASSERT_EQ(ta->size(), tb->size());
  for (size_t i = 0; i < ta->size(); ++i) {
    EXPECT_EQ((*ta)[i].t, (*tb)[i].t);
    EXPECT_EQ((*ta)[i].T_map_vehicle.ToVector(), (*tb)[i].T_map_vehicle.ToVector());
    EXPECT_EQ((*ta)[i].vy_mps, (*tb)[i].vy_mps);
  }
  auto la = a.ReadAllLandmarks(), lb = b.ReadAllLandmarks();
  ASSERT_TRUE(la.ok() && lb.ok());
  ASSERT_EQ(la->size(), lb->size());
  for (size_t i = 0; i < la->size(); ++i) {
    EXPECT_EQ((*la)[i].p0_in_vehicle, (*lb)[i].p0_in_vehicle);
    EXPECT_EQ((*la)[i].landmark_class, (*lb)[i].landmark_class);
    EXPECT_EQ((*la)[i].id, (*lb)[i].id);
  }
}

void ExpectIdenticalFiles(const std::string& dir_a, const std::string& dir_b) {
  std::vector<std::string> names = {"drive.json"};
  for (const Stream s : kAllStreams) names.emplace_back(StreamFileName(s));
  for (const std::string& name : names) {
    const bool in_a = std::filesystem::exists(dir_a + "/" + name);
    ASSERT_EQ(in_a, std::filesystem::exists(dir_b + "/" + name)) << name;
    if (!in_a) continue;
    EXPECT_EQ(ReadFileOrDie(dir_a + "/" + name), ReadFileOrDie(dir_b + "/" + name)) << name;
  }
}

void RoundTrip(const std::string& source_dir) {
  StatusOr<DriveLog> original = DriveLog::Open(source_dir);
  ASSERT_TRUE(original.ok()) << original.status().ToString();
  const std::string first = testing::MakeTempDir("io_rt1");
  const std::string second = testing::MakeTempDir("io_rt2");
  CopyDrive(*original, first);
  StatusOr<DriveLog> first_log = DriveLog::Open(first);
  ASSERT_TRUE(first_log.ok()) << first_log.status().ToString();
  for (const Stream s : kAllStreams) EXPECT_EQ(first_log->Has(s), original->Has(s));
  CopyDrive(*first_log, second);
  ExpectIdenticalFiles(first, second);
  StatusOr<DriveLog> second_log = DriveLog::Open(second);
  ASSERT_TRUE(second_log.ok());
  ExpectSameRecords(*original, *first_log);
  ExpectSameRecords(*first_log, *second_log);
}

TEST(RoundTrip, SmallDriveWithEveryStreamIsByteIdenticalOnTheSecondWrite) {
  RoundTrip(testing::WriteSmallDrive(testing::MakeTempDir("io_small")));
}

TEST(RoundTrip, EveryRealDriveIsByteIdenticalOnTheSecondWrite) {
  RL_REQUIRE_SHARED_DATA();
  const auto dirs = testing::RealDriveDirs();
  ASSERT_FALSE(dirs.empty());
  for (const std::string& dir : dirs) {
    SCOPED_TRACE(dir);
    RoundTrip(dir);
  }
}

TEST(RoundTrip, DoublesAreWrittenInShortestRoundTripForm) {
  const std::string dir = testing::MakeTempDir("io_doubles");
  std::vector<WheelSample> samples;
  for (double t : {1e-300, 0.1, 1.0 / 3.0, 25.025747, 38.998425999999995, 123456789.125}) {
    samples.push_back({Timestamp(t), -t * 7.0, std::nullopt});
  }
  ASSERT_TRUE(WriteAllWheel(dir + "/wheel.csv", samples).ok());
  const std::string text = ReadFileOrDie(dir + "/wheel.csv");
  EXPECT_NE(text.find("\n0.1,-0.7000000000000001,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n38.998425999999995,"), std::string::npos) << text;
  EXPECT_NE(text.find("\n1e-300,-7e-300,\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n123456789.125,-864197523.875,\n"), std::string::npos) << text;
  auto back = ReadAllWheel(dir + "/wheel.csv");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ((*back)[i].t, samples[i].t);
    EXPECT_EQ((*back)[i].speed_mps, samples[i].speed_mps);
    EXPECT_FALSE((*back)[i].yaw_rate_radps.has_value());
  }
}

TEST(RoundTrip, LocalizerOutputsKeepEveryField) {
  const std::string dir = testing::MakeTempDir("io_outputs");
  PoseEstimate p;
  p.t = Timestamp(3.25);
  p.T_map_vehicle = SE2(10.5, -4.25, 3.0);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov << 0.04, 0.001, 0.0, 0.001, 0.09, 0.0, 0.0, 0.0, 0.0004;
  p.covariance = cov;
  p.source = "graph";
  PoseEstimate q = p;
  q.t = Timestamp(3.35);
  q.covariance.reset();
  q.source = "";
  ASSERT_TRUE(WriteAllPoses(dir + "/poses.csv", {p, q}).ok());
  EXPECT_EQ(ReadFileOrDie(dir + "/poses.csv"),
            "t,east,north,yaw,cov_ee,cov_en,cov_nn,cov_yy,source\n"
            "3.25,10.5,-4.25,3,0.04,0.001,0.09,0.0004,graph\n"
            "3.35,10.5,-4.25,3,,,,,\n");
  auto poses = ReadAllPoses(dir + "/poses.csv");
  ASSERT_TRUE(poses.ok()) << poses.status().ToString();
  ASSERT_EQ(poses->size(), 2u);
  EXPECT_EQ(*(*poses)[0].covariance, cov);
  EXPECT_EQ((*poses)[0].source, "graph");
  EXPECT_FALSE((*poses)[1].covariance.has_value());

  std::vector<OdometrySample> odo = {{Timestamp(1.0), 5.0, 0.1, 0.01, OdometryStatus::kOk},
                                     {Timestamp(1.1), 5.0, 0.1, 0.01, OdometryStatus::kPredicted},
                                     {Timestamp(1.2), 0.0, 0.0, 0.0, OdometryStatus::kFailed},
                                     {Timestamp(1.3), 0.0, 0.0, 0.0, std::nullopt}};
  ASSERT_TRUE(WriteAllOdometry(dir + "/odometry.csv", odo).ok());
  EXPECT_EQ(ReadFileOrDie(dir + "/odometry.csv"),
            "t,vx,vy,yaw_rate,status\n1,5,0.1,0.01,ok\n1.1,5,0.1,0.01,predicted\n"
            "1.2,0,0,0,failed\n1.3,0,0,0,\n");
  auto odo_back = ReadAllOdometry(dir + "/odometry.csv");
  ASSERT_TRUE(odo_back.ok());
  for (size_t i = 0; i < odo.size(); ++i) EXPECT_EQ((*odo_back)[i].status, odo[i].status);

  FeatureRecord point{Timestamp(2.0), ObservationKind::kPoint, {4.0, 1.0}, {0, 0}, 0.2, 12};
  FeatureRecord line{Timestamp(2.0), ObservationKind::kLine, {-2, 3}, {8, 3.5}, std::nullopt, 40};
  ASSERT_TRUE(WriteAllFeatures(dir + "/features.csv", {point, line}).ok());
  EXPECT_EQ(ReadFileOrDie(dir + "/features.csv"),
            "t,kind,x0,y0,x1,y1,sigma,n_points\n2,point,4,1,,,0.2,12\n2,line,-2,3,8,3.5,,40\n");
  auto features = ReadAllFeatures(dir + "/features.csv");
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  EXPECT_EQ((*features)[1].p1_in_vehicle, Eigen::Vector2d(8, 3.5));
  EXPECT_EQ((*features)[0].n_points, 12);
}

TEST(RoundTrip, WriterChoosesOptionalColumnsInTheSpecOrder) {
  const std::string dir = testing::MakeTempDir("io_columns");
  auto writer = TruthWriter::Open(dir + "/truth.csv", std::vector<std::string>{"yaw_rate", "vx"});
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  ASSERT_TRUE(writer->Write({Timestamp(1.0), SE2(1, 2, 0.5), 3.0, 9.0, 0.25}).ok());
  ASSERT_TRUE(writer->Close().ok());
  EXPECT_EQ(ReadFileOrDie(dir + "/truth.csv"), "t,east,north,yaw,vx,yaw_rate\n1,1,2,0.5,3,0.25\n");
  auto bad = TruthWriter::Open(dir + "/t2.csv", std::vector<std::string>{"speed"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'speed' is not an optional column"), std::string::npos);
}


TEST(RoundTrip, WriterRejectsWhatTheFormatCannotHold) {
  const std::string dir = testing::MakeTempDir("io_writer_bad");
  auto writer = PoseWriter::Open(dir + "/poses.csv");
  ASSERT_TRUE(writer.ok());
  PoseEstimate p;
  p.t = Timestamp(1.0);
  ASSERT_TRUE(writer->Write(p).ok());
  p.t = Timestamp(0.5);
  EXPECT_THAT(writer->Write(p).message(),
              ::testing::HasSubstr("poses.csv: row 2: t=0.5 is earlier than t=1"));
  p.t = Timestamp(2.0);
  p.source = "graph,odometry";
  EXPECT_THAT(writer->Write(p).message(),
              ::testing::HasSubstr("poses.csv: row 2 (line 3): column 'source': text "
                                   "'graph,odometry' holds a comma"));
  p.source = "graph";
  p.T_map_vehicle = SE2(std::nan(""), 0.0, 0.0);
  EXPECT_THAT(writer->Write(p).message(),
              ::testing::HasSubstr("poses.csv: row 2 (line 3): column 'east': NaN cannot be "
                                   "written"));
  p.T_map_vehicle = SE2(1.0, 0.0, 0.0);
  ASSERT_TRUE(writer->Write(p).ok());
  ASSERT_TRUE(writer->Close().ok());
  // The rejected rows left nothing behind.
  EXPECT_EQ(ReadFileOrDie(dir + "/poses.csv"),
            "t,east,north,yaw,cov_ee,cov_en,cov_nn,cov_yy,source\n"
            "1,0,0,0,,,,,\n2,1,0,0,,,,,graph\n");

  auto features = FeatureWriter::Open(dir + "/features.csv", std::vector<std::string>{"sigma"});
  ASSERT_TRUE(features.ok());
  FeatureRecord line{Timestamp(1.0), ObservationKind::kLine, {0, 0}, {1, 1}, 0.1, std::nullopt};
  EXPECT_THAT(features->Write(line).message(), ::testing::HasSubstr("needs the columns x1 and y1"));

  auto radar = RadarScanWriter::Open(dir + "/radar.csv");
  ASSERT_TRUE(radar.ok());
  RadarScan scan{Timestamp(1.0), SensorId(1), {RadarDetection{}}};
  ASSERT_TRUE(radar->Write(scan).ok());
  EXPECT_THAT(radar->Write(scan).message(),
              ::testing::HasSubstr("is not later than the sensor's previous scan"));
  scan.sensor = SensorId(2);
  scan.t = Timestamp(0.5);  // Another sensor may scan earlier.
  EXPECT_TRUE(radar->Write(scan).ok());
}

}  // namespace
}  // namespace rl::io
