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

TEST(LineCoverage, CountsTheMapSegmentsThatContinueTheWall) {
  // A 40 m landmark line (a facade) over a 10 m map wall: 14 m of it within the 2 m margin.
  const LandmarkState long_line = Wall({0, 0}, {40, 0});
  const Segment2 short_wall{{12, 0.1}, {22, 0.1}};
  EXPECT_NEAR(LineCoverage(long_line, short_wall, {}, 2.0, 0.3), 14.0 / 40.0, 1e-9);
  // The next buildings of the facade continue it (within 0.3 m of its line): 10-36 m covered.
  const std::vector<Segment2> facade = {{{22, 0.1}, {30, 0.2}}, {{30.5, 0.0}, {34, 0.15}}};
  EXPECT_NEAR(LineCoverage(long_line, short_wall, facade, 2.0, 0.3), 26.0 / 40.0, 1e-9);
  // A wall 1 m behind, or across, does not continue it; overlapping parts count once.
  const std::vector<Segment2> others = {{{22, 1.1}, {40, 1.1}}, {{25, -5}, {25, 5}}, {{14, 0.1}, {20, 0.1}}};
  EXPECT_NEAR(LineCoverage(long_line, short_wall, others, 2.0, 0.3), 14.0 / 40.0, 1e-9);
  // A short landmark inside a long wall is covered in full.
  EXPECT_NEAR(LineCoverage(Wall({15, 0}, {18, 0}), short_wall, {}, 2.0, 0.3), 1.0, 1e-9);
}

}  // namespace
}  // namespace rl::slam
