#include "localizer/radar/line_msac.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "localizer/radar/features_cell_grid.h"

namespace rl::radar {

namespace {

struct Line {
  Eigen::Vector2d normal = Eigen::Vector2d(1.0, 0.0);
  double rho_m = 0.0;
  double Distance(const Eigen::Vector2d& p) const { return normal.dot(p) - rho_m; }
};

// Active points within radius_m of points[center] (center excluded), cell by cell (x cell
// outer, y cell inner) over the 3 x 3 cells of side radius_m around it, each cell in index order.
void Near(const FeatureCellGrid& grid, const std::vector<Eigen::Vector2d>& points, int center,
          double radius_m, const std::vector<char>& active, std::vector<int>* out) {
  out->clear();
  const Eigen::Vector2d& c = points[center];
  const FeatureCellGrid::Cell cell = grid.CellOf(c);
  const std::vector<int>& order = grid.order();
  const double radius2 = radius_m * radius_m;
  // One range per row (cells x - 1 .. x + 1), cut into its three cells.
  int cell_begin[3][4];  // [row][column]: the positions where the cells x - 1, x, x + 1 start, and the end.
  for (int r = 0; r < 3; ++r) {
    const auto [begin, end] = grid.RowRange(cell.x - 1, cell.x + 1, cell.y + r - 1);
    int k = begin;
    for (int col = 0; col < 3; ++col) {
      cell_begin[r][col] = k;
      while (k < end && grid.CellAt(k).x == cell.x + col - 1) ++k;
    }
    cell_begin[r][3] = k;
  }
  for (int col = 0; col < 3; ++col) {
    for (int r = 0; r < 3; ++r) {
      for (int k = cell_begin[r][col]; k < cell_begin[r][col + 1]; ++k) {
        const int j = order[k];
        if (j != center && active[j] && (points[j] - c).squaredNorm() <= radius2) out->push_back(j);
      }
    }
  }
}

// MSAC cost (Torr & Zisserman 2000, Eq. 7: the truncated quadratic) over points given as
// separate coordinate arrays. Four partial sums: one running sum would make every point wait for
// the previous addition (the loop ran at the latency of an add, not at its throughput).
double MsacCost(const Line& line, const std::vector<double>& xs, const std::vector<double>& ys,
                double threshold2) {
  const double nx = line.normal.x(), ny = line.normal.y(), rho = line.rho_m;
  double cost[4] = {0.0, 0.0, 0.0, 0.0};
  const size_t n = xs.size();
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    for (size_t lane = 0; lane < 4; ++lane) {
      const double d = nx * xs[i + lane] + ny * ys[i + lane] - rho;
      cost[lane] += std::min(d * d, threshold2);
    }
  }
  for (; i < n; ++i) {
    const double d = nx * xs[i] + ny * ys[i] - rho;
    cost[0] += std::min(d * d, threshold2);
  }
  return (cost[0] + cost[1]) + (cost[2] + cost[3]);
}

Line LineThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d dir = (b - a).normalized();
  Line line;
  line.normal = Eigen::Vector2d(-dir.y(), dir.x());
  line.rho_m = line.normal.dot(a);
  return line;
}

std::vector<int> Inliers(const Line& line, const std::vector<Eigen::Vector2d>& points,
                         const std::vector<int>& candidates, double threshold_m) {
  std::vector<int> out;
  for (int i : candidates) {
    if (std::abs(line.Distance(points[i])) < threshold_m) out.push_back(i);
  }
  return out;
}

// Splits the inliers of a line into runs along it without gaps above max_gap_m.
std::vector<std::vector<int>> SplitAtGaps(const LineSegmentFit& fit,
                                          const std::vector<Eigen::Vector2d>& points,
                                          const std::vector<int>& inliers, double max_gap_m) {
  const Eigen::Vector2d dir = fit.segment.Direction();
  std::vector<std::pair<double, int>> along;
  along.reserve(inliers.size());
  for (int i : inliers) along.emplace_back(dir.dot(points[i]), i);
  std::sort(along.begin(), along.end());
  std::vector<std::vector<int>> runs(1);
  for (size_t k = 0; k < along.size(); ++k) {
    if (k > 0 && along[k].first - along[k - 1].first > max_gap_m) runs.emplace_back();
    runs.back().push_back(along[k].second);
  }
  return runs;
}

bool IsLineLike(const LineSegmentFit& fit, const std::vector<Eigen::Vector2d>& points,
                const LineMsacOptions& options) {
  if (static_cast<int>(fit.point_indices.size()) < options.min_points) return false;
  if (fit.segment.Length() < options.min_length_m) return false;
  const Eigen::Vector2d dir = fit.segment.Direction();
  double mean = 0.0;
  for (int i : fit.point_indices) mean += dir.dot(points[i]);
  mean /= fit.point_indices.size();
  double var = 0.0;
  for (int i : fit.point_indices) var += std::pow(dir.dot(points[i]) - mean, 2);
  const double along_std = std::sqrt(var / fit.point_indices.size());
  return fit.rms_residual_m <= options.max_thickness_ratio * along_std;
}

// Points of `candidates` in the side bands of the segment (between T and 2T from the line,
// within its extent), against the segment's own points.
bool StandsOut(const LineSegmentFit& fit, const std::vector<Eigen::Vector2d>& points,
               const std::vector<int>& candidates, const LineMsacOptions& options) {
  const Eigen::Vector2d dir = fit.segment.Direction();
  const Eigen::Vector2d normal(-dir.y(), dir.x());
  const double t0 = dir.dot(fit.segment.a), t1 = dir.dot(fit.segment.b);
  const double lo = std::min(t0, t1), hi = std::max(t0, t1);
  const double offset = normal.dot(fit.segment.a);
  const double threshold = options.inlier_threshold_m;
  int side = 0;
  for (int i : candidates) {
    const double d = std::abs(normal.dot(points[i]) - offset);
    if (d <= threshold || d > 2.0 * threshold) continue;
    const double t = dir.dot(points[i]);
    if (t >= lo && t <= hi) ++side;
  }
  return side <= options.max_side_band_share * fit.point_indices.size();
}

bool ShouldMerge(const LineSegmentFit& a, const LineSegmentFit& b, const LineMsacOptions& options) {
  if (UndirectedAngleDifference(a.segment.UndirectedAngle(), b.segment.UndirectedAngle()) >
      options.merge_angle_rad) {
    return false;
  }
  for (const Eigen::Vector2d& p : {b.segment.a, b.segment.b}) {
    if (std::abs(a.segment.SignedLineDistance(p)) > options.inlier_threshold_m) return false;
  }
  for (const Eigen::Vector2d& p : {a.segment.a, a.segment.b}) {
    if (std::abs(b.segment.SignedLineDistance(p)) > options.inlier_threshold_m) return false;
  }
  // Overlap or a small gap along a's direction.
  const Eigen::Vector2d dir = a.segment.Direction();
  const double a0 = dir.dot(a.segment.a), a1 = dir.dot(a.segment.b);
  const double b0 = std::min(dir.dot(b.segment.a), dir.dot(b.segment.b));
  const double b1 = std::max(dir.dot(b.segment.a), dir.dot(b.segment.b));
  const double gap = std::max(b0 - std::max(a0, a1), std::min(a0, a1) - b1);
  return gap <= options.max_gap_m;
}

}  // namespace

Status LineMsacOptions::Validate() const {
  if (!(inlier_threshold_m > 0.0)) return InvalidArgumentError("line inlier_threshold_m must be > 0");
  if (!(sample_radius_m > 0.0)) return InvalidArgumentError("line sample_radius_m must be > 0");
  if (max_hypotheses < 1) return InvalidArgumentError("line max_hypotheses must be >= 1");
  if (preemptive_subset < 0 || preemptive_keep < 1) {
    return InvalidArgumentError("line preemptive_subset must be >= 0 and preemptive_keep >= 1");
  }
  if (min_points < 2) return InvalidArgumentError("line min_points must be >= 2");
  if (!(max_gap_m > 0.0)) return InvalidArgumentError("line max_gap_m must be > 0");
  if (min_length_m < 0.0) return InvalidArgumentError("line min_length_m must be >= 0");
  if (max_side_band_share < 0.0) return InvalidArgumentError("line max_side_band_share must be >= 0");
  if (max_lines < 0) return InvalidArgumentError("line max_lines must be >= 0");
  return Status::Ok();
}

LineSegmentFit FitLineSegment(const std::vector<Eigen::Vector2d>& points,
                              const std::vector<int>& indices, double min_point_sigma_m) {
  RL_CHECK(indices.size() >= 2);
  const double n = static_cast<double>(indices.size());
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int i : indices) centroid += points[i];
  centroid /= n;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (int i : indices) {
    const Eigen::Vector2d d = points[i] - centroid;
    scatter += d * d.transpose();
  }
  // Total least squares: the direction is the principal eigenvector of the scatter matrix.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  const Eigen::Vector2d dir = eig.eigenvectors().col(1);
  Eigen::Vector2d normal(-dir.y(), dir.x());
  double rho = normal.dot(centroid);
  if (rho < 0.0) {  // Hesse normal form: rho >= 0.
    normal = -normal;
    rho = -rho;
  }

  LineSegmentFit fit;
  fit.point_indices = indices;
  fit.phi_rad = std::atan2(normal.y(), normal.x());
  fit.rho_m = rho;
  double t_min = 0.0, t_max = 0.0, residual2 = 0.0, spread2 = 0.0;
  bool first = true;
  for (int i : indices) {
    const Eigen::Vector2d d = points[i] - centroid;
    const double t = dir.dot(d);
    residual2 += std::pow(normal.dot(d), 2);
    spread2 += t * t;
    if (first || t < t_min) t_min = t;
    if (first || t > t_max) t_max = t;
    first = false;
  }
  fit.segment.a = centroid + t_min * dir;
  fit.segment.b = centroid + t_max * dir;
  fit.rms_residual_m = std::sqrt(residual2 / n);

  // Covariance: with per-point perpendicular variance s2, the normal angle has variance
  // s2 / sum(t^2) and the offset at the centroid s2 / n, independently; rho = n(phi) . c moves
  // with phi by (dn/dphi) . c.
  const double dof = std::max(1.0, n - 2.0);
  const double s2 = std::max(residual2 / dof, min_point_sigma_m * min_point_sigma_m);
  const double var_phi = s2 / std::max(spread2, 1e-12);
  const double var_offset = s2 / n;
  const Eigen::Vector2d dn_dphi(-normal.y(), normal.x());
  Eigen::Matrix2d jac;
  jac << 1.0, 0.0, dn_dphi.dot(centroid), 1.0;
  fit.covariance = jac * Eigen::Vector2d(var_phi, var_offset).asDiagonal() * jac.transpose();
  return fit;
}

LineMsacResult ExtractLines(const std::vector<Eigen::Vector2d>& points,
                            const std::vector<int>& candidate_indices,
                            const LineMsacOptions& options) {
  RL_CHECK(options.Validate().ok());
  std::vector<int> candidates = candidate_indices;
  if (candidates.empty()) {
    candidates.resize(points.size());
    std::iota(candidates.begin(), candidates.end(), 0);
  }
  std::vector<int> remaining = candidates;
  LineMsacResult result;
  std::mt19937 rng(options.seed);
  std::vector<char> active(points.size(), 0);
  for (int i : remaining) active[i] = 1;
  const FeatureCellGrid grid(points, &remaining, options.sample_radius_m);
  const double threshold2 = options.inlier_threshold_m * options.inlier_threshold_m;

  std::vector<double> xs, ys, sub_xs, sub_ys;
  std::vector<int> near;
  std::vector<std::pair<double, int>> ranked;
  std::vector<Line> hypotheses;
  const int max_attempts = 2 * options.max_lines;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    if (static_cast<int>(result.lines.size()) >= options.max_lines) break;
    if (static_cast<int>(remaining.size()) < options.min_points) break;
    xs.resize(remaining.size());
    ys.resize(remaining.size());
    for (size_t k = 0; k < remaining.size(); ++k) {
      xs[k] = points[remaining[k]].x();
      ys[k] = points[remaining[k]].y();
    }

    // Hypotheses: a random point and a random neighbour of it within sample_radius_m.
    hypotheses.clear();
    std::uniform_int_distribution<size_t> pick(0, remaining.size() - 1);
    for (int h = 0; h < options.max_hypotheses; ++h) {
      const int a = remaining[pick(rng)];
      Near(grid, points, a, options.sample_radius_m, active, &near);
      if (near.empty()) continue;
      const int b = near[std::uniform_int_distribution<size_t>(0, near.size() - 1)(rng)];
      if ((points[b] - points[a]).squaredNorm() < 1e-12) continue;
      hypotheses.push_back(LineThrough(points[a], points[b]));
    }
    result.num_hypotheses += static_cast<int>(hypotheses.size());
    if (hypotheses.empty()) break;

    // Preemptive ranking on a random subset, full MSAC cost for the best few.
    const bool preempt = options.preemptive_subset > 0 &&
                         static_cast<int>(remaining.size()) > 2 * options.preemptive_subset &&
                         static_cast<int>(hypotheses.size()) > options.preemptive_keep;
    ranked.clear();
    if (preempt) {
      sub_xs.clear();
      sub_ys.clear();
      for (int k = 0; k < options.preemptive_subset; ++k) {
        const size_t s = pick(rng);
        sub_xs.push_back(xs[s]);
        sub_ys.push_back(ys[s]);
      }
      for (size_t h = 0; h < hypotheses.size(); ++h) {
        ranked.emplace_back(MsacCost(hypotheses[h], sub_xs, sub_ys, threshold2), static_cast<int>(h));
      }
      std::partial_sort(ranked.begin(), ranked.begin() + options.preemptive_keep, ranked.end());
      ranked.resize(options.preemptive_keep);
    } else {
      for (size_t h = 0; h < hypotheses.size(); ++h) ranked.emplace_back(0.0, static_cast<int>(h));
    }
    double best_cost = std::numeric_limits<double>::infinity();
    Line best;
    for (const auto& [unused, h] : ranked) {
      const double cost = MsacCost(hypotheses[h], xs, ys, threshold2);
      if (cost < best_cost) {
        best_cost = cost;
        best = hypotheses[h];
      }
    }

    // Refinement: total least squares on the inliers, then the inliers of the refined line.
    std::vector<int> inliers = Inliers(best, points, remaining, options.inlier_threshold_m);
    for (int round = 0; round < options.refinement_rounds && inliers.size() >= 2; ++round) {
      const LineSegmentFit fit = FitLineSegment(points, inliers, options.min_point_sigma_m);
      Line refined;
      refined.normal = Eigen::Vector2d(std::cos(fit.phi_rad), std::sin(fit.phi_rad));
      refined.rho_m = fit.rho_m;
      std::vector<int> next = Inliers(refined, points, remaining, options.inlier_threshold_m);
      if (next.size() < inliers.size()) break;
      inliers = std::move(next);
    }
    if (static_cast<int>(inliers.size()) < options.min_points) break;

    // Segments: the inliers' extent along the line, split at gaps.
    const LineSegmentFit whole = FitLineSegment(points, inliers, options.min_point_sigma_m);
    for (const std::vector<int>& run : SplitAtGaps(whole, points, inliers, options.max_gap_m)) {
      if (static_cast<int>(run.size()) < options.min_points) continue;
      LineSegmentFit fit = FitLineSegment(points, run, options.min_point_sigma_m);
      if (IsLineLike(fit, points, options) && StandsOut(fit, points, remaining, options)) {
        result.lines.push_back(std::move(fit));
      }
    }
    // All inliers leave the candidate set, accepted or not, so that the next round looks elsewhere.
    for (int i : inliers) active[i] = 0;
    remaining.erase(std::remove_if(remaining.begin(), remaining.end(), [&](int i) { return !active[i]; }),
                    remaining.end());
  }

  // Optional merging of overlapping collinear segments (refit on the union of their points).
  if (options.merge_collinear) {
    bool merged = true;
    while (merged) {
      merged = false;
      for (size_t i = 0; i < result.lines.size() && !merged; ++i) {
        for (size_t j = i + 1; j < result.lines.size() && !merged; ++j) {
          if (!ShouldMerge(result.lines[i], result.lines[j], options)) continue;
          std::vector<int> both = result.lines[i].point_indices;
          both.insert(both.end(), result.lines[j].point_indices.begin(),
                      result.lines[j].point_indices.end());
          result.lines[i] = FitLineSegment(points, both, options.min_point_sigma_m);
          result.lines.erase(result.lines.begin() + j);
          merged = true;
        }
      }
    }
  }

  std::vector<char> used(points.size(), 0);
  for (const auto& line : result.lines) {
    for (int i : line.point_indices) used[i] = 1;
  }
  for (int i : candidates) {
    if (!used[i]) result.unused_indices.push_back(i);
  }
  return result;
}

}  // namespace rl::radar
