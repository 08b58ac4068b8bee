#include "localizer/radar/scan_registration.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Dense>

#include "common/statistics.h"

namespace rl::radar {
namespace {

// Nearest neighbours of the target points within one gate, on a grid of gate-sized cells.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector2d>& points, double cell_m) : points_(points), cell_m_(cell_m) {
    for (size_t i = 0; i < points.size(); ++i) cells_[Key(Cell(points[i].x()), Cell(points[i].y()))].push_back(i);
  }

  // The index of the nearest point within `gate_m` (<= the cell size), or -1.
  int Nearest(const Eigen::Vector2d& q, double gate_m) const {
    const int64_t cx = Cell(q.x()), cy = Cell(q.y());
    int best = -1;
    double best_d2 = gate_m * gate_m;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (size_t i : it->second) {
          const double d2 = (points_[i] - q).squaredNorm();
          if (d2 < best_d2) {
            best_d2 = d2;
            best = static_cast<int>(i);
          }
        }
      }
    }
    return best;
  }

 private:
  int64_t Cell(double v) const { return static_cast<int64_t>(std::floor(v / cell_m_)); }
  static uint64_t Key(int64_t cx, int64_t cy) {
    return (static_cast<uint64_t>(cx) << 32) ^ (static_cast<uint64_t>(cy) & 0xffffffffULL);
  }
  const std::vector<Eigen::Vector2d>& points_;
  double cell_m_;
  std::unordered_map<uint64_t, std::vector<size_t>> cells_;
};

}  // namespace

Status ScanRegistrationOptions::Validate() const {
  if (!(max_range_m > 0.0) || !(max_position_sigma_m > 0.0) || gates_m.empty() || iterations_per_gate < 1 ||
      min_correspondences < 3 || max_source_points < min_correspondences ||
      !(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0) ||
      !(max_correction_m > 0.0) || !(max_correction_rad > 0.0)) {
    return InvalidArgumentError(
        "ScanRegistrationOptions: ranges, sigmas and corrections must be positive, gates non-empty, "
        "iterations >= 1, min_correspondences >= 3, min_inlier_fraction in [0, 1]");
  }
  for (double g : gates_m) {
    if (!(g > 0.0)) return InvalidArgumentError("ScanRegistrationOptions: gates must be positive");
  }
  return Status::Ok();
}

Status OdometryDriftOptions::Validate() const {
  if (!(min_travel_m >= 0.0) || !(max_travel_m > min_travel_m) || !(sigma_yaw_rad > 0.0) ||
      !(huber_k > 0.0) || !(outlier_k > huber_k) || min_pairs < 2 || !(min_total_turn_rad >= 0.0)) {
    return InvalidArgumentError(
        "OdometryDriftOptions: 0 <= min_travel_m < max_travel_m, positive sigmas, outlier_k > huber_k > 0, "
        "min_pairs >= 2");
  }
  return Status::Ok();
}

std::vector<Eigen::Vector2d> RegistrationPoints(const AggregatedWindow& window,
                                                const ScanRegistrationOptions& options) {
  std::vector<Eigen::Vector2d> out;
  for (const AggregatedPoint& p : window.points) {
    if (!p.is_static || p.position_sigma_m > options.max_position_sigma_m) continue;
    if (p.p_in_vehicle.norm() > options.max_range_m) continue;
    out.push_back(p.p_in_vehicle);
  }
  return out;
}

PointRegistration RegisterPoints(const std::vector<Eigen::Vector2d>& target,
                                 const std::vector<Eigen::Vector2d>& source, const SE2& initial,
                                 const ScanRegistrationOptions& options) {
  PointRegistration out;
  out.T_a_b = initial;
  if (target.size() < static_cast<size_t>(options.min_correspondences) ||
      source.size() < static_cast<size_t>(options.min_correspondences)) {
    return out;
  }
  // Every stride-th source point: a window holds 2000-4000 static points, a few hundred fix
  // three parameters.
  const size_t stride = std::max<size_t>(
      1, (source.size() + static_cast<size_t>(options.max_source_points) - 1) / static_cast<size_t>(options.max_source_points));
  std::vector<Eigen::Vector2d> sampled;
  for (size_t i = 0; i < source.size(); i += stride) sampled.push_back(source[i]);
  SE2 T = initial;
  int n = 0;
  double sum_d2 = 0.0;
  for (double gate : options.gates_m) {
    const PointGrid grid(target, gate);  // Cells of the gate: the 3 x 3 around a point cover it.
    for (int iteration = 0; iteration < options.iterations_per_gate; ++iteration) {
      // Correspondences at the current pose; the closed-form rigid fit (2-D Procrustes).
      Eigen::Vector2d mean_s = Eigen::Vector2d::Zero(), mean_t = Eigen::Vector2d::Zero();
      std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> matches;
      matches.reserve(sampled.size());
      sum_d2 = 0.0;
      for (const Eigen::Vector2d& s : sampled) {
        const Eigen::Vector2d q = T * s;
        const int j = grid.Nearest(q, gate);
        if (j < 0) continue;
        matches.emplace_back(s, target[static_cast<size_t>(j)]);
        mean_s += s;
        mean_t += target[static_cast<size_t>(j)];
        sum_d2 += (target[static_cast<size_t>(j)] - q).squaredNorm();
      }
      n = static_cast<int>(matches.size());
      if (n < options.min_correspondences) return out;
      mean_s /= n;
      mean_t /= n;
      double sxx = 0.0, sxy = 0.0;  // sum of dot and cross products of the centred pairs.
      for (const auto& [s, t] : matches) {
        const Eigen::Vector2d a = s - mean_s, b = t - mean_t;
        sxx += a.dot(b);
        sxy += a.x() * b.y() - a.y() * b.x();
      }
      const double yaw = std::atan2(sxy, sxx);
      const SE2 next(mean_t - Rotation2(yaw) * mean_s, yaw);
      const bool converged = (next.translation() - T.translation()).norm() < 1e-4 &&
                             std::abs(WrapAngle(next.yaw() - T.yaw())) < 1e-6;
      T = next;
      if (converged) break;
    }
  }
  out.T_a_b = T;
  out.correspondences = n;
  out.inlier_fraction = static_cast<double>(n) / static_cast<double>(sampled.size());
  out.rms_m = n > 0 ? std::sqrt(sum_d2 / n) : 0.0;
  const SE2 correction = initial.Inverse() * T;
  out.ok = n >= options.min_correspondences && out.inlier_fraction >= options.min_inlier_fraction &&
           correction.translation().norm() <= options.max_correction_m &&
           std::abs(correction.yaw()) <= options.max_correction_rad;
  return out;
}

std::vector<WindowPair> RegisterWindowPairs(const std::vector<RadarScan>& scans, const DriveInfo& info,
                                            const MotionStream& motion, const AggregationOptions& aggregation,
                                            int lag_windows, const ScanRegistrationOptions& options) {
  std::vector<WindowPair> pairs;
  if (scans.empty() || motion.empty() || lag_windows < 1) return pairs;
  const std::vector<Timestamp> ends = WindowEnds(scans.front().t, scans.back().t, aggregation);
  std::vector<std::vector<Eigen::Vector2d>> points(ends.size());
  for (size_t w = 0; w < ends.size(); ++w) {
    points[w] = RegistrationPoints(
        AggregateWindow(ScansOfWindow(scans, ends[w], aggregation), info, motion, ends[w], aggregation), options);
  }
  const size_t lag = static_cast<size_t>(lag_windows);
  for (size_t b = lag; b < ends.size(); ++b) {
    const size_t a = b - lag;
    if (!motion.Covers(ends[a], 0.0) || !motion.Covers(ends[b], 0.0)) continue;
    WindowPair& pair = pairs.emplace_back();
    pair.t_a = ends[a];
    pair.t_b = ends[b];
    pair.T_a_b_odometry = motion.Motion(ends[a], ends[b]);
    pair.registration = RegisterPoints(points[a], points[b], pair.T_a_b_odometry, options);
  }
  return pairs;
}

OdometryDriftEstimate EstimateOdometryDrift(const std::vector<WindowPair>& pairs,
                                            const OdometryDriftOptions& options) {
  OdometryDriftEstimate out;
  // Per pair: the regressors (distance d, the registered heading change) and the yaw residual,
  // odometry minus registration.
  struct Row {
    Eigen::Vector2d j;
    double r_yaw;
  };
  std::vector<Row> rows;
  for (const WindowPair& p : pairs) {
    if (!p.registration.ok) continue;
    ++out.pairs_registered;
    const double d = p.T_a_b_odometry.translation().norm();
    if (d < options.min_travel_m || d > options.max_travel_m) continue;
    rows.push_back({Eigen::Vector2d(d, p.registration.T_a_b.yaw()),
                    WrapAngle(p.T_a_b_odometry.yaw() - p.registration.T_a_b.yaw())});
  }
  // Iteratively reweighted least squares of r_yaw = k d + s dpsi (Huber weights at a MAD
  // scale), pairs beyond outlier_k scales dropped for the next round. Without turns s is not
  // estimated (held at 0).
  double scale = options.sigma_yaw_rad;
  Eigen::Vector2d theta = Eigen::Vector2d::Zero();
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  std::vector<bool> keep(rows.size(), true);
  int used = 0;
  double turned = 0.0;
  for (const Row& r : rows) turned += std::abs(r.j[1]);
  bool with_scale = turned >= options.min_total_turn_rad;
  for (int iteration = 0; iteration < 10; ++iteration) {
    normal.setZero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    used = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector2d j = with_scale ? rows[i].j : Eigen::Vector2d(rows[i].j[0], 0.0);
      const double e = std::abs(rows[i].r_yaw - j.dot(theta)) / scale;
      const double w = (e <= options.huber_k ? 1.0 : options.huber_k / e) / (scale * scale);
      normal += w * j * j.transpose();
      rhs += w * j * rows[i].r_yaw;
      ++used;
    }
    // Turns only where the car drives far (d and dpsi nearly collinear): s is not estimated.
    if (with_scale && normal(0, 1) * normal(0, 1) > 0.99 * normal(0, 0) * normal(1, 1)) {
      with_scale = false;
      theta.setZero();
      continue;
    }
    if (!with_scale) normal(1, 1) = 1.0;  // s held at 0.
    if (used < options.min_pairs || !(normal.determinant() > 0.0)) {
      out.pairs_used = used;
      return out;
    }
    theta = normal.ldlt().solve(rhs);
    std::vector<double> residuals;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (keep[i]) residuals.push_back(std::abs(rows[i].r_yaw - rows[i].j.dot(theta)));
    }
    scale = std::max(1e-5, 1.4826 * Median(residuals));
    for (size_t i = 0; i < rows.size(); ++i) {
      keep[i] = std::abs(rows[i].r_yaw - rows[i].j.dot(theta)) <= options.outlier_k * scale;
    }
  }
  const Eigen::Matrix2d covariance = normal.inverse();
  out.yaw_rate_per_speed_rad_per_m = theta[0];
  out.yaw_rate_scale_error = theta[1];
  out.sigma_k_rad_per_m = std::sqrt(std::max(0.0, covariance(0, 0)));
  out.sigma_scale = with_scale ? std::sqrt(std::max(0.0, covariance(1, 1))) : 0.0;
  out.scale_estimated = with_scale;
  out.yaw_scale_rad = scale;
  out.pairs_used = used;
  out.estimated = used >= options.min_pairs;
  return out;
}

double EstimateSideVelocityRatio(const std::vector<OdometrySample>& odometry, const SideVelocityOptions& options,
                                 int* samples_used) {
  std::vector<double> ratios;
  for (const OdometrySample& o : odometry) {
    if (o.status.has_value() && *o.status != OdometryStatus::kOk) continue;
    if (o.vx_mps < options.min_speed_mps || std::abs(o.yaw_rate_radps) > options.max_yaw_rate_radps) continue;
    ratios.push_back(o.vy_mps / o.vx_mps);
  }
  if (samples_used != nullptr) *samples_used = static_cast<int>(ratios.size());
  if (static_cast<int>(ratios.size()) < options.min_samples) return 0.0;
  return Median(ratios);
}

Eigen::Vector3d CorrectTwist(const Eigen::Vector3d& omega_vx_vy, const OdometryDriftEstimate& drift) {
  return {(omega_vx_vy[0] - drift.yaw_rate_per_speed_rad_per_m * omega_vx_vy[1]) / (1.0 + drift.yaw_rate_scale_error),
          omega_vx_vy[1],
          omega_vx_vy[2] - drift.side_velocity_per_speed_rad * omega_vx_vy[1]};
}

}  // namespace rl::radar
