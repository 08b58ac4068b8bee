#include "localizer/radar/features_corners.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "common/segment.h"

#include "localizer/radar/features.h"

namespace rl::radar {

namespace {

// The intersection x of the lines n_a . x = rho_a and n_b . x = rho_b with its covariance from
// the (phi, rho) covariances of the two lines (independent): row i of N dx = d rho_i -
// (dn_i/dphi . x) d phi_i.
bool IntersectLines(const RadarFeature& a, const RadarFeature& b, Eigen::Vector2d* x, Eigen::Matrix2d* covariance) {
  Eigen::Matrix2d normals;
  normals << std::cos(a.line_phi_rad), std::sin(a.line_phi_rad), std::cos(b.line_phi_rad), std::sin(b.line_phi_rad);
  const double det = normals.determinant();
  if (std::abs(det) < 1e-6) return false;
  const Eigen::Matrix2d inverse = normals.inverse();
  *x = inverse * Eigen::Vector2d(a.line_rho_m, b.line_rho_m);
  Eigen::Vector2d row_variance;
  int row = 0;
  for (const RadarFeature* f : {&a, &b}) {
    const Eigen::Vector2d dn_dphi(-std::sin(f->line_phi_rad), std::cos(f->line_phi_rad));
    const Eigen::Vector2d j(-dn_dphi.dot(*x), 1.0);  // d(row residual) / d(phi, rho).
    row_variance(row++) = std::max(0.0, j.dot(f->line_covariance * j));
  }
  *covariance = inverse * row_variance.asDiagonal() * inverse.transpose();
  return true;
}

double DistanceToNearerEnd(const RadarFeature& line, const Eigen::Vector2d& x) {
  return std::min((line.segment_in_vehicle.a - x).norm(), (line.segment_in_vehicle.b - x).norm());
}

// Points of `positions` in the band of the line beyond its end nearer to x (method 2).
int PointsBeyondEnd(const RadarFeature& line, const Eigen::Vector2d& x, const std::vector<Eigen::Vector2d>& positions,
                    const CornerFeatureOptions& options) {
  const Segment2& s = line.segment_in_vehicle;
  const bool at_b = (s.b - x).norm() < (s.a - x).norm();
  const Eigen::Vector2d end = at_b ? s.b : s.a;
  const Eigen::Vector2d outward = at_b ? s.Direction() : Eigen::Vector2d(-s.Direction());
  const Eigen::Vector2d normal(-outward.y(), outward.x());
  const double from = options.max_end_gap_m, to = options.max_end_gap_m + options.continuation_length_m;
  int count = 0;
  for (const Eigen::Vector2d& p : positions) {
    const Eigen::Vector2d d = p - end;
    const double along = outward.dot(d);
    if (along > from && along <= to && std::abs(normal.dot(d)) <= options.max_line_offset_m) ++count;
  }
  return count;
}

// Points of the cluster against the line's density times the cluster's extent along the line.
double DensityRatio(const RadarFeature& line, const RadarFeature& cluster, const std::vector<Eigen::Vector2d>& positions) {
  const double length_m = line.segment_in_vehicle.Length();
  if (cluster.point_indices.size() < 2 || length_m <= 0.0) return 0.0;
  const double per_m = static_cast<double>(line.num_points()) / length_m;
  const Eigen::Vector2d dir = line.segment_in_vehicle.Direction();
  double mean = 0.0, mean2 = 0.0;
  for (int i : cluster.point_indices) {
    const double t = dir.dot(positions[i]);
    mean += t;
    mean2 += t * t;
  }
  const double n = static_cast<double>(cluster.point_indices.size());
  mean /= n;
  const double std_along = std::sqrt(std::max(0.0, mean2 / n - mean * mean));
  const double expected = per_m * std::sqrt(12.0) * std_along;
  return expected > 0.0 ? n / expected : std::numeric_limits<double>::infinity();
}

}  // namespace

Status CornerFeatureOptions::Validate() const {
  if (!(min_angle_rad >= 0.0 && min_angle_rad <= max_angle_rad && max_angle_rad <= M_PI)) {
    return InvalidArgumentError("corner angles must satisfy 0 <= min_angle_rad <= max_angle_rad <= pi");
  }
  if (!(max_end_gap_m >= 0.0)) return InvalidArgumentError("corner max_end_gap_m must be >= 0");
  if (!(min_separation_m >= 0.0)) return InvalidArgumentError("corner min_separation_m must be >= 0");
  if (!(points_radius_m >= 0.0)) return InvalidArgumentError("corner points_radius_m must be >= 0");
  if (!(max_line_offset_m >= 0.0)) return InvalidArgumentError("corner max_line_offset_m must be >= 0");
  if (!(continuation_length_m >= 0.0) || !(max_continuation_share >= 0.0)) {
    return InvalidArgumentError("corner continuation_length_m and max_continuation_share must be >= 0");
  }
  if (!(min_density_ratio >= 0.0)) return InvalidArgumentError("corner min_density_ratio must be >= 0");
  return Status::Ok();
}

int AppendCornerFeatures(const std::vector<Eigen::Vector2d>& positions,
                         const std::vector<RadarFeature>& not_isolated, const CornerFeatureOptions& options,
                         double max_range_m, double min_sigma_m, std::vector<RadarFeature>* features) {
  if (!options.enabled) return 0;
  std::vector<int> lines;
  std::vector<Eigen::Vector2d> taken;  // Point features so far (clusters and corners).
  for (size_t i = 0; i < features->size(); ++i) {
    const RadarFeature& f = (*features)[i];
    if (f.kind == ObservationKind::kLine) lines.push_back(static_cast<int>(i));
    if (f.kind == ObservationKind::kPoint) taken.push_back(f.position_in_vehicle);
  }
  auto near_taken = [&](const Eigen::Vector2d& x) {
    return std::any_of(taken.begin(), taken.end(),
                       [&](const Eigen::Vector2d& p) { return (p - x).norm() < options.min_separation_m; });
  };
  std::vector<RadarFeature> corners;
  // Method 1: intersections of two lines.
  for (size_t ia = 0; ia < lines.size(); ++ia) {
    for (size_t ib = ia + 1; ib < lines.size(); ++ib) {
      const RadarFeature& a = (*features)[lines[ia]];
      const RadarFeature& b = (*features)[lines[ib]];
      // Angle between the undirected lines, in [0, pi/2], against the band folded likewise.
      double angle = std::abs(std::remainder(a.line_phi_rad - b.line_phi_rad, M_PI));
      angle = std::min(angle, M_PI - angle);
      const double band_low = std::min(options.min_angle_rad, M_PI - options.max_angle_rad);
      if (angle < band_low) continue;
      Eigen::Vector2d x;
      Eigen::Matrix2d covariance;
      if (!IntersectLines(a, b, &x, &covariance)) continue;
      if (DistanceToNearerEnd(a, x) > options.max_end_gap_m || DistanceToNearerEnd(b, x) > options.max_end_gap_m) {
        continue;
      }
      if (x.norm() > max_range_m) continue;
      if (near_taken(x)) continue;
      RadarFeature corner;
      corner.kind = ObservationKind::kPoint;
      corner.position_in_vehicle = x;
      corner.position_covariance = covariance + min_sigma_m * min_sigma_m * Eigen::Matrix2d::Identity();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(corner.position_covariance);
      corner.sigma_m = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
      for (const RadarFeature* f : {&a, &b}) {
        for (int i : f->point_indices) {
          if ((positions[i] - x).norm() <= options.points_radius_m) corner.point_indices.push_back(i);
        }
      }
      corner.compatible_classes = {LandmarkClass::kCorner};
      taken.push_back(x);
      corners.push_back(std::move(corner));
    }
  }
  // Method 2: compact clusters at a line end.
  if (options.from_clusters) {
    for (const RadarFeature& c : not_isolated) {
      const Eigen::Vector2d& x = c.position_in_vehicle;
      if (x.norm() > max_range_m || near_taken(x)) continue;
      const bool at_line_end = std::any_of(lines.begin(), lines.end(), [&](int i) {
        const RadarFeature& line = (*features)[i];
        return DistanceToNearerEnd(line, x) <= options.max_end_gap_m &&
               std::abs(line.segment_in_vehicle.SignedLineDistance(x)) <= options.max_line_offset_m &&
               PointsBeyondEnd(line, x, positions, options) <=
                   options.max_continuation_share * static_cast<double>(c.num_points()) &&
               DensityRatio(line, c, positions) >= options.min_density_ratio;
      });
      if (!at_line_end) continue;
      RadarFeature corner = c;
      corner.compatible_classes = {LandmarkClass::kCorner};
      taken.push_back(x);
      corners.push_back(std::move(corner));
    }
  }
  features->insert(features->end(), corners.begin(), corners.end());
  return static_cast<int>(corners.size());
}

}  // namespace rl::radar
