// The radar line model error (GraphLocalizerOptions::radar_line_model_sigma_m / _rad). A
// stationary vehicle (wheel odometry: standing still) sees a road edge for 2 s; then, as in a
// turn, the edge's next chord 1.5 deg off it, which local association merges into the edge's
// (infinite) line. With the fit's sigma alone (0.03 m, an angle to 0.2 deg over 12 m) the chord
// turns the vehicle's heading by its whole angle at once to make itself collinear; with the
// model error the odometry (standing still) holds most of it.

#include <cmath>

#include <gtest/gtest.h>

#include "localizer/slam/graph_localizer.h"
#include "tests/helpers/slam_scenes.h"

namespace rl::slam {
namespace {

Observation Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  Observation o;
  o.kind = ObservationKind::kLine;
  o.p0_in_vehicle = a;
  o.p1_in_vehicle = b;
  o.sigma_m = 0.03;  // The fit's own claim, as the radar features give it.
  return o;
}

struct ChordRun {
  double final_yaw_deg = 0.0;
  int line_states = 0;
};

// Runs 3 s at 10 Hz in mapping mode (the frame of the first pose): 2 s of the edge, 1 s of the chord.
ChordRun RunChord(const GraphLocalizerOptions& options) {
  GraphLocalizer loc(options);
  const double chord_angle = 1.5 * M_PI / 180.0;
  const Eigen::Vector2d chord_a(6.0, 10.0);
  const Eigen::Vector2d chord_b = chord_a + 12.0 * Eigen::Vector2d(std::cos(chord_angle), std::sin(chord_angle));
  ChordRun run;
  for (int i = 0; i <= 30; ++i) {
    const Timestamp t(0.1 * i);
    loc.AddTwist(testing::StandingStillTwist(t));
    ObservationBatch batch;
    batch.t = t;
    batch.source = MeasurementSource::kRadar;
    batch.observations.push_back(i < 20 ? Line({0.0, 10.0}, {12.0, 10.0}) : Line(chord_a, chord_b));
    loc.AddObservations(batch);
    if (const auto out = loc.Update(t)) run.final_yaw_deg = out->pose.T_map_vehicle.yaw() * 180.0 / M_PI;
  }
  for (const LandmarkState& s : loc.Landmarks()) run.line_states += s.kind == ObservationKind::kLine ? 1 : 0;
  return run;
}

TEST(RadarLineModel, ChordDoesNotTurnTheHeadingWithTheModelError) {
  GraphLocalizerOptions options;  // Defaults: the model error on.
  ASSERT_TRUE(options.Validate().ok());
  const ChordRun run = RunChord(options);
  EXPECT_EQ(run.line_states, 1);  // Merged, as without the model: the weight is what differs.
  EXPECT_LT(std::abs(run.final_yaw_deg), 0.75);  // Less than half the chord's 1.5 deg (0.51 measured).
}

TEST(RadarLineModel, FitSigmaAloneLetsTheChordTurnTheHeading) {
  GraphLocalizerOptions options;
  options.radar_line_model_sigma_m = 0.0;
  options.radar_line_model_sigma_rad = 0.0;
  const ChordRun run = RunChord(options);
  EXPECT_EQ(run.line_states, 1);
  EXPECT_LT(run.final_yaw_deg, -1.2);  // Turned by all of the chord's 1.5 deg (1.497 measured).
}

TEST(RadarLineModel, OptionsAreValidated) {
  GraphLocalizerOptions options;
  options.radar_line_model_sigma_m = -1.0;
  EXPECT_FALSE(options.Validate().ok());
  options.radar_line_model_sigma_m = 2.0;
  options.radar_line_model_sigma_rad = std::nan("");
  EXPECT_FALSE(options.Validate().ok());
  options.radar_line_model_sigma_rad = 0.5;
  EXPECT_FALSE(options.Validate().ok());
  options.radar_line_model_sigma_rad = 0.1;
  EXPECT_TRUE(options.Validate().ok());
}

}  // namespace
}  // namespace rl::slam
