#include "localizer/slam/map_consensus.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rl::slam {
namespace {

ConsensusPair PointPair(int query, int target, const Eigen::Vector2d& state, const Eigen::Vector2d& map,
                        bool anchor = false) {
  ConsensusPair p;
  p.query = query;
  p.target = target;
  p.anchor = anchor;
  p.kind = ObservationKind::kPoint;
  p.state_in_map = Segment2{state, state};
  p.map_geometry = Segment2{map, map};
  p.sigma_m = 0.2;
  p.gate_chi2 = 1.0;
  return p;
}

ConsensusPair LinePair(int query, int target, const Segment2& state, const Segment2& map) {
  ConsensusPair p;
  p.query = query;
  p.target = target;
  p.kind = ObservationKind::kLine;
  p.state_in_map = state;
  p.map_geometry = map;
  p.sigma_m = 0.2;
  p.gate_chi2 = 1.0;
  return p;
}

// Map poles; the window's states are the map seen through a pose error `drift` (the states are
// drift^-1 * map), as after a stretch of dead reckoning.
const std::vector<Eigen::Vector2d> kPoles = {{10, 3}, {-6, 8}, {4, -9}, {-12, -5}, {20, -2}};

TEST(MapConsensus, AcceptsPairsAgreeingOnOneCorrectionAndFindsIt) {
  for (const SE2& drift : {SE2(1.5, -0.8, 0.03), SE2(-2.0, 1.0, -0.04), SE2(0.0, 0.0, 0.0)}) {
    std::vector<ConsensusPair> pairs;
    for (int i = 0; i < static_cast<int>(kPoles.size()); ++i) {
      pairs.push_back(PointPair(i, i, drift.Inverse() * kPoles[i], kPoles[i]));
    }
    const MapConsensus c = FindMapConsensus(pairs, 0.1, MapConsensusOptions{});
    ASSERT_EQ(c.outcome, MapConsensus::Outcome::kAccepted);
    EXPECT_EQ(c.support, 5);
    EXPECT_EQ(c.associated_pairs.size(), 5u);
    for (const Eigen::Vector2d& p : kPoles) {
      EXPECT_LT((c.correction * (drift.Inverse() * p) - p).norm(), 0.05);
    }
  }
}

TEST(MapConsensus, RejectsAWrongPairThatFitsTheIndividualGate) {
  // Four poles agree on a 1.5 m correction; a fifth state matches a map pole 2 m off that
  // correction (a parked car beside a pole): it passed the wide individual gate, not this one.
  const SE2 drift(1.5, 0.0, 0.0);
  std::vector<ConsensusPair> pairs;
  for (int i = 0; i < 4; ++i) pairs.push_back(PointPair(i, i, drift.Inverse() * kPoles[i], kPoles[i]));
  pairs.push_back(PointPair(4, 4, drift.Inverse() * kPoles[4] + Eigen::Vector2d(0.0, 2.0), kPoles[4]));
  const MapConsensus c = FindMapConsensus(pairs, 0.1, MapConsensusOptions{});
  ASSERT_EQ(c.outcome, MapConsensus::Outcome::kAccepted);
  EXPECT_EQ(c.support, 4);
  for (int k : c.associated_pairs) EXPECT_NE(pairs[k].query, 4);
  EXPECT_EQ(c.associated_pairs.size(), 4u);
}

TEST(MapConsensus, TooFewAgreeingLandmarksMoveNothing) {
  std::vector<ConsensusPair> pairs = {PointPair(0, 0, {8.0, 3.0}, kPoles[0]), PointPair(1, 1, {-8.0, 8.0}, kPoles[1])};
  const MapConsensus c = FindMapConsensus(pairs, 0.1, MapConsensusOptions{});
  EXPECT_EQ(c.outcome, MapConsensus::Outcome::kTooFewSupport);
  EXPECT_TRUE(c.associated_pairs.empty());
}

TEST(MapConsensus, AnchorsSupportANewPairButAreNotDecidedAgain) {
  // Two associations of the window already agree with the map; one new pair agrees too.
  std::vector<ConsensusPair> pairs = {PointPair(0, 0, kPoles[0], kPoles[0], /*anchor=*/true),
                                      PointPair(1, 1, kPoles[1], kPoles[1], /*anchor=*/true),
                                      PointPair(2, 2, kPoles[2] + Eigen::Vector2d(0.1, 0.0), kPoles[2])};
  const MapConsensus c = FindMapConsensus(pairs, 0.1, MapConsensusOptions{});
  ASSERT_EQ(c.outcome, MapConsensus::Outcome::kAccepted);
  EXPECT_EQ(c.support, 3);
  ASSERT_EQ(c.associated_pairs.size(), 1u);
  EXPECT_EQ(pairs[c.associated_pairs[0]].query, 2);
}

TEST(MapConsensus, ARegularRowOfPolesIsAmbiguous) {
  // Poles every 5 m along a street; three states match each pole and the next one: two
  // corrections 5 m apart explain the same number of landmarks.
  std::vector<ConsensusPair> pairs;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d state(5.0 * i + 2.5, 0.0);
    pairs.push_back(PointPair(i, i, state, Eigen::Vector2d(5.0 * i, 0.0)));
    pairs.push_back(PointPair(i, i + 1, state, Eigen::Vector2d(5.0 * (i + 1), 0.0)));
  }
  const MapConsensus c = FindMapConsensus(pairs, 0.1, MapConsensusOptions{});
  EXPECT_EQ(c.outcome, MapConsensus::Outcome::kAmbiguous);
  EXPECT_TRUE(c.associated_pairs.empty());
}

TEST(MapConsensus, AWallConstrainsTheCorrectionAcrossItAndInRotation) {
  // Two poles fix a translation; a wall seen 0.8 m in front of its map line is consistent only
  // with the correction that moves it back, and a wall at a wrong angle is refused.
  const SE2 drift(0.0, -0.8, 0.0);
  std::vector<ConsensusPair> pairs = {PointPair(0, 0, drift.Inverse() * kPoles[0], kPoles[0]),
                                      PointPair(1, 1, drift.Inverse() * kPoles[1], kPoles[1])};
  const Segment2 wall_map{{-20.0, 15.0}, {30.0, 15.0}};
  pairs.push_back(LinePair(2, 10, Segment2{drift.Inverse() * Eigen::Vector2d(-5.0, 15.0),
                                           drift.Inverse() * Eigen::Vector2d(5.0, 15.0)},
                           wall_map));
  pairs.push_back(LinePair(3, 11, Segment2{{-5.0, 13.0}, {5.0, 16.0}}, Segment2{{-20.0, 14.5}, {30.0, 14.5}}));
  const MapConsensus c = FindMapConsensus(pairs, 0.1, MapConsensusOptions{});
  ASSERT_EQ(c.outcome, MapConsensus::Outcome::kAccepted);
  EXPECT_EQ(c.support, 3);
  bool wall = false;
  for (int k : c.associated_pairs) {
    EXPECT_NE(pairs[k].query, 3);
    wall = wall || pairs[k].query == 2;
  }
  EXPECT_TRUE(wall);
}

TEST(MapConsensus, OptionsAreValidated) {
  MapConsensusOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.min_support = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = MapConsensusOptions{};
  o.gate_chi2 = -1.0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace rl::slam
