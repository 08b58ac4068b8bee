#include "localizer/radar/features.h"

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "localizer/io/drive_log.h"
#include "tests/helpers/feature_scene.h"
#include "tests/helpers/feature_scene_sklearn.h"
#include "tests/helpers/test_paths.h"

namespace rl::radar {
namespace {

using rl::testing::Append;
using rl::testing::GaussianBlob;
using rl::testing::NoisySegment;
using rl::testing::UniformClutter;

TEST(Features, FindsPolesAndWallsInASyntheticWindow) {
  const std::vector<Eigen::Vector2d> poles = {{8.0, 6.0}, {20.0, 6.5}, {-5.0, -6.0}, {14.0, -7.0}};
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> points;
    for (const auto& p : poles) Append(GaussianBlob(p, 0.15, 12, &rng), &points);
    Append(NoisySegment({-20.0, 10.0}, {30.0, 10.0}, 0.1, 250, &rng), &points);   // Building face.
    Append(NoisySegment({-20.0, -10.0}, {25.0, -11.0}, 0.1, 200, &rng), &points);  // Wall.
    Append(UniformClutter({-25.0, -20.0}, {35.0, 20.0}, 120, &rng), &points);
    const std::vector<double> sigma(points.size(), 0.2);
    const FeatureExtraction x = ExtractFeatures(points, sigma, FeatureOptions{});
    int poles_found = 0;
    for (const auto& pole : poles) {
      for (const auto& f : x.features) {
        if (f.kind == ObservationKind::kPoint && (f.position_in_vehicle - pole).norm() < 0.2) {
          ++poles_found;
          EXPECT_GT(f.position_covariance.determinant(), 0.0);
          EXPECT_LT(f.sigma_m, 0.15);
          EXPECT_EQ(f.compatible_classes.size(), 3u);
          break;
        }
      }
    }
    EXPECT_EQ(poles_found, 4);
    int false_points = 0, walls_found = 0;
    for (const auto& f : x.features) {
      if (f.kind == ObservationKind::kPoint) {
        bool is_pole = false;
        for (const auto& pole : poles) is_pole = is_pole || (f.position_in_vehicle - pole).norm() < 0.5;
        false_points += is_pole ? 0 : 1;
      } else {
        EXPECT_EQ(f.compatible_classes.front(), LandmarkClass::kWall);
        const Eigen::Vector2d mid = 0.5 * (f.segment_in_vehicle.a + f.segment_in_vehicle.b);
        if (std::abs(mid.y() - 10.0) < 0.3 || std::abs(mid.y() + 10.5) < 0.6) {
          if (f.segment_in_vehicle.Length() > 20.0) ++walls_found;
        }
      }
    }
    EXPECT_LE(false_points, 1);
    EXPECT_EQ(walls_found, 2);
    EXPECT_EQ(x.num_point_features + x.num_line_features, static_cast<int>(x.features.size()));
  }
}

TEST(Features, RecordCarriesKindGeometrySigmaAndCount) {
  RadarFeature line;
  line.kind = ObservationKind::kLine;
  line.segment_in_vehicle = {{1.0, 2.0}, {5.0, 2.0}};
  line.sigma_m = 0.05;
  line.point_indices = {1, 2, 3};
  const FeatureRecord r = ToFeatureRecord(line, Timestamp(7.5));
  EXPECT_EQ(r.kind, ObservationKind::kLine);
  EXPECT_DOUBLE_EQ(r.t.seconds, 7.5);
  EXPECT_DOUBLE_EQ(r.p1_in_vehicle.x(), 5.0);
  EXPECT_EQ(*r.n_points, 3);
  EXPECT_DOUBLE_EQ(*r.sigma_m, 0.05);
}

// An aggregated RadarScenes window (seq. 105, reference motion) through OPTICS here and in
// scikit-learn: the same ordering and reachability distances.
TEST(Features, OpticsAgreesWithScikitLearnOnARadarScenesWindow) {
  RL_REQUIRE_SHARED_DATA();
  auto log = io::DriveLog::Open(rl::testing::SharedDataDir() + "/drives/radarscenes_seq105");
  ASSERT_TRUE(log.ok()) << log.status().message();
  auto scans = log->ReadAllRadar();
  auto truth = log->ReadAllTruth();
  ASSERT_TRUE(scans.ok() && truth.ok());
  const MotionStream motion = MotionStream::FromTruth(*truth);
  const AggregatedWindow window = AggregateWindow(*scans, log->info(), motion, Timestamp(30.0), AggregationOptions{});
  const std::vector<Eigen::Vector2d> points = window.StaticPositions();
  ASSERT_GT(points.size(), 2000u);
  EXPECT_GT(window.num_moving, 0);
  const OpticsOptions options;
  ExpectOpticsMatchesScikitLearn(points, options.min_samples, options.max_eps_m, XiOptions{}.xi);
}

}  // namespace
}  // namespace rl::radar
