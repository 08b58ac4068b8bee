// The localizer on the real UTIAS MRCLAM Dataset 1 (robot 3: camera barcode observations, wheel
// commands, the 15-landmark map), against its sparse truth.

#include <algorithm>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/landmark_map.h"
#include "localizer/io/drive_log.h"
#include "localizer/slam/graph_localizer.h"
#include "tests/helpers/test_paths.h"

namespace rl::slam {
namespace {

TEST(Mrclam, Robot3LocalizesAgainstTheLandmarkMapWithinTenCentimetresMedian) {
  RL_REQUIRE_SHARED_DATA();
  const std::string dir = rl::testing::SharedDataDir() + "/drives/mrclam1_robot3";
  auto log = io::DriveLog::Open(dir);
  ASSERT_TRUE(log.ok()) << log.status().message();
  auto projection = Projection::LocalTransverseMercator(log->info().origin);
  ASSERT_TRUE(projection.ok());
  std::ifstream f(dir + "/map.geojson");
  std::stringstream ss;
  ss << f.rdbuf();
  auto map = ParseLandmarkMapGeoJson(ss.str(), nullptr);
  ASSERT_TRUE(map.ok());
  auto local = ToLocalFrame(*map, **projection);
  ASSERT_TRUE(local.ok());
  auto wheel = log->ReadAllWheel();
  auto obs = log->ReadAllLandmarks();
  auto truth = log->ReadAllTruth();
  ASSERT_TRUE(wheel.ok() && obs.ok() && truth.ok());

  GraphLocalizer loc{GraphLocalizerOptions{}};
  loc.SetMap(*local);
  std::vector<PoseEstimate> poses;
  size_t iw = 0, io_ = 0;
  const double t_end = truth->back().t.seconds + 1.0;
  for (double t = wheel->front().t.seconds; t <= t_end; t += 0.05) {
    while (iw < wheel->size() && (*wheel)[iw].t.seconds <= t) {
      TwistSample s;
      s.t = (*wheel)[iw].t;
      s.source = MeasurementSource::kWheel;
      s.vx_mps = (*wheel)[iw].speed_mps;
      s.yaw_rate_radps = (*wheel)[iw].yaw_rate_radps;
      loc.AddTwist(s);
      ++iw;
    }
    while (io_ < obs->size() && (*obs)[io_].t.seconds <= t) {
      const LandmarkObservation& o = (*obs)[io_++];
      ObservationBatch b;
      b.t = o.t;
      b.source = MeasurementSource::kCamera;
      Observation& x = b.observations.emplace_back();
      x.p0_in_vehicle = o.p0_in_vehicle;
      x.landmark_class = o.landmark_class;
      x.id = o.id;
      loc.AddObservations(b);
    }
    if (auto out = loc.Update(Timestamp(t))) {
      PoseEstimate p;
      p.t = out->pose.t;
      p.T_map_vehicle = out->pose.T_map_vehicle;
      poses.push_back(p);
    }
  }
  EXPECT_EQ(loc.summary().initialised_by, "landmark_ids");
  std::vector<double> errors;
  for (const TruthSample& tr : *truth) {
    auto it = std::lower_bound(poses.begin(), poses.end(), tr.t,
                               [](const PoseEstimate& p, Timestamp x) { return p.t < x; });
    ASSERT_NE(it, poses.end());
    errors.push_back((it->T_map_vehicle.translation() - tr.T_map_vehicle.translation()).norm());
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_EQ(errors.size(), truth->size());
  EXPECT_LT(errors[errors.size() / 2], 0.10);
  EXPECT_LT(errors.back(), 1.0);
}

}  // namespace
}  // namespace rl::slam
