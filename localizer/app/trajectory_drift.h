#pragma once

// Drift of a trajectory against a reference (truth.csv): for runs that carry no absolute
// information (radar only, no map: mapping mode in the frame of the first pose), the trajectory
// is aligned to the reference at its first pose and the error is followed from there: end and
// maximum position error, the end error per distance travelled, and the relative pose error
// over fixed distances travelled (the KITTI odometry metric: for every start on the reference
// path, the pose change over the next L metres of the estimate against that of the reference,
// translation in % of L, yaw in deg/m). The same figures for the dead reckoning of odometry.csv
// from the same start tell whether the graph drifts less than the odometry it was given.
// Frames: all poses are T_map_vehicle (m, rad); the aligned trajectory is in the reference's
// frame.

#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/se2.h"

namespace rl::app {

struct TimedPose {
  Timestamp t;
  SE2 T_map_vehicle;
};

struct DriftOptions {
  // Distances travelled (m, along the reference path) of the relative pose error. A length longer
  // than the drive gets count 0.
  std::vector<double> segment_lengths_m = {10.0, 20.0, 50.0, 100.0};
  // A segment starts every segment_step_m along the reference path (1 m: slow parts of the
  // drive do not weigh more than fast ones).
  double segment_step_m = 1.0;
  // Odometry samples further apart than this are a gap: not integrated (as eval::DeadReckon).
  double max_odometry_gap_s = 1.0;
};

struct SegmentDrift {
  double length_m = 0.0;
  int count = 0;                       // Segments of this length within the drive.
  double mean_translation_pct = 0.0;   // |translation error| / length, in %.
  double max_translation_pct = 0.0;
  double mean_yaw_degpm = 0.0;         // |yaw error| / length, deg per m.
};

struct TrajectoryDrift {
  int count = 0;                       // Reference times within the trajectory's span.
  double start_s = 0.0, end_s = 0.0;   // Span evaluated (reference clock, s).
  double length_m = 0.0;               // Reference path length over that span.
  double end_error_m = 0.0;            // Position error at the last reference time.
  double end_error_pct = 0.0;          // end_error_m / length_m, in %.
  double end_yaw_error_deg = 0.0;
  double max_error_m = 0.0;
  double max_error_at_s = 0.0;
  double rms_error_m = 0.0;
  std::vector<SegmentDrift> segments;
};

// The trajectory moved rigidly so that its first pose inside the reference's span lies on the
// reference pose at that time (reference interpolated). Poses outside the span are dropped;
// empty when none is inside.
std::vector<TimedPose> AlignAtStart(const std::vector<TimedPose>& trajectory, const std::vector<TruthSample>& truth);

// Dead reckoning of odometry.csv (body-frame twist, each sample held to the next) from `start`
// at time `from`: the pose after every sample.
std::vector<TimedPose> DeadReckonPoses(const std::vector<OdometrySample>& odometry, const SE2& start, Timestamp from,
                                       const DriftOptions& options = {});

// The reference pose at t, linearly interpolated (false outside the reference's span).
bool ReferencePoseAt(const std::vector<TruthSample>& truth, Timestamp t, SE2* T_map_vehicle);

// Drift of an (aligned) trajectory against the reference; count 0 when they do not overlap.
TrajectoryDrift EvaluateDrift(const std::vector<TruthSample>& truth, const std::vector<TimedPose>& trajectory,
                              const DriftOptions& options = {});

struct PlotPath {
  std::string label;
  std::string color;                   // SVG colour, e.g. "#d62728".
  std::vector<Eigen::Vector2d> points_m;
  bool dots = false;                   // Markers instead of a polyline (GNSS fixes).
};

// The paths in one equal-aspect plot (east right, north up) with a legend; the first path's
// start is marked.
std::string PathsSvg(const std::vector<PlotPath>& paths, const std::string& title);

}  // namespace rl::app
