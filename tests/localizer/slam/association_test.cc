#include <gtest/gtest.h>

#include "localizer/slam/association.h"

namespace rl::slam {
namespace {

TEST(Associate, TakesTheOnlyCandidateInsideTheGate) {
  const auto d = Associate(1, {{0, 7, 1.0}, {0, 8, 50.0}}, true, AssociationOptions{});
  EXPECT_EQ(d[0].outcome, AssociationOutcome::kAssociated);
  EXPECT_EQ(d[0].b, 7);
}

TEST(Associate, NothingInsideTheGateIsNoCandidate) {
  const auto d = Associate(1, {{0, 7, 12.0}}, true, AssociationOptions{});
  EXPECT_EQ(d[0].outcome, AssociationOutcome::kNoCandidate);
}

TEST(Associate, RefusesWhenTheRunnerUpIsNearlyAsGood) {
  // A point half-way between two poles: second-best test.
  const auto d = Associate(1, {{0, 1, 2.0}, {0, 2, 3.0}}, true, AssociationOptions{});
  EXPECT_EQ(d[0].outcome, AssociationOutcome::kAmbiguous);
}

TEST(Associate, RefusesATargetTwoQueriesCompeteFor) {
  // The pole and a parked car next to it both fit the map pole: neither is taken...
  auto d = Associate(2, {{0, 5, 1.0}, {1, 5, 2.5}}, true, AssociationOptions{});
  EXPECT_EQ(d[0].outcome, AssociationOutcome::kAmbiguous);
  EXPECT_EQ(d[1].outcome, AssociationOutcome::kAmbiguous);
  // ...unless one fits clearly better: then only that one.
  d = Associate(2, {{0, 5, 0.3}, {1, 5, 6.0}}, true, AssociationOptions{});
  EXPECT_EQ(d[0].outcome, AssociationOutcome::kAssociated);
  EXPECT_EQ(d[1].outcome, AssociationOutcome::kAmbiguous);
  // Non-exclusive targets (parts of one long wall) accept both.
  d = Associate(2, {{0, 5, 1.0}, {1, 5, 2.5}}, false, AssociationOptions{});
  EXPECT_EQ(d[0].outcome, AssociationOutcome::kAssociated);
  EXPECT_EQ(d[1].outcome, AssociationOutcome::kAssociated);
}

TEST(PointChi2, IsTheMahalanobisDistance) {
  const double chi2 = PointChi2({1.0, 0.0}, Eigen::Matrix2d::Identity() * 0.5, {0.0, 0.0},
                                Eigen::Matrix2d::Identity() * 0.5);
  EXPECT_NEAR(chi2, 1.0, 1e-12);
}

LandmarkState Wall(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  LandmarkState s;
  s.kind = ObservationKind::kLine;
  s.value = LineFromSegment(a, b);
  const Eigen::Vector2d t = LineDirection(s.value.x());
  s.extent_min_m = std::min(t.dot(a), t.dot(b));
  s.extent_max_m = std::max(t.dot(a), t.dot(b));
  return s;
}

TEST(SegmentToLineChi2, MeasuresTheDistanceAcrossTheLineOnly) {
  const LandmarkState wall = Wall({0, 5}, {20, 5});
  // Shifted along the wall: no cost. Across: (0.2 / 0.1)^2 = 4.
  EXPECT_NEAR(SegmentToLineChi2(Segment2{{3, 5}, {9, 5}}, wall, 0.1, {}), 0.0, 1e-9);
  EXPECT_NEAR(SegmentToLineChi2(Segment2{{3, 5.2}, {9, 5.2}}, wall, 0.1, {}), 4.0, 1e-9);
  // Not parallel, or beyond the extent: no match at all.
  EXPECT_TRUE(std::isinf(SegmentToLineChi2(Segment2{{3, 5}, {9, 8}}, wall, 0.1, {})));
  EXPECT_TRUE(std::isinf(SegmentToLineChi2(Segment2{{40, 5}, {50, 5}}, wall, 0.1, {})));
}

TEST(LineToMapSegmentChi2, ClipsTheMapSegmentToTheObservedExtent) {
  // A landmark line seen from x = 10..14, slightly rotated against a 100 m map wall: only the
  // clipped part counts, so the far end of the wall does not blow up the distance.
  const LandmarkState seen = Wall({10, 0.0}, {14, 0.04});
  Segment2 clipped;
  const double chi2 = LineToMapSegmentChi2(seen, Segment2{{0, 0}, {100, 0}}, 0.1, {}, &clipped);
  EXPECT_LT(chi2, 1.0);
  EXPECT_NEAR(clipped.a.x(), 10.0, 0.05);
  EXPECT_NEAR(clipped.b.x(), 14.0, 0.05);
}

TEST(LineToMapSegmentChi2, RefusesAShortMapWallUnderALongLandmark) {
  // A 40 m landmark line (a facade chain) over a 10 m map wall: 14 m of it within the 2 m
  // margin, 0.35 of its extent. Refused at a minimum coverage of 0.4, matched without one.
  const LandmarkState long_line = Wall({0, 0}, {40, 0});
  const Segment2 short_wall{{12, 0.1}, {22, 0.1}};
  AssociationOptions options;
  options.line_extent_margin_m = 2.0;
  EXPECT_LT(LineToMapSegmentChi2(long_line, short_wall, 0.1, options), 2.0);
  options.line_min_coverage = 0.4;
  EXPECT_TRUE(std::isinf(LineToMapSegmentChi2(long_line, short_wall, 0.1, options)));
  // A 20 m map wall covers 24 m of it (0.6): matched.
  EXPECT_LT(LineToMapSegmentChi2(long_line, Segment2{{12, 0.1}, {32, 0.1}}, 0.1, options), 2.0);
  // A short landmark inside a long wall is always covered.
  EXPECT_LT(LineToMapSegmentChi2(Wall({15, 0}, {18, 0}), short_wall, 0.1, options), 2.0);
  options.line_min_coverage = 1.5;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace rl::slam
