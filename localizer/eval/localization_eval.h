#pragma once

// Accuracy of a localization run against a reference (paper Sec. IV-C, Tab. I, Fig. 4-5;
// drive-log spec "Accuracy figures"): at every reference time the pose stream is linearly
// interpolated; the position error is split into longitudinal (along the reference heading) and
// lateral (perpendicular) parts; "1 sigma" / "2 sigma" are the 68.2nd / 95.4th percentiles of
// the error's magnitude. Reference times outside the pose stream, or in a gap of the pose stream
// longer than max_gap_s, are missing and reported as such.

#include <optional>
#include <string>
#include <vector>

#include "common/drive_data.h"

namespace rl::eval {

struct LocalizationEvalOptions {
  double max_gap_s = 1.0;  // Poses further apart than this are not interpolated across.
};

struct PoseError {
  Timestamp t;
  Eigen::Vector2d reference_position = Eigen::Vector2d::Zero();
  double longitudinal_m = 0.0;   // Signed, along the reference heading.
  double lateral_m = 0.0;        // Signed, to the left.
  double absolute_m = 0.0;
  double yaw_rad = 0.0;          // Signed, estimate - reference.
};

// Percentiles of |error| (the paper's 1 sigma / 2 sigma) and more.
struct ErrorStats {
  int count = 0;
  double p50 = 0.0, sigma1 = 0.0, sigma2 = 0.0, max = 0.0, mean = 0.0, rms = 0.0;
};

struct LocalizationEval {
  std::vector<PoseError> errors;     // One per covered reference time.
  std::vector<Timestamp> missing;    // Reference times not covered by the pose stream.
  int reference_count = 0;
  ErrorStats lateral, longitudinal, absolute, yaw;
  int over_5m = 0;                   // "Never lost": absolute errors above 5 m.
};

// Percentile (linear interpolation between order statistics) of |values|, q in [0, 1].
double AbsPercentile(std::vector<double> values, double q);
ErrorStats Stats(const std::vector<double>& values);

LocalizationEval EvaluateLocalization(const std::vector<TruthSample>& reference,
                                      const std::vector<PoseEstimate>& poses,
                                      const LocalizationEvalOptions& options = {});

// Residuals of an odometry stream against the reference motion (truth vx, vy, yaw_rate where
// present), paper Eq. (5): mean and standard deviation per component.
struct OdometryResiduals {
  int count = 0;
  double vx_mean_mps = 0.0, vx_std_mps = 0.0;
  double vy_mean_mps = 0.0, vy_std_mps = 0.0;
  double yaw_rate_mean_radps = 0.0, yaw_rate_std_radps = 0.0;
};
std::optional<OdometryResiduals> EvaluateOdometry(const std::vector<TruthSample>& reference,
                                                  const std::vector<OdometrySample>& odometry);

// Dead reckoning of an odometry stream from a start pose (the radar odometry's path, Fig. 4).
std::vector<Eigen::Vector2d> DeadReckon(const std::vector<OdometrySample>& odometry, const SE2& start,
                                        Timestamp from);

}  // namespace rl::eval
