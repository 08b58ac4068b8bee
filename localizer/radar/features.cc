#include "localizer/radar/features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "common/statistics.h"
#include "localizer/radar/features_cell_grid.h"

namespace rl::radar {

namespace {

struct ClusterStats {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // Sample covariance of the points.
  double expected_sigma_m = 0.0;                          // Mean expected scatter.
};

ClusterStats Stats(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& sigma_m,
                   const std::vector<int>& members) {
  ClusterStats s;
  for (int i : members) {
    s.mean += positions[i];
    s.expected_sigma_m += sigma_m[i];
  }
  s.mean /= members.size();
  s.expected_sigma_m /= members.size();
  for (int i : members) {
    const Eigen::Vector2d d = positions[i] - s.mean;
    s.covariance += d * d.transpose();
  }
  s.covariance /= std::max<size_t>(1, members.size() - 1);
  return s;
}

// The points of an xi cluster that belong to the object: without the rising tail of the
// reachability plot and without points far from the trimmed mean.
std::vector<int> TrimmedMembers(const OpticsResult& optics, const XiCluster& c,
                                const std::vector<Eigen::Vector2d>& positions,
                                const std::vector<double>& sigma_m, const PointFeatureOptions& options) {
  std::vector<double> reach;
  for (int k = c.start + 1; k <= c.end; ++k) reach.push_back(optics.reachability_m[optics.ordering[k]]);
  const double bound = options.reachability_trim_factor * Median(reach);
  std::vector<int> members;
  for (int k = c.start; k <= c.end; ++k) {
    const int i = optics.ordering[k];
    // The first point is reached from outside the cluster: its reachability says nothing.
    if (k == c.start || optics.reachability_m[i] <= bound) members.push_back(i);
  }
  if (members.size() < 2) return members;
  const ClusterStats s = Stats(positions, sigma_m, members);
  const double radius = 3.0 * s.expected_sigma_m + options.max_object_radius_m;
  std::vector<int> kept;
  for (int i : members) {
    if ((positions[i] - s.mean).norm() <= radius) kept.push_back(i);
  }
  return kept;
}

// Pole-like: small extent against the expected scatter, not elongated (eigenvalues of the
// covariance). Returns kAccepted or the failed test.
ClusterCandidate::Outcome PoleShape(const ClusterStats& s, const PointFeatureOptions& options) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(s.covariance);
  const double major_std = std::sqrt(std::max(eig.eigenvalues()(1), 0.0));
  const double minor_std = std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
  const double allowed = options.max_extent_k_sigma *
                         std::sqrt(s.expected_sigma_m * s.expected_sigma_m +
                                   0.25 * options.max_object_radius_m * options.max_object_radius_m);
  if (major_std > allowed) return ClusterCandidate::Outcome::kTooLarge;
  // Elongation against the larger of the minor axis and the expected scatter: a few points
  // of a compact target may line up by chance.
  if (major_std > options.max_elongation * std::max(minor_std, 0.5 * s.expected_sigma_m)) {
    return ClusterCandidate::Outcome::kElongated;
  }
  return ClusterCandidate::Outcome::kAccepted;
}

// Points within (inner_m, outer_m] of center that are not flagged in `exclude` (isolation test).
int CountInRing(const FeatureCellGrid& grid, const std::vector<Eigen::Vector2d>& points,
                const Eigen::Vector2d& center, double inner_m, double outer_m,
                const std::vector<char>& exclude) {
  const FeatureCellGrid::Cell lo = grid.CellOf(center - Eigen::Vector2d(outer_m, outer_m));
  const FeatureCellGrid::Cell hi = grid.CellOf(center + Eigen::Vector2d(outer_m, outer_m));
  const std::vector<int>& order = grid.order();
  int count = 0;
  for (int64_t y = lo.y; y <= hi.y; ++y) {
    const auto [begin, end] = grid.RowRange(lo.x, hi.x, y);
    for (int k = begin; k < end; ++k) {
      const int i = order[k];
      if (exclude[i]) continue;
      const double d = (points[i] - center).norm();
      if (d > inner_m && d <= outer_m) ++count;
    }
  }
  return count;
}

int DistinctScans(const std::vector<int>& members, const std::vector<int>& scan_id) {
  std::vector<int> scans;
  scans.reserve(members.size());
  for (int i : members) scans.push_back(scan_id[i]);
  std::sort(scans.begin(), scans.end());
  return static_cast<int>(std::unique(scans.begin(), scans.end()) - scans.begin());
}

// The members' mean RCS over the points that carry one; NaN when none does.
double MeanRcs(const std::vector<int>& members, const std::vector<double>& rcs_dbsm) {
  double sum = 0.0;
  int n = 0;
  for (int i : members) {
    if (std::isnan(rcs_dbsm[i])) continue;
    sum += rcs_dbsm[i];
    ++n;
  }
  return n == 0 ? std::numeric_limits<double>::quiet_NaN() : sum / n;
}

// The median of the known RCS values; NaN when there are none.
double MedianRcs(const std::vector<double>& rcs_dbsm) {
  std::vector<double> known;
  known.reserve(rcs_dbsm.size());
  for (double v : rcs_dbsm) {
    if (!std::isnan(v)) known.push_back(v);
  }
  if (known.empty()) return std::numeric_limits<double>::quiet_NaN();
  return Median(std::move(known));
}

// Step 2, occlusion test: the lines of sight of the detections that lie beyond the cluster,
// counted where they pass through the object (within occlusion_radius_m of its mean) and beside
// it (the two flank bands). Returns true when the flanks predict enough rays through the object
// and too few are there: the cluster is the near face of an opaque extended object.
bool OccludesLikeExtendedObject(const Eigen::Vector2d& center, const std::vector<Eigen::Vector2d>& positions,
                                const std::vector<Eigen::Vector2d>& viewpoints, const PointFeatureOptions& options) {
  int through = 0, beside = 0;
  for (size_t j = 0; j < positions.size(); ++j) {
    const Eigen::Vector2d ray = positions[j] - viewpoints[j];
    const double length_m = ray.norm();
    if (length_m <= 0.0) continue;
    const Eigen::Vector2d u = ray / length_m;
    const Eigen::Vector2d to_center = center - viewpoints[j];
    const double along_m = to_center.dot(u);  // Closest approach along the line of sight.
    if (along_m <= 0.0) continue;
    const double beyond_m = length_m - along_m;
    if (beyond_m < options.occlusion_min_depth_m || beyond_m > options.occlusion_max_depth_m) continue;
    const double lateral_m = std::abs(u.x() * to_center.y() - u.y() * to_center.x());
    if (lateral_m < options.occlusion_radius_m) {
      ++through;
    } else if (lateral_m > options.occlusion_flank_inner_m && lateral_m < options.occlusion_flank_outer_m) {
      ++beside;
    }
  }
  // Rays expected through the object at the flanks' density: band width 2 r against 2 (outer - inner).
  const double expected = beside * options.occlusion_radius_m /
                          (options.occlusion_flank_outer_m - options.occlusion_flank_inner_m);
  return expected >= options.occlusion_min_expected && through <= options.occlusion_max_ratio * expected;
}

RadarFeature MakePointFeature(const ClusterStats& s, std::vector<int> members,
                              const PointFeatureOptions& options) {
  RadarFeature f;
  f.kind = ObservationKind::kPoint;
  f.position_in_vehicle = s.mean;
  // Covariance of the mean: the sample covariance over n, its eigenvalues floored at the
  // expected per-point scatter over n, plus a floor for what averaging cannot remove.
  const double n = static_cast<double>(members.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(s.covariance);
  Eigen::Vector2d ev = eig.eigenvalues();
  for (int k = 0; k < 2; ++k) ev(k) = std::max(ev(k), s.expected_sigma_m * s.expected_sigma_m) / n;
  f.position_covariance = eig.eigenvectors() * ev.asDiagonal() * eig.eigenvectors().transpose() +
                          options.min_sigma_m * options.min_sigma_m * Eigen::Matrix2d::Identity();
  f.sigma_m = std::sqrt(ev.maxCoeff() + options.min_sigma_m * options.min_sigma_m);
  f.point_indices = std::move(members);
  f.compatible_classes = CompatibleClasses(ObservationKind::kPoint);
  return f;
}

RadarFeature MakeLineFeature(const LineSegmentFit& fit) {
  RadarFeature f;
  f.kind = ObservationKind::kLine;
  f.segment_in_vehicle = fit.segment;
  f.line_phi_rad = fit.phi_rad;
  f.line_rho_m = fit.rho_m;
  f.line_covariance = fit.covariance;
  // Perpendicular displacement at the midpoint m: d = d_rho - (dn/dphi . m) d_phi.
  const Eigen::Vector2d mid = 0.5 * (fit.segment.a + fit.segment.b);
  const Eigen::Vector2d dn_dphi(-std::sin(fit.phi_rad), std::cos(fit.phi_rad));
  const Eigen::Vector2d j(-dn_dphi.dot(mid), 1.0);
  f.sigma_m = std::sqrt(std::max(0.0, j.dot(fit.covariance * j)));
  f.point_indices = fit.point_indices;
  f.compatible_classes = CompatibleClasses(ObservationKind::kLine);
  return f;
}

}  // namespace

const char* OutcomeName(ClusterCandidate::Outcome outcome) {
  switch (outcome) {
    case ClusterCandidate::Outcome::kAccepted: return "accepted";
    case ClusterCandidate::Outcome::kTooFewPoints: return "too_few_points";
    case ClusterCandidate::Outcome::kTooLarge: return "too_large";
    case ClusterCandidate::Outcome::kElongated: return "elongated";
    case ClusterCandidate::Outcome::kWeak: return "weak";
    case ClusterCandidate::Outcome::kStrong: return "strong";
    case ClusterCandidate::Outcome::kTooFar: return "too_far";
    case ClusterCandidate::Outcome::kNotIsolated: return "not_isolated";
    case ClusterCandidate::Outcome::kFewScans: return "few_scans";
    case ClusterCandidate::Outcome::kOccludes: return "occludes";
  }
  return "unknown";
}

const std::vector<LandmarkClass>& CompatibleClasses(ObservationKind kind) {
  static const std::vector<LandmarkClass> kPoint = {LandmarkClass::kPole, LandmarkClass::kTree,
                                                    LandmarkClass::kCorner};
  static const std::vector<LandmarkClass> kLine = {LandmarkClass::kWall, LandmarkClass::kFence,
                                                   LandmarkClass::kCurb, LandmarkClass::kGuardrail};
  return kind == ObservationKind::kPoint ? kPoint : kLine;
}

Status PointFeatureOptions::Validate() const {
  if (max_object_radius_m < 0.0) return InvalidArgumentError("max_object_radius_m must be >= 0");
  if (!(max_extent_k_sigma > 0.0)) return InvalidArgumentError("max_extent_k_sigma must be > 0");
  if (!(max_elongation >= 1.0)) return InvalidArgumentError("max_elongation must be >= 1");
  if (!(reachability_trim_factor >= 1.0)) {
    return InvalidArgumentError("reachability_trim_factor must be >= 1");
  }
  if (min_points < 2) return InvalidArgumentError("point feature min_points must be >= 2");
  if (min_scans < 1) return InvalidArgumentError("point feature min_scans must be >= 1");
  if (std::isnan(min_rcs_db) || std::isnan(max_rcs_db) || !(min_rcs_db < max_rcs_db)) {
    return InvalidArgumentError("point feature min_rcs_db must be below max_rcs_db");
  }
  if (!(max_range_m > 0.0)) return InvalidArgumentError("point feature max_range_m must be > 0");
  if (isolation_radius_m < 0.0 || max_isolation_share < 0.0) {
    return InvalidArgumentError("point feature isolation_radius_m and max_isolation_share must be >= 0");
  }
  if (min_sigma_m < 0.0) return InvalidArgumentError("point feature min_sigma_m must be >= 0");
  if (!(occlusion_radius_m > 0.0 && occlusion_flank_inner_m >= occlusion_radius_m &&
        occlusion_flank_outer_m > occlusion_flank_inner_m)) {
    return InvalidArgumentError(
        "point feature occlusion bands need 0 < occlusion_radius_m <= occlusion_flank_inner_m < occlusion_flank_outer_m");
  }
  if (!(occlusion_min_depth_m >= 0.0 && occlusion_max_depth_m > occlusion_min_depth_m)) {
    return InvalidArgumentError("point feature occlusion depths need 0 <= occlusion_min_depth_m < occlusion_max_depth_m");
  }
  if (!(occlusion_min_expected > 0.0) || !(occlusion_max_ratio >= 0.0 && occlusion_max_ratio < 1.0)) {
    return InvalidArgumentError("point feature occlusion_min_expected must be > 0, occlusion_max_ratio in [0, 1)");
  }
  return Status::Ok();
}

Status FeatureOptions::Validate() const {
  RL_RETURN_IF_ERROR(optics.Validate());
  RL_RETURN_IF_ERROR(xi.Validate());
  RL_RETURN_IF_ERROR(points.Validate());
  RL_RETURN_IF_ERROR(lines.Validate());
  RL_RETURN_IF_ERROR(corners.Validate());
  if (!(line_inlier_k_sigma > 0.0)) return InvalidArgumentError("line_inlier_k_sigma must be > 0");
  if (!(min_line_threshold_m > 0.0)) return InvalidArgumentError("min_line_threshold_m must be > 0");
  if (!(max_line_range_m > 0.0)) return InvalidArgumentError("max_line_range_m must be > 0");
  if (std::isnan(min_line_rcs_db) || std::isnan(max_line_rcs_db) || !(min_line_rcs_db < max_line_rcs_db)) {
    return InvalidArgumentError("min_line_rcs_db must be below max_line_rcs_db");
  }
  return Status::Ok();
}

FeatureExtraction ExtractFeatures(const std::vector<Eigen::Vector2d>& positions,
                                  const std::vector<double>& position_sigma_m,
                                  const FeatureOptions& options, const PointAttributes* attributes) {
  RL_CHECK(options.Validate().ok());
  RL_CHECK(positions.size() == position_sigma_m.size());
  const PointAttributes none;
  const PointAttributes& attr = attributes != nullptr ? *attributes : none;
  RL_CHECK(attr.rcs_dbsm.empty() || attr.rcs_dbsm.size() == positions.size());
  RL_CHECK(attr.scan_id.empty() || attr.scan_id.size() == positions.size());
  RL_CHECK(attr.sensor_id.empty() || attr.sensor_id.size() == positions.size());
  RL_CHECK(attr.viewpoint.empty() || attr.viewpoint.size() == positions.size());
  FeatureExtraction out;
  out.num_input_points = static_cast<int>(positions.size());
  if (positions.empty()) return out;

  // Step 2: OPTICS and the xi cluster hierarchy.
  const OpticsResult optics = ComputeOptics(positions, options.optics);
  const XiClustering xi = ExtractXiClusters(optics, options.xi);
  out.num_xi_clusters = static_cast<int>(xi.hierarchy.size());

  // The largest pole-like cluster wins: clusters by size, largest first; a cluster is taken when
  // it is pole-like and none of its points is in a feature already (xi clusters nest, so a
  // rejected parent, e.g. a pole with the wall behind it, leaves its children to be examined).
  std::vector<XiCluster> by_size = xi.hierarchy;
  std::stable_sort(by_size.begin(), by_size.end(), [](const XiCluster& a, const XiCluster& b) {
    return a.end - a.start > b.end - b.start;
  });
  std::vector<char> used(positions.size(), 0);
  std::vector<char> in_cluster(positions.size(), 0);
  const FeatureCellGrid grid(positions, nullptr, 1.0);
  const std::vector<double>* rcs = attr.rcs_dbsm.empty() ? nullptr : &attr.rcs_dbsm;
  const double rcs_median_dbsm = rcs != nullptr ? MedianRcs(*rcs) : std::numeric_limits<double>::quiet_NaN();
  using Outcome = ClusterCandidate::Outcome;
  std::vector<RadarFeature> not_isolated;  // Pole-like but not isolated: corner candidates.
  for (const XiCluster& c : by_size) {
    bool free = true;
    for (int k = c.start; k <= c.end && free; ++k) free = !used[optics.ordering[k]];
    if (!free) continue;
    std::vector<int> members = TrimmedMembers(optics, c, positions, position_sigma_m, options.points);
    Outcome outcome = Outcome::kAccepted;
    ClusterStats stats;
    if (static_cast<int>(members.size()) < options.points.min_points) {
      outcome = Outcome::kTooFewPoints;
    } else {
      stats = Stats(positions, position_sigma_m, members);
      outcome = PoleShape(stats, options.points);
    }
    if (outcome == Outcome::kAccepted && !attr.scan_id.empty() &&
        DistinctScans(members, attr.scan_id) < options.points.min_scans) {
      outcome = Outcome::kFewScans;
    }
    if (outcome == Outcome::kAccepted && stats.mean.norm() > options.points.max_range_m) {
      outcome = Outcome::kTooFar;
    }
    if (outcome == Outcome::kAccepted && !std::isnan(rcs_median_dbsm)) {
      // Relative RCS (no test where the cluster's points carry none).
      const double relative_db = MeanRcs(members, *rcs) - rcs_median_dbsm;
      if (relative_db < options.points.min_rcs_db) outcome = Outcome::kWeak;
      if (relative_db > options.points.max_rcs_db) outcome = Outcome::kStrong;
    }
    if (outcome == Outcome::kAccepted) {
      // Isolation: few other points in a ring around the cluster.
      for (int i : members) in_cluster[i] = 1;
      const double cluster_radius = 3.0 * stats.expected_sigma_m + options.points.max_object_radius_m;
      const int around = CountInRing(grid, positions, stats.mean, cluster_radius,
                                     cluster_radius + options.points.isolation_radius_m, in_cluster);
      for (int i : members) in_cluster[i] = 0;
      if (around > std::max(2.0, options.points.max_isolation_share * members.size())) {
        outcome = Outcome::kNotIsolated;
      }
    }
    if (outcome == Outcome::kAccepted && options.points.occlusion_test && !attr.viewpoint.empty() &&
        OccludesLikeExtendedObject(stats.mean, positions, attr.viewpoint, options.points)) {
      outcome = Outcome::kOccludes;
    }
    if (options.keep_candidates && !members.empty()) out.candidates.push_back({outcome, members});
    if (outcome == Outcome::kNotIsolated && options.corners.enabled && options.corners.from_clusters) {
      not_isolated.push_back(MakePointFeature(stats, members, options.points));
    }
    if (outcome != Outcome::kAccepted) continue;
    // The whole cluster interval is claimed (its nested children are the same object); only the
    // trimmed members make the feature and leave the point set.
    for (int i : members) used[i] = 1;
    for (int k = c.start; k <= c.end; ++k) used[optics.ordering[k]] |= 2;
    out.num_points_in_point_features += static_cast<int>(members.size());
    out.features.push_back(MakePointFeature(stats, std::move(members), options.points));
    ++out.num_point_features;
  }

  // Step 3: MSAC lines on the points not in a point feature.
  std::vector<int> rest;
  std::vector<double> rest_sigma;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (used[i] & 1) continue;
    rest.push_back(static_cast<int>(i));
    rest_sigma.push_back(position_sigma_m[i]);
  }
  LineMsacOptions line_options = options.lines;
  if (options.derive_line_threshold && !rest_sigma.empty()) {
    line_options.inlier_threshold_m =
        std::max(options.min_line_threshold_m, options.line_inlier_k_sigma * Median(rest_sigma));
  }
  out.line_threshold_m = line_options.inlier_threshold_m;
  if (static_cast<int>(rest.size()) >= line_options.min_points) {
    const LineMsacResult lines = ExtractLines(positions, rest, line_options);
    for (const LineSegmentFit& fit : lines.lines) {
      if (fit.segment.DistanceTo(Eigen::Vector2d::Zero()) > options.max_line_range_m) continue;
      if (!std::isnan(rcs_median_dbsm)) {
        const double relative_db = MeanRcs(fit.point_indices, *rcs) - rcs_median_dbsm;
        if (relative_db < options.min_line_rcs_db || relative_db > options.max_line_rcs_db) continue;
      }
      out.num_points_in_line_features += static_cast<int>(fit.point_indices.size());
      out.features.push_back(MakeLineFeature(fit));
      ++out.num_line_features;
    }
  }

  // Corners where two line features meet (an addition to the paper's steps, features_corners.h).
  // The most compact of overlapping candidates first (the xi hierarchy nests them).
  std::stable_sort(not_isolated.begin(), not_isolated.end(),
                   [](const RadarFeature& a, const RadarFeature& b) { return a.sigma_m < b.sigma_m; });
  out.num_corner_features = AppendCornerFeatures(positions, not_isolated, options.corners,
                                                 options.points.max_range_m, options.points.min_sigma_m,
                                                 &out.features);
  out.num_point_features += out.num_corner_features;
  return out;
}

FeatureExtraction ExtractFeatures(const AggregatedWindow& window, const FeatureOptions& options) {
  std::vector<int> index_in_points;
  const std::vector<Eigen::Vector2d> positions = window.StaticPositions(&index_in_points);
  std::vector<double> sigma;
  PointAttributes attr;
  sigma.reserve(positions.size());
  attr.rcs_dbsm.reserve(positions.size());
  attr.scan_id.reserve(positions.size());
  attr.sensor_id.reserve(positions.size());
  attr.viewpoint.reserve(positions.size());
  // A scan is one (sensor, scan time) pair.
  std::vector<std::pair<int32_t, double>> scans;
  for (int i : index_in_points) {
    const AggregatedPoint& p = window.points[i];
    sigma.push_back(p.position_sigma_m);
    attr.rcs_dbsm.push_back(p.rcs_dbsm);
    attr.sensor_id.push_back(p.sensor.value());
    attr.viewpoint.push_back(p.sensor_in_vehicle);
    const std::pair<int32_t, double> key(p.sensor.value(), p.t.seconds);
    auto it = std::find(scans.begin(), scans.end(), key);
    if (it == scans.end()) it = scans.insert(scans.end(), key);
    attr.scan_id.push_back(static_cast<int>(it - scans.begin()));
  }
  FeatureExtraction out = ExtractFeatures(positions, sigma, options, &attr);
  for (RadarFeature& f : out.features) {
    for (int& i : f.point_indices) i = index_in_points[i];
  }
  for (ClusterCandidate& c : out.candidates) {
    for (int& i : c.members) i = index_in_points[i];
  }
  return out;
}

FeatureRecord ToFeatureRecord(const RadarFeature& feature, Timestamp t) {
  FeatureRecord r;
  r.t = t;
  r.kind = feature.kind;
  if (feature.kind == ObservationKind::kPoint) {
    r.p0_in_vehicle = feature.position_in_vehicle;
    r.p1_in_vehicle = feature.position_in_vehicle;
  } else {
    r.p0_in_vehicle = feature.segment_in_vehicle.a;
    r.p1_in_vehicle = feature.segment_in_vehicle.b;
  }
  r.sigma_m = feature.sigma_m;
  r.n_points = feature.num_points();
  return r;
}

}  // namespace rl::radar
