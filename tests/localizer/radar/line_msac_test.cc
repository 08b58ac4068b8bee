#include "localizer/radar/line_msac.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/segment.h"
#include "tests/helpers/feature_scene.h"

namespace rl::radar {
namespace {

using rl::testing::Append;
using rl::testing::GaussianBlob;
using rl::testing::NoisySegment;
using rl::testing::UniformClutter;

// The extracted line that best matches `truth` (smallest angle difference among those whose
// midpoint lies within 0.5 m of the true line), or nullptr.
const LineSegmentFit* Match(const LineMsacResult& result, const Segment2& truth) {
  const LineSegmentFit* best = nullptr;
  double best_angle = 1e9;
  for (const auto& line : result.lines) {
    const Eigen::Vector2d mid = 0.5 * (line.segment.a + line.segment.b);
    if (std::abs(truth.SignedLineDistance(mid)) > 0.5) continue;
    const double dang = UndirectedAngleDifference(line.segment.UndirectedAngle(), truth.UndirectedAngle());
    if (dang < best_angle) {
      best_angle = dang;
      best = &line;
    }
  }
  return best;
}

// End points match in either direction.
double EndPointError(const Segment2& a, const Segment2& b) {
  const double same = std::max((a.a - b.a).norm(), (a.b - b.b).norm());
  const double swapped = std::max((a.a - b.b).norm(), (a.b - b.a).norm());
  return std::min(same, swapped);
}

TEST(LineMsac, RecoversKnownWallsAmongOutliers) {
  const std::vector<Segment2> walls = {
      {{-20.0, 6.0}, {15.0, 6.5}},    // Along the road, left.
      {{-10.0, -5.0}, {12.0, -7.0}},  // Along the road, right.
      {{18.0, -3.0}, {20.0, 12.0}},   // Across, ahead.
  };
  for (uint32_t seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> points;
    for (const auto& w : walls) Append(NoisySegment(w.a, w.b, 0.08, 120, &rng), &points);
    Append(UniformClutter({-25.0, -15.0}, {25.0, 15.0}, 300, &rng), &points);  // 40 % outliers.
    LineMsacOptions options;
    options.seed = seed;
    const LineMsacResult result = ExtractLines(points, {}, options);
    double max_end_error = 0.0, sum_end_error = 0.0;
    for (const auto& w : walls) {
      const LineSegmentFit* line = Match(result, w);
      ASSERT_NE(line, nullptr) << "wall " << w.a.transpose() << " - " << w.b.transpose();
      EXPECT_LT(UndirectedAngleDifference(line->segment.UndirectedAngle(), w.UndirectedAngle()),
                1.0 * M_PI / 180.0);
      // Offset: both true end points lie on the fitted line within 8 cm (sigma 8 cm per point).
      Segment2 fitted = line->segment;
      EXPECT_LT(std::abs(fitted.SignedLineDistance(w.a)), 0.08);
      EXPECT_LT(std::abs(fitted.SignedLineDistance(w.b)), 0.08);
      // End points within 1.5 m: the extent of the inliers, which uniform clutter inside the
      // inlier band can prolong by up to one max_gap_m (0.2 clutter points per m^2 here).
      EXPECT_LT(EndPointError(fitted, w), 1.5);
      max_end_error = std::max(max_end_error, EndPointError(fitted, w));
      sum_end_error += EndPointError(fitted, w);
      // Hesse form is consistent with the segment.
      const Eigen::Vector2d n(std::cos(line->phi_rad), std::sin(line->phi_rad));
      EXPECT_NEAR(n.dot(fitted.a), line->rho_m, 1e-9);
      EXPECT_GE(line->rho_m, 0.0);
    }
    EXPECT_LT(sum_end_error / walls.size(), 0.7) << "mean end point error";
    // The clutter does not produce more than one spurious line.
    EXPECT_LE(result.lines.size(), walls.size() + 1);
  }
}

TEST(LineMsac, SplitsInliersAtGaps) {
  std::mt19937 rng(5);
  std::vector<Eigen::Vector2d> points = NoisySegment({0.0, 5.0}, {10.0, 5.0}, 0.05, 60, &rng);
  Append(NoisySegment({16.0, 5.0}, {26.0, 5.0}, 0.05, 60, &rng), &points);  // 6 m gap.
  LineMsacOptions options;
  options.merge_collinear = false;
  const LineMsacResult result = ExtractLines(points, {}, options);
  ASSERT_EQ(result.lines.size(), 2u);
  double lo = 1e9, hi = -1e9;
  for (const auto& l : result.lines) {
    EXPECT_LT(l.segment.Length(), 10.5);
    lo = std::min({lo, l.segment.a.x(), l.segment.b.x()});
    hi = std::max({hi, l.segment.a.x(), l.segment.b.x()});
  }
  EXPECT_NEAR(lo, 0.0, 0.5);
  EXPECT_NEAR(hi, 26.0, 0.5);
}

// A row of parallel-parked cars seen along the flanks (4.5 m bodies, 1.3 m apart, as dense as a
// wall): with a gap split below the space between the cars (1.2 m) and a minimum length above a
// car's (5 m) it falls apart into pieces that are no line, while a wall of the same extent and
// density stays one line; with the defaults (2 m, 4 m) the row is a line.
TEST(LineMsac, RowOfParkedCarsSplitsBelowTheSpaceBetweenCars) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector2d> row;
    for (int car = 0; car < 4; ++car) {
      const double x0 = 5.8 * car;
      Append(NoisySegment({x0, 4.0}, {x0 + 4.5, 4.0}, 0.05, 40, &rng), &row);
    }
    LineMsacOptions options;
    options.seed = seed;
    options.max_gap_m = 1.2;
    options.min_length_m = 5.0;
    EXPECT_TRUE(ExtractLines(row, {}, options).lines.empty());
    const std::vector<Eigen::Vector2d> wall = NoisySegment({0.0, 4.0}, {21.9, 4.0}, 0.05, 160, &rng);
    const LineMsacResult walls = ExtractLines(wall, {}, options);
    ASSERT_EQ(walls.lines.size(), 1u);
    EXPECT_GT(walls.lines[0].segment.Length(), 20.5);  // The inliers' extent: ends within the spacing.
    options = LineMsacOptions{};
    options.seed = seed;
    EXPECT_FALSE(ExtractLines(row, {}, options).lines.empty());
  }
}

TEST(LineMsac, MergesOverlappingCollinearSegments) {
  // Two halves of one wall given as separate candidates of two lines: a and b overlap.
  std::mt19937 rng(9);
  std::vector<Eigen::Vector2d> points = NoisySegment({0.0, 0.0}, {12.0, 3.0}, 0.05, 80, &rng);
  LineSegmentFit a = FitLineSegment(points, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, 0.05);
  EXPECT_EQ(a.point_indices.size(), 10u);
  LineMsacOptions options;
  options.max_hypotheses = 3;  // Weak sampling: more than one pass may be needed; merging joins.
  const LineMsacResult result = ExtractLines(points, {}, options);
  ASSERT_EQ(result.lines.size(), 1u);
  EXPECT_NEAR(result.lines[0].segment.Length(), std::hypot(12.0, 3.0), 0.8);
}

TEST(LineMsac, CovarianceMatchesMonteCarloSpread) {
  // The (phi, rho) covariance of FitLineSegment against the spread over many noisy draws.
  const double sigma = 0.1;
  std::vector<Eigen::Vector2d> params;
  Eigen::Matrix2d mean_cov = Eigen::Matrix2d::Zero();
  const int draws = 400;
  std::vector<int> idx(40);
  for (int i = 0; i < 40; ++i) idx[i] = i;
  for (int k = 0; k < draws; ++k) {
    std::mt19937 rng(100 + k);
    const auto pts = NoisySegment({2.0, 8.0}, {12.0, 10.0}, sigma, 40, &rng);
    const LineSegmentFit fit = FitLineSegment(pts, idx, 0.01);
    params.emplace_back(fit.phi_rad, fit.rho_m);
    mean_cov += fit.covariance / draws;
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : params) mean += p / draws;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : params) cov += (p - mean) * (p - mean).transpose() / (draws - 1);
  EXPECT_NEAR(std::sqrt(cov(0, 0)), std::sqrt(mean_cov(0, 0)), 0.15 * std::sqrt(mean_cov(0, 0)));
  EXPECT_NEAR(std::sqrt(cov(1, 1)), std::sqrt(mean_cov(1, 1)), 0.15 * std::sqrt(mean_cov(1, 1)));
  const double corr = cov(0, 1) / std::sqrt(cov(0, 0) * cov(1, 1));
  const double corr_model = mean_cov(0, 1) / std::sqrt(mean_cov(0, 0) * mean_cov(1, 1));
  EXPECT_NEAR(corr, corr_model, 0.1);
}

TEST(LineMsac, IgnoresABlobAndFindsNothingInPureClutter) {
  std::mt19937 rng(3);
  std::vector<Eigen::Vector2d> points = GaussianBlob({5.0, 5.0}, 0.2, 30, &rng);
  Append(UniformClutter({-20.0, -20.0}, {20.0, 20.0}, 150, &rng), &points);
  const LineMsacResult result = ExtractLines(points, {}, LineMsacOptions{});
  EXPECT_TRUE(result.lines.empty()) << result.lines.size() << " spurious lines";
  EXPECT_EQ(result.unused_indices.size(), points.size());
}

TEST(LineMsac, UsesOnlyTheCandidates) {
  std::mt19937 rng(4);
  std::vector<Eigen::Vector2d> points = NoisySegment({0.0, 0.0}, {10.0, 0.0}, 0.05, 50, &rng);
  Append(NoisySegment({0.0, 5.0}, {10.0, 5.0}, 0.05, 50, &rng), &points);
  std::vector<int> second_only;
  for (int i = 50; i < 100; ++i) second_only.push_back(i);
  const LineMsacResult result = ExtractLines(points, second_only, LineMsacOptions{});
  ASSERT_EQ(result.lines.size(), 1u);
  for (int i : result.lines[0].point_indices) EXPECT_GE(i, 50);
}

TEST(LineMsac, OptionsRejectBadValues) {
  LineMsacOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.inlier_threshold_m = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = LineMsacOptions{};
  o.min_points = 1;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace rl::radar
