#include "localizer/radar/optics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tests/helpers/feature_scene.h"
#include "tests/helpers/test_paths.h"
#include "tests/helpers/feature_scene_sklearn.h"

namespace rl::radar {
namespace {

using rl::testing::Append;
using rl::testing::GaussianBlob;
using rl::testing::UniformClutter;

std::vector<Eigen::Vector2d> BlobsOfDifferentDensity(uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector2d> points;
  Append(GaussianBlob({0.0, 0.0}, 0.1, 40, &rng), &points);    // Dense, like a near pole.
  Append(GaussianBlob({6.0, 2.0}, 0.4, 30, &rng), &points);    // Sparse, like a far tree.
  Append(GaussianBlob({-5.0, 4.0}, 0.2, 15, &rng), &points);
  Append(UniformClutter({-10.0, -10.0}, {10.0, 10.0}, 60, &rng), &points);
  return points;
}

TEST(Optics, AgreesWithScikitLearnOnBlobsOfDifferentDensity) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectOpticsMatchesScikitLearn(BlobsOfDifferentDensity(seed), 5, 2.0, 0.05);
  }
}

TEST(Optics, AgreesWithScikitLearnWithOtherParametersAndDenseClutter) {
  std::mt19937 rng(7);
  std::vector<Eigen::Vector2d> points = UniformClutter({0.0, 0.0}, {30.0, 20.0}, 800, &rng);
  Append(GaussianBlob({10.0, 10.0}, 0.15, 25, &rng), &points);
  ExpectOpticsMatchesScikitLearn(points, 3, 1.0, 0.1);
  ExpectOpticsMatchesScikitLearn(points, 8, 3.0, 0.03);
}

TEST(Optics, SeparatesDenseAndSparseClustersWithXi) {
  const std::vector<Eigen::Vector2d> points = BlobsOfDifferentDensity(11);
  OpticsOptions options;
  const OpticsResult optics = ComputeOptics(points, options);
  ASSERT_EQ(optics.ordering.size(), points.size());
  XiOptions xi;
  const XiClustering clusters = ExtractXiClusters(optics, xi);
  // Each blob is one cluster of the hierarchy: it holds >= 80 % of the blob and <= 30 % others
  // (an xi cluster keeps the rising tail of the reachability plot up to the steep up area; the
  // point features trim it).
  auto found = [&](int begin, int end) {
    for (const XiCluster& c : clusters.hierarchy) {
      int inside = 0, outside = 0;
      for (int k = c.start; k <= c.end; ++k) {
        const int i = optics.ordering[k];
        (i >= begin && i < end ? inside : outside) += 1;
      }
      if (inside >= 0.8 * (end - begin) && outside <= 0.3 * (inside + outside)) return true;
    }
    return false;
  };
  EXPECT_TRUE(found(0, 40)) << "dense blob";
  EXPECT_TRUE(found(40, 70)) << "sparse blob";
  EXPECT_TRUE(found(70, 85)) << "small blob";
  // Leaf labels never straddle two blobs.
  for (int label = 0; label < clusters.num_labels; ++label) {
    std::map<int, int> blobs;
    for (size_t i = 0; i < points.size(); ++i) {
      if (clusters.labels[i] == label) ++blobs[i < 40 ? 0 : i < 70 ? 1 : i < 85 ? 2 : 3];
    }
    int in_blobs = 0;
    for (const auto& [blob, count] : blobs) in_blobs += blob < 3 ? 1 : 0;
    EXPECT_LE(in_blobs, 1) << "label " << label;
  }
}

// The grid neighbourhoods against brute force: points on a lattice of max_eps spacing (pairs
// at exactly max_eps), a dense blob, negative coordinates and two points 1e7 m away (beyond the
// grid's clamped cell range), where the core distance is recomputed from all pairwise distances.
TEST(Optics, GridNeighbourhoodsEqualBruteForce) {
  std::vector<Eigen::Vector2d> points;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) points.emplace_back(1.0 * i, 1.0 * j);
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.4);
  for (int i = 0; i < 300; ++i) points.emplace_back(-20.0 + noise(rng), 5.0 + noise(rng));
  points.emplace_back(1e7, -1e7);
  points.emplace_back(1e7 + 0.5, -1e7);
  OpticsOptions options;
  const OpticsResult optics = ComputeOptics(points, options);
  int pairs = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<double> d;
    for (size_t j = 0; j < points.size(); ++j) {
      const double dij = (points[j] - points[i]).norm();
      if (dij <= options.max_eps_m) d.push_back(dij);
    }
    pairs += static_cast<int>(d.size());
    std::sort(d.begin(), d.end());
    const double core = static_cast<int>(d.size()) >= options.min_samples ? d[options.min_samples - 1]
                                                                           : kInfiniteDistance;
    if (std::isinf(core)) {
      EXPECT_TRUE(std::isinf(optics.core_distance_m[i])) << i;
    } else {
      EXPECT_NEAR(optics.core_distance_m[i], core, 1e-12) << i;
    }
  }
  EXPECT_EQ(optics.num_neighbour_pairs, pairs);

  // A NaN point is nobody's neighbour and does not disturb the others.
  std::vector<Eigen::Vector2d> with_nan = points;
  with_nan.emplace_back(std::nan(""), 0.0);
  const OpticsResult nan_optics = ComputeOptics(with_nan, options);
  EXPECT_EQ(nan_optics.num_neighbour_pairs, pairs);
  EXPECT_EQ(nan_optics.ordering.size(), with_nan.size());
}

// The CGAL Kd_tree index gives the grid's result exactly: ordering, reachability, core distances,
// predecessors and neighbour pairs, on blobs of different density with clutter, a lattice with
// pairs at exactly max_eps, negative and far coordinates, a NaN point, and several radii.
TEST(Optics, CgalKdTreeIndexGivesTheGridResultExactly) {
  std::vector<Eigen::Vector2d> points;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) points.emplace_back(1.0 * i, 1.0 * j);
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> tight(0.0, 0.15), wide(0.0, 0.8);
  std::uniform_real_distribution<double> clutter(-40.0, 40.0);
  for (int i = 0; i < 200; ++i) points.emplace_back(12.0 + tight(rng), -7.0 + tight(rng));
  for (int i = 0; i < 300; ++i) points.emplace_back(-20.0 + wide(rng), 5.0 + wide(rng));
  for (int i = 0; i < 400; ++i) points.emplace_back(clutter(rng), clutter(rng));
  points.emplace_back(1e7, -1e7);
  points.emplace_back(1e7 + 0.5, -1e7);
  points.emplace_back(std::nan(""), 3.0);
  for (const double eps : {0.5, 1.0, 2.5}) {
    for (const int min_samples : {3, 5}) {
      OpticsOptions grid;
      grid.max_eps_m = eps;
      grid.min_samples = min_samples;
      OpticsOptions kd_tree = grid;
      kd_tree.neighbour_index = OpticsOptions::NeighbourIndex::kCgalKdTree;
      const OpticsResult a = ComputeOptics(points, grid);
      const OpticsResult b = ComputeOptics(points, kd_tree);
      EXPECT_EQ(a.ordering, b.ordering) << eps << " " << min_samples;
      EXPECT_EQ(a.predecessor, b.predecessor) << eps << " " << min_samples;
      EXPECT_EQ(a.num_neighbour_pairs, b.num_neighbour_pairs) << eps << " " << min_samples;
      EXPECT_GT(a.num_neighbour_pairs, static_cast<int>(points.size()));
      ASSERT_EQ(a.reachability_m.size(), b.reachability_m.size());
      for (size_t i = 0; i < points.size(); ++i) {
        // Bit-identical (both infinite where undefined).
        EXPECT_EQ(a.reachability_m[i], b.reachability_m[i]) << i;
        EXPECT_EQ(a.core_distance_m[i], b.core_distance_m[i]) << i;
      }
    }
  }
}

TEST(Optics, IsolatedPointsAreUnreachableAndNotCore) {
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {10, 0}, {20, 0}};
  const OpticsResult optics = ComputeOptics(points, OpticsOptions{});
  EXPECT_EQ(optics.ordering, (std::vector<int>{0, 1, 2}));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isinf(optics.reachability_m[i]));
    EXPECT_TRUE(std::isinf(optics.core_distance_m[i]));
    EXPECT_EQ(optics.predecessor[i], -1);
  }
  const XiClustering clusters = ExtractXiClusters(optics, XiOptions{});
  EXPECT_EQ(clusters.num_labels, 0);
  EXPECT_TRUE(ComputeOptics({}, OpticsOptions{}).ordering.empty());
}

TEST(Optics, ReachabilityIsMaxOfCoreAndDistance) {
  // Four points on a line 1 m apart, min_samples 2: each core distance is 1 m.
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {1, 0}, {2, 0}, {3.5, 0}};
  OpticsOptions options;
  options.min_samples = 2;
  options.max_eps_m = 2.0;
  const OpticsResult optics = ComputeOptics(points, options);
  EXPECT_EQ(optics.ordering, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(optics.core_distance_m[3], 1.5);
  EXPECT_DOUBLE_EQ(optics.reachability_m[1], 1.0);
  EXPECT_DOUBLE_EQ(optics.reachability_m[3], 1.5);
  EXPECT_EQ(optics.predecessor[3], 2);
}

TEST(Optics, OptionsRejectBadValues) {
  OpticsOptions o;
  o.min_samples = 1;
  EXPECT_FALSE(o.Validate().ok());
  o = OpticsOptions{};
  o.max_eps_m = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  XiOptions x;
  x.xi = 1.0;
  EXPECT_FALSE(x.Validate().ok());
  EXPECT_TRUE(OpticsOptions{}.Validate().ok());
  EXPECT_TRUE(XiOptions{}.Validate().ok());
}

}  // namespace
}  // namespace rl::radar
