// The realism statistics, and the simulator against the real RadarScenes drives.

#include "localizer/sim/realism.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "localizer/io/drive_log.h"
#include "tests/helpers/sim_scenes.h"
#include "tests/helpers/test_paths.h"

namespace rl::sim {
namespace {

TEST(Dbscan, FindsTwoClustersAndLeavesNoiseOut) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 5; ++i) pts.emplace_back(0.1 * i, 0.0);        // Cluster A.
  for (int i = 0; i < 4; ++i) pts.emplace_back(10.0, 0.1 * i);       // Cluster B.
  pts.emplace_back(5.0, 5.0);                                         // Noise.
  const auto clusters = Dbscan(pts, 0.3, 3);
  ASSERT_EQ(clusters.size(), 2u);
  std::vector<size_t> sizes = {clusters[0].size(), clusters[1].size()};
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes[0], 4u);
  EXPECT_EQ(sizes[1], 5u);
}

StatusOr<RealismStats> Stats(const std::string& dir) {
  RL_ASSIGN_OR_RETURN(io::DriveLog log, io::DriveLog::Open(dir));
  RL_ASSIGN_OR_RETURN(std::vector<RadarScan> scans, log.ReadAllRadar());
  RL_ASSIGN_OR_RETURN(std::vector<TruthSample> truth, log.ReadAllTruth());
  std::stable_sort(scans.begin(), scans.end(), [](const RadarScan& a, const RadarScan& b) { return a.t < b.t; });
  return ComputeRealism(dir, log.info(), scans, truth, RealismOptions{});
}

// The claim of the README: the simulated city drive agrees with RadarScenes within a factor of
// 1.6 on the per-scan statistics, and within 0.2 total variation on the histograms.
TEST(Realism, SimulatedCityDriveAgreesWithRadarScenes) {
  RL_REQUIRE_SHARED_DATA();
  const std::string sim = rl::testing::MakeTempDir("rl_realism") + "/city";
  std::string log;
  ASSERT_EQ(testing::RunDrivesim({"--scenario", "city", "--vehicle", "car", "--seed", "1", "--duration", "40",
                                  "--no-lidar", "--no-camera", "--out", sim}, &log), 0) << log;
  auto s = Stats(sim);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  for (const char* name : {"radarscenes_seq105", "radarscenes_seq108"}) {
    auto r = Stats(rl::testing::SharedDataDir() + "/drives/" + name);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    auto within = [](double a, double b, double factor) { return a <= b * factor && b <= a * factor; };
    EXPECT_TRUE(within(s->detections_per_scan, r->detections_per_scan, 1.6))
        << name << ": " << s->detections_per_scan << " vs " << r->detections_per_scan;
    EXPECT_TRUE(within(s->range_median_m, r->range_median_m, 1.6)) << name << ": " << s->range_median_m << " vs " << r->range_median_m;
    EXPECT_TRUE(within(s->static_fraction, r->static_fraction, 1.2)) << name;
    EXPECT_TRUE(within(s->residual_robust_std_mps, r->residual_robust_std_mps, 1.6))
        << name << ": " << s->residual_robust_std_mps << " vs " << r->residual_robust_std_mps;
    EXPECT_TRUE(within(s->points_per_pole_cluster, r->points_per_pole_cluster, 1.6)) << name;
    double tv_range = 0.0, tv_azimuth = 0.0;
    for (size_t k = 0; k < s->range_histogram.size(); ++k) tv_range += 0.5 * std::abs(s->range_histogram[k] - r->range_histogram[k]);
    for (size_t k = 0; k < s->azimuth_histogram.size(); ++k) tv_azimuth += 0.5 * std::abs(s->azimuth_histogram[k] - r->azimuth_histogram[k]);
    EXPECT_LT(tv_range, 0.2) << name;
    EXPECT_LT(tv_azimuth, 0.2) << name;
  }
}

TEST(Realism, CompareCommandPrintsTheTable) {
  RL_REQUIRE_SHARED_DATA();
  const std::string dir = rl::testing::MakeTempDir("rl_compare");
  std::string log;
  ASSERT_EQ(testing::RunDrivesim({"--duration", "5", "--no-lidar", "--out", dir + "/sim"}, &log), 0) << log;
  ASSERT_EQ(testing::RunDrivesim({"compare", "--sim", dir + "/sim", "--real",
                                  rl::testing::SharedDataDir() + "/drives/radarscenes_seq105", "--svg", dir + "/c.svg"},
                                 &log),
            0)
      << log;
  EXPECT_NE(log.find("| detections per scan and sensor |"), std::string::npos) << log;
  EXPECT_NE(log.find("radarscenes_seq105"), std::string::npos);
  const std::string svg = testing::ReadFileBytes(dir + "/c.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("polyline"), std::string::npos);
  EXPECT_EQ(testing::RunDrivesim({"compare", "--sim", dir + "/missing", "--real", dir + "/sim"}, &log), 1);
  EXPECT_NE(log.find("missing"), std::string::npos) << log;
}

}  // namespace
}  // namespace rl::sim
