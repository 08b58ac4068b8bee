#pragma once

// Accuracy of a radar odometry (odometry.csv) against the reference motion of truth.csv, as the
// paper's Eq. (4) reports it: mean and standard deviation of the residuals r = estimate - truth
// of v_x, v_y (m/s) and the yaw rate (deg/s). The truth is interpolated linearly in time at each
// odometry time (its vx, vy, yaw_rate columns); odometry times outside the truth's span are
// counted as outside and left out. Cycles with status `failed` are counted, not evaluated.
// Also the SVG plot of Fig. 6: truth, raw and filtered signal, predicted cycles marked.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/json.h"

namespace rl::eval {

struct ResidualStats {
  int count = 0;
  double mean = 0.0;
  double std = 0.0;     // Sample standard deviation.
  double rms = 0.0;
  double p95_abs = 0.0;
};

struct OdometryEvaluation {
  int cycles = 0, ok = 0, predicted = 0, failed = 0, outside_truth = 0;
  ResidualStats vx_mps, vy_mps, yaw_rate_degps;          // ok + predicted cycles.
  ResidualStats vx_ok_mps, yaw_rate_ok_degps;            // ok cycles only.
};

// (yaw_rate, vx, vy) of the truth at t, linearly interpolated; nullopt outside the span or when
// the truth lacks the motion columns.
std::optional<Eigen::Vector3d> InterpolateTruthMotion(const std::vector<TruthSample>& truth,
                                                      Timestamp t);

// (yaw_rate, vx, vy) of an odometry's accepted ("ok") output at t, linearly interpolated: the
// radar reference of the self-calibration (paper Step 3b). nullopt outside the span or when
// either neighbouring cycle is not "ok".
std::optional<Eigen::Vector3d> InterpolateOdometry(const std::vector<OdometrySample>& odometry,
                                                   Timestamp t);

OdometryEvaluation EvaluateOdometry(const std::vector<OdometrySample>& odometry,
                                    const std::vector<TruthSample>& truth);
json::Value OdometryEvaluationToJson(const OdometryEvaluation& e);

// The raw (before Step 4a) estimate of a cycle, for the plot.
struct RawOdometrySample {
  Timestamp t;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();  // (yaw_rate, vx, vy)
  bool valid = false;
};

// Three panels (yaw rate in deg/s, v_x, v_y in m/s over time): truth, raw, filtered, and the
// predicted cycles marked. Self-contained SVG text.
std::string OdometryPlotSvg(const std::vector<OdometrySample>& odometry,
                            const std::vector<RawOdometrySample>& raw,
                            const std::vector<TruthSample>& truth, const std::string& title);

}  // namespace rl::eval
