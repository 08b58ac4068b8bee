#include "localizer/radar/features.h"

#include <cmath>
#include <random>
#include <string>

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

// The corner point feature (or with corners_only false, any point feature) nearest to `where`;
// nullptr when none within radius_m.
const RadarFeature* CornerNear(const FeatureExtraction& x, const Eigen::Vector2d& where, double radius_m,
                               bool corners_only = true) {
  const RadarFeature* best = nullptr;
  for (const RadarFeature& f : x.features) {
    if (f.kind != ObservationKind::kPoint) continue;
    if (corners_only && f.compatible_classes != std::vector<LandmarkClass>{LandmarkClass::kCorner}) continue;
    const double d = (f.position_in_vehicle - where).norm();
    if (d < radius_m && (best == nullptr || d < (best->position_in_vehicle - where).norm())) best = &f;
  }
  return best;
}

// An L-shaped building (two walls meeting at (10, 5)) gives a corner at the intersection of its
// two line features; two walls crossing in a T or running parallel give none.
TEST(Features, CornerWhereTwoWallsMeet) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> l_shape;
    Append(NoisySegment({10.0, 5.0}, {30.0, 5.0}, 0.08, 200, &rng), &l_shape);
    Append(NoisySegment({10.0, 5.0}, {10.0, 25.0}, 0.08, 200, &rng), &l_shape);
    Append(UniformClutter({-10.0, -10.0}, {35.0, 30.0}, 80, &rng), &l_shape);
    const FeatureExtraction x = ExtractFeatures(l_shape, std::vector<double>(l_shape.size(), 0.1), FeatureOptions{});
    const RadarFeature* corner = CornerNear(x, {10.0, 5.0}, 0.3);
    ASSERT_NE(corner, nullptr);
    EXPECT_LT((corner->position_in_vehicle - Eigen::Vector2d(10.0, 5.0)).norm(), 0.15);
    EXPECT_EQ(corner->compatible_classes.front(), LandmarkClass::kCorner);
    EXPECT_GT(corner->position_covariance.determinant(), 0.0);
    EXPECT_LT(corner->sigma_m, 0.1);
    EXPECT_GE(x.num_corner_features, 1);

    FeatureOptions no_corners;
    no_corners.corners.enabled = false;
    EXPECT_EQ(CornerNear(ExtractFeatures(l_shape, std::vector<double>(l_shape.size(), 0.1), no_corners),
                         {10.0, 5.0}, 0.5),
              nullptr);

    std::vector<Eigen::Vector2d> t_shape;
    Append(NoisySegment({0.0, 5.0}, {30.0, 5.0}, 0.08, 300, &rng), &t_shape);
    Append(NoisySegment({15.0, 6.5}, {15.0, 25.0}, 0.08, 180, &rng), &t_shape);
    const FeatureExtraction t = ExtractFeatures(t_shape, std::vector<double>(t_shape.size(), 0.1), FeatureOptions{});
    EXPECT_EQ(t.num_corner_features, 0);
  }
}

// A compact cluster at the end of a wall (the corner reflection, the other face not a line) is a
// corner; the same cluster where the line goes on after a short gap (a row of objects) is not.
TEST(Features, CornerClusterAtTheEndOfAWall) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> wall_end;
    Append(NoisySegment({10.0, 5.0}, {30.0, 5.0}, 0.08, 200, &rng), &wall_end);
    Append(GaussianBlob({10.0, 5.0}, 0.06, 25, &rng), &wall_end);
    FeatureOptions options;
    options.corners.from_clusters = true;  // Off by default (features_corners.h).
    const FeatureExtraction x = ExtractFeatures(wall_end, std::vector<double>(wall_end.size(), 0.1), options);
    // A corner feature, or (where the wall's first points leave the cluster isolated) an
    // ordinary point feature.
    const RadarFeature* point = CornerNear(x, {10.0, 5.0}, 0.5, /*corners_only=*/false);
    ASSERT_NE(point, nullptr);
    EXPECT_GE(point->num_points(), 10);
    EXPECT_LT((point->position_in_vehicle - Eigen::Vector2d(10.0, 5.0)).norm(), 0.2);

    std::vector<Eigen::Vector2d> row = wall_end;
    Append(NoisySegment({2.0, 5.0}, {7.5, 5.0}, 0.08, 60, &rng), &row);  // Goes on after 2.5 m.
    const FeatureExtraction r = ExtractFeatures(row, std::vector<double>(row.size(), 0.1), options);
    EXPECT_EQ(CornerNear(r, {10.0, 5.0}, 0.5), nullptr);
  }
}

TEST(Features, CornerOptionsRejectBadValues) {
  FeatureOptions o;
  o.corners.min_angle_rad = 2.0;
  o.corners.max_angle_rad = 1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = FeatureOptions{};
  o.corners.max_end_gap_m = -1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = FeatureOptions{};
  o.corners.max_continuation_share = std::nan("");
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_TRUE(FeatureOptions{}.Validate().ok());
}

// A window with RCS and scans: a wall (+5 dBsm, most of the points, so the window median),
// a pole (0 dBsm), a weak scatterer cluster (-20 dBsm), a strong cluster (+16 dBsm: 11 dB above
// the median, beyond the default +10 dB margin), a
// pole seen in one scan only and a pole beyond max_range_m.
TEST(Features, RcsScanAndRangeTestsRejectNonLandmarkClusters) {
  struct Blob {
    Eigen::Vector2d center;
    double rcs_dbsm;
    int num_scans;
    const char* expected;
  };
  const std::vector<Blob> blobs = {{{8.0, 4.0}, 0.0, 6, "accepted"},
                                   {{14.0, -5.0}, -20.0, 6, "weak"},
                                   {{-6.0, -5.0}, 16.0, 6, "strong"},
                                   {{20.0, 4.0}, 0.0, 1, "few_scans"},
                                   {{45.0, 4.0}, 0.0, 6, "too_far"}};
  for (uint32_t seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> points;
    PointAttributes attr;
    auto add = [&](const std::vector<Eigen::Vector2d>& more, double rcs, int num_scans, int first_scan) {
      for (size_t k = 0; k < more.size(); ++k) {
        points.push_back(more[k]);
        attr.rcs_dbsm.push_back(rcs);
        attr.scan_id.push_back(first_scan + static_cast<int>(k) % num_scans);
        attr.sensor_id.push_back(1);
      }
    };
    add(NoisySegment({-20.0, 12.0}, {30.0, 12.0}, 0.08, 400, &rng), 5.0, 8, 0);
    for (const Blob& b : blobs) add(GaussianBlob(b.center, 0.1, 16, &rng), b.rcs_dbsm, b.num_scans, 0);
    const std::vector<double> sigma(points.size(), 0.15);
    FeatureOptions options;
    options.keep_candidates = true;
    const FeatureExtraction x = ExtractFeatures(points, sigma, options, &attr);
    for (const Blob& b : blobs) {
      bool point_feature = false;
      for (const auto& f : x.features) {
        point_feature |= f.kind == ObservationKind::kPoint && (f.position_in_vehicle - b.center).norm() < 0.3;
      }
      EXPECT_EQ(point_feature, std::string(b.expected) == "accepted") << b.expected;
      // The largest examined cluster at the blob carries the expected outcome.
      const ClusterCandidate* best = nullptr;
      for (const ClusterCandidate& c : x.candidates) {
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (int i : c.members) mean += points[i];
        mean /= c.members.size();
        if ((mean - b.center).norm() < 0.3 && (best == nullptr || c.members.size() > best->members.size())) best = &c;
      }
      ASSERT_NE(best, nullptr) << b.expected;
      EXPECT_STREQ(OutcomeName(best->outcome), b.expected);
    }
    // The wall is a line feature (its RCS is the window median).
    int walls = 0;
    for (const auto& f : x.features) {
      if (f.kind == ObservationKind::kLine && std::abs(0.5 * (f.segment_in_vehicle.a.y() + f.segment_in_vehicle.b.y()) - 12.0) < 0.3) ++walls;
    }
    EXPECT_GE(walls, 1);
  }
}

// Occlusion: a pole lets the radar see the building face behind it, the end face of a parked car
// (1.8 m wide) hides it. Both clusters are equally compact and isolated; only the lines of sight
// of the detections beyond them tell them apart.
TEST(Features, OcclusionTestRejectsTheFaceOfAnOpaqueObject) {
  const Eigen::Vector2d viewpoint(0.0, 0.0);
  const Eigen::Vector2d pole(15.0, 4.0), car_face(15.0, -4.0);
  const double car_half_width_m = 0.9;
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> points;
    // The building face 15 m behind both, minus what the car body hides from the viewpoint.
    for (const Eigen::Vector2d& p : NoisySegment({30.0, -14.0}, {30.0, 14.0}, 0.08, 500, &rng)) {
      const double y_at_car = p.y() * car_face.x() / p.x();
      if (std::abs(y_at_car - car_face.y()) > car_half_width_m) points.push_back(p);
    }
    Append(GaussianBlob(pole, 0.1, 16, &rng), &points);
    Append(GaussianBlob(car_face, 0.1, 16, &rng), &points);
    const std::vector<double> sigma(points.size(), 0.15);
    PointAttributes attr;
    attr.viewpoint.assign(points.size(), viewpoint);
    FeatureOptions options;
    options.keep_candidates = true;
    auto point_near = [](const FeatureExtraction& x, const Eigen::Vector2d& where) {
      for (const auto& f : x.features) {
        if (f.kind == ObservationKind::kPoint && (f.position_in_vehicle - where).norm() < 0.3) return true;
      }
      return false;
    };
    const FeatureExtraction x = ExtractFeatures(points, sigma, options, &attr);
    EXPECT_TRUE(point_near(x, pole));
    EXPECT_FALSE(point_near(x, car_face));
    bool occludes = false;
    for (const ClusterCandidate& c : x.candidates) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (int i : c.members) mean += points[i];
      mean /= c.members.size();
      if ((mean - car_face).norm() < 0.3) occludes |= c.outcome == ClusterCandidate::Outcome::kOccludes;
    }
    EXPECT_TRUE(occludes);
    // Without the test, or without viewpoints, both are point features.
    options.points.occlusion_test = false;
    const FeatureExtraction off = ExtractFeatures(points, sigma, options, &attr);
    EXPECT_TRUE(point_near(off, pole));
    EXPECT_TRUE(point_near(off, car_face));
    options.points.occlusion_test = true;
    const FeatureExtraction no_viewpoints = ExtractFeatures(points, sigma, options, nullptr);
    EXPECT_TRUE(point_near(no_viewpoints, car_face));
  }
}

TEST(Features, OcclusionOptionsRejectBadBands) {
  FeatureOptions options;
  options.points.occlusion_flank_inner_m = 0.3;  // Inside the through band.
  EXPECT_FALSE(options.Validate().ok());
  options = FeatureOptions{};
  options.points.occlusion_max_depth_m = 0.5;  // Below the minimum depth.
  EXPECT_FALSE(options.Validate().ok());
  options = FeatureOptions{};
  options.points.occlusion_max_ratio = 1.0;
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_TRUE(FeatureOptions{}.Validate().ok());
}

TEST(Features, OptionsRejectInvertedRcsBounds) {
  FeatureOptions options;
  options.points.min_rcs_db = 3.0;
  options.points.max_rcs_db = 1.0;
  EXPECT_FALSE(options.Validate().ok());
  options = FeatureOptions{};
  options.max_line_rcs_db = -10.0;
  EXPECT_FALSE(options.Validate().ok());
  options = FeatureOptions{};
  options.points.min_scans = 0;
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_TRUE(FeatureOptions{}.Validate().ok());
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
  // The CGAL Kd_tree index gives the same result on the real window, bit for bit.
  OpticsOptions kd_tree = options;
  kd_tree.neighbour_index = OpticsOptions::NeighbourIndex::kCgalKdTree;
  const OpticsResult a = ComputeOptics(points, options);
  const OpticsResult b = ComputeOptics(points, kd_tree);
  EXPECT_EQ(a.ordering, b.ordering);
  EXPECT_EQ(a.reachability_m, b.reachability_m);
  EXPECT_EQ(a.core_distance_m, b.core_distance_m);
  EXPECT_EQ(a.predecessor, b.predecessor);
  EXPECT_EQ(a.num_neighbour_pairs, b.num_neighbour_pairs);
}

}  // namespace
}  // namespace rl::radar
