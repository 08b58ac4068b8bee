#include "localizer/slam/association.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

namespace rl::slam {

Status AssociationOptions::Validate() const {
  if (!(gate_chi2 > 0.0)) return InvalidArgumentError("association: gate_chi2 must be positive");
  if (ambiguity_margin_chi2 < 0.0) return InvalidArgumentError("association: ambiguity_margin_chi2 < 0");
  if (!(line_max_angle_rad > 0.0 && line_max_angle_rad < M_PI / 2)) {
    return InvalidArgumentError("association: line_max_angle_rad must be in (0, pi/2)");
  }
  if (line_extent_margin_m < 0.0) return InvalidArgumentError("association: line_extent_margin_m < 0");
  return Status::Ok();
}

std::vector<AssociationDecision> Associate(int num_queries, const std::vector<CandidatePair>& pairs,
                                           bool exclusive_targets, const AssociationOptions& options) {
  struct Best {
    double best = std::numeric_limits<double>::infinity(), second = std::numeric_limits<double>::infinity();
    int arg = -1;
    void Offer(double chi2, int who) {
      if (chi2 < best) {
        second = best;
        best = chi2;
        arg = who;
      } else if (chi2 < second) {
        second = chi2;
      }
    }
  };
  std::vector<Best> per_query(num_queries);
  std::map<int, Best> per_target;
  for (const CandidatePair& p : pairs) {
    if (!(p.chi2 <= options.gate_chi2) || p.a < 0 || p.a >= num_queries) continue;
    per_query[p.a].Offer(p.chi2, p.b);
    per_target[p.b].Offer(p.chi2, p.a);
  }
  std::vector<AssociationDecision> out(num_queries);
  for (int a = 0; a < num_queries; ++a) {
    const Best& q = per_query[a];
    if (q.arg < 0) continue;
    AssociationDecision& d = out[a];
    d.b = q.arg;
    d.chi2 = q.best;
    d.outcome = AssociationOutcome::kAmbiguous;
    if (q.second - q.best < options.ambiguity_margin_chi2) continue;  // Two targets fit a.
    if (exclusive_targets) {
      const Best& t = per_target.at(q.arg);
      if (t.arg != a || t.second - t.best < options.ambiguity_margin_chi2) continue;  // Others fit b.
    }
    d.outcome = AssociationOutcome::kAssociated;
  }
  return out;
}

double PointChi2(const Eigen::Vector2d& a, const Eigen::Matrix2d& cov_a, const Eigen::Vector2d& b,
                 const Eigen::Matrix2d& cov_b) {
  const Eigen::Vector2d d = a - b;
  const Eigen::Matrix2d s = cov_a + cov_b;
  return d.dot(s.ldlt().solve(d));
}

namespace {

// Position of p along the direction t of a line landmark.
double Along(const LandmarkState& line, const Eigen::Vector2d& p) { return LineDirection(line.value.x()).dot(p); }

bool Overlaps(double a0, double a1, double b0, double b1, double margin) {
  if (a0 > a1) std::swap(a0, a1);
  return a1 >= b0 - margin && a0 <= b1 + margin;
}

}  // namespace

double SegmentToLineChi2(const Segment2& s, const LandmarkState& line, double sigma_m,
                         const AssociationOptions& options) {
  const double theta = line.value.x(), dist = line.value.y();
  const double seg_normal_angle = s.UndirectedAngle() + M_PI / 2;
  if (UndirectedAngleDifference(seg_normal_angle, theta) > options.line_max_angle_rad) {
    return std::numeric_limits<double>::infinity();
  }
  if (!Overlaps(Along(line, s.a), Along(line, s.b), line.extent_min_m, line.extent_max_m,
                options.line_extent_margin_m)) {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::Vector2d n = LineNormal(theta);
  const double ea = n.dot(s.a) - dist, eb = n.dot(s.b) - dist;
  return 0.5 * (ea * ea + eb * eb) / (sigma_m * sigma_m);
}

double LineToMapSegmentChi2(const LandmarkState& line, const Segment2& m, double sigma_m,
                            const AssociationOptions& options, Segment2* clipped) {
  const double theta = line.value.x(), dist = line.value.y();
  if (UndirectedAngleDifference(m.UndirectedAngle() + M_PI / 2, theta) > options.line_max_angle_rad) {
    return std::numeric_limits<double>::infinity();
  }
  double sa = Along(line, m.a), sb = Along(line, m.b);
  if (!Overlaps(sa, sb, line.extent_min_m, line.extent_max_m, options.line_extent_margin_m)) {
    return std::numeric_limits<double>::infinity();
  }
  const double lo = std::min(sa, sb), hi = std::max(sa, sb);
  // Clip the map segment to the landmark's extent (at least 1 m long where the map allows).
  double c0 = std::max(lo, line.extent_min_m), c1 = std::min(hi, line.extent_max_m);
  if (c1 - c0 < 1.0) {
    const double mid = 0.5 * (c0 + c1);
    c0 = std::max(lo, mid - 0.5);
    c1 = std::min(hi, mid + 0.5);
  }
  auto at = [&](double s) {
    const double f = std::abs(sb - sa) > 1e-9 ? (s - sa) / (sb - sa) : 0.0;
    return Eigen::Vector2d(m.a + f * (m.b - m.a));
  };
  const Segment2 c{at(c0), at(c1)};
  if (clipped != nullptr) *clipped = c;
  const Eigen::Vector2d n = LineNormal(theta);
  const double ea = n.dot(c.a) - dist, eb = n.dot(c.b) - dist;
  return 0.5 * (ea * ea + eb * eb) / (sigma_m * sigma_m);
}

double LineCoverage(const LandmarkState& line, const Segment2& segment, const std::vector<Segment2>& others,
                    double margin_m, double collinear_m) {
  const double extent = line.extent_max_m - line.extent_min_m;
  if (!(extent > 0.0)) return 1.0;
  const Eigen::Vector2d n = segment.Normal();
  auto on_line = [&](const Eigen::Vector2d& p) { return std::abs(n.dot(p - segment.a)) <= collinear_m; };
  // The intervals along the landmark's direction, clipped to its extent, then their union.
  std::vector<std::pair<double, double>> intervals;
  auto add = [&](const Segment2& s) {
    double a = Along(line, s.a), b = Along(line, s.b);
    if (a > b) std::swap(a, b);
    a = std::max(a - margin_m, line.extent_min_m);
    b = std::min(b + margin_m, line.extent_max_m);
    if (b > a) intervals.emplace_back(a, b);
  };
  add(segment);
  for (const Segment2& s : others) {
    if (on_line(s.a) && on_line(s.b)) add(s);
  }
  std::sort(intervals.begin(), intervals.end());
  double covered = 0.0, end = -std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : intervals) {
    if (b <= end) continue;
    covered += b - std::max(a, end);
    end = b;
  }
  return covered / extent;
}

}  // namespace rl::slam
