// Wrong associations the paper names (Sec. IV-C): a parked car next to a pole, a container
// that looks like a building wall. A stationary vehicle at the origin sees four map poles
// that fix its pose, plus the impostor.

#include <gtest/gtest.h>

#include "localizer/slam/graph_localizer.h"
#include "tests/helpers/slam_scenes.h"

namespace rl::slam {
namespace {

struct StaticScene {
  std::vector<LocalMapLandmark> map = {
      {"p_a", LandmarkClass::kPole, {{12.0, 4.0}}, 0.05},   {"p_b", LandmarkClass::kPole, {{-8.0, 6.0}}, 0.05},
      {"p_c", LandmarkClass::kPole, {{5.0, -9.0}}, 0.05},   {"p_d", LandmarkClass::kPole, {{-10.0, -7.0}}, 0.05},
      {"target", LandmarkClass::kPole, {{6.0, 3.0}}, 0.05},
      {"wall", LandmarkClass::kWall, {{-20.0, 15.0}, {40.0, 15.0}}, 0.05}};
};

// Runs 3 s at 10 Hz with the given extra observations (vehicle frame = map frame here).
std::unique_ptr<GraphLocalizer> RunStatic(const std::vector<Observation>& extra, bool with_target_pole, double initial_error_m,
                                          bool map_consensus = true) {
  GraphLocalizerOptions o;
  o.map_consensus_enabled = map_consensus;
  o.initial_pose = SE2(initial_error_m, -initial_error_m, 0.0);
  auto loc = std::make_unique<GraphLocalizer>(o);
  StaticScene scene;
  loc->SetMap(scene.map);
  for (int i = 0; i <= 30; ++i) {
    const Timestamp t(0.1 * i);
    loc->AddTwist(testing::StandingStillTwist(t));
    ObservationBatch b;
    b.t = t;
    b.source = MeasurementSource::kRadar;
    for (const auto& m : scene.map) {
      if (m.points_m.size() != 1 || (m.id == "target" && !with_target_pole)) continue;
      Observation& obs = b.observations.emplace_back();
      obs.p0_in_vehicle = m.points_m[0] + Eigen::Vector2d(0.02 * ((i % 3) - 1), 0.02 * ((i % 5) - 2) / 2.0);
      obs.sigma_m = 0.15;
    }
    for (const auto& e : extra) b.observations.push_back(e);
    loc->AddObservations(b);
    loc->Update(t);
  }
  return loc;
}

const LandmarkState* Near(const std::vector<LandmarkState>& l, const Eigen::Vector2d& p, ObservationKind kind) {
  const LandmarkState* best = nullptr;
  double d_best = 1.0;
  for (const auto& s : l) {
    if (s.kind != kind) continue;
    Eigen::Vector2d q = s.value;
    if (kind == ObservationKind::kLine) q = LineNormal(s.value.x()) * s.value.y();
    const double d = kind == ObservationKind::kPoint ? (q - p).norm() : std::abs(LineNormal(s.value.x()).dot(p) - s.value.y());
    if (d < d_best) {
      d_best = d;
      best = &s;
    }
  }
  return best;
}

Observation Point(double x, double y) {
  Observation o;
  o.p0_in_vehicle = {x, y};
  o.sigma_m = 0.15;
  return o;
}

TEST(WrongAssociation, ParkedCarBesideAPoleIsNotMatchedToIt) {
  for (bool consensus : {true, false}) {
  for (double initial_error : {0.0, 0.5}) {
    const auto loc = RunStatic({Point(7.2, 3.0)}, /*with_target_pole=*/true, initial_error, consensus);
    const auto landmarks = loc->Landmarks();
    const LandmarkState* pole = Near(landmarks, {6.0, 3.0}, ObservationKind::kPoint);
    const LandmarkState* car = Near(landmarks, {7.2, 3.0}, ObservationKind::kPoint);
    ASSERT_NE(pole, nullptr);
    ASSERT_NE(car, nullptr);
    ASSERT_NE(pole, car);
    EXPECT_EQ(pole->map_id.value_or(""), "target") << initial_error;
    EXPECT_FALSE(car->map_id.has_value()) << initial_error;
    // Without the consensus, with the pose still uncertain, both fitted the map pole: the
    // ambiguity test held it back. With it, the four other poles fix the correction and the
    // car lies outside the gate that follows.
    if (initial_error > 0.0 && !consensus) {
      EXPECT_GT(loc->summary().map_ambiguous, 0);
    }
  }
  }
}

TEST(WrongAssociation, ParkedCarHidingThePoleIsNotMatchedEither) {
  const auto loc = RunStatic({Point(7.2, 3.0)}, /*with_target_pole=*/false, 0.5);
  const auto landmarks = loc->Landmarks();
  const LandmarkState* car = Near(landmarks, {7.2, 3.0}, ObservationKind::kPoint);
  ASSERT_NE(car, nullptr);
  EXPECT_FALSE(car->map_id.has_value());
}

TEST(WrongAssociation, ContainerInFrontOfABuildingIsNotTakenForItsWall) {
  // The container's side, 2 m in front of the wall (which it hides), seen as a radar line.
  Observation container;
  container.kind = ObservationKind::kLine;
  container.p0_in_vehicle = {2.0, 13.0};
  container.p1_in_vehicle = {14.0, 13.0};
  container.sigma_m = 0.15;
  for (double initial_error : {0.0, 0.7}) {
    const auto loc = RunStatic({container}, true, initial_error);
    const auto landmarks = loc->Landmarks();
    const LandmarkState* line = Near(landmarks, {8.0, 13.0}, ObservationKind::kLine);
    ASSERT_NE(line, nullptr);
    EXPECT_FALSE(line->map_id.has_value()) << initial_error;
  }
}

TEST(WrongAssociation, TheRealWallIsMatched) {
  Observation wall;
  wall.kind = ObservationKind::kLine;
  wall.p0_in_vehicle = {2.0, 15.0};
  wall.p1_in_vehicle = {14.0, 15.0};
  wall.sigma_m = 0.15;
  const auto loc = RunStatic({wall}, true, 0.3);
  const auto landmarks = loc->Landmarks();
  const LandmarkState* line = Near(landmarks, {8.0, 15.0}, ObservationKind::kLine);
  ASSERT_NE(line, nullptr);
  EXPECT_EQ(line->map_id.value_or(""), "wall");
}

}  // namespace
}  // namespace rl::slam
