#include "mapdb/merge_math.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

namespace rl::mapdb {
namespace {

constexpr double kEarthRadiusM = 6378137.0;
constexpr double kPi = 3.14159265358979323846;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double RobustWeight(RobustLoss loss, double r, double c) {
  switch (loss) {
    case RobustLoss::kNone: return 1.0;
    case RobustLoss::kHuber: return r <= c ? 1.0 : c / r;
    case RobustLoss::kCauchy: return 1.0 / (1.0 + (r / c) * (r / c));
  }
  return 1.0;
}

}  // namespace

LocalEnFrame::LocalEnFrame(const LatLon& origin)
    : origin_(origin),
      m_per_deg_lat_(kEarthRadiusM * kPi / 180.0),
      m_per_deg_lon_(kEarthRadiusM * kPi / 180.0 * std::cos(origin.lat_deg * kPi / 180.0)) {}

Eigen::Vector2d LocalEnFrame::ToEn(const LatLon& p) const {
  return {(p.lon_deg - origin_.lon_deg) * m_per_deg_lon_,
          (p.lat_deg - origin_.lat_deg) * m_per_deg_lat_};
}

LatLon LocalEnFrame::ToLatLon(const Eigen::Vector2d& en_m) const {
  LatLon p;
  p.lat_deg = origin_.lat_deg + en_m.y() / m_per_deg_lat_;
  p.lon_deg = origin_.lon_deg + en_m.x() / m_per_deg_lon_;
  return p;
}

FusionResult FusePoints(const std::vector<PointObservation>& obs,
                        const std::optional<PointObservation>& prior,
                        const FusionOptions& options) {
  FusionResult result;
  const size_t n = obs.size();
  std::vector<Eigen::Matrix2d> info(n);
  std::vector<double> xs, ys;
  for (size_t i = 0; i < n; ++i) {
    info[i] = obs[i].cov_en_m2.inverse();
    xs.push_back(obs[i].z_en_m.x());
    ys.push_back(obs[i].z_en_m.y());
  }
  Eigen::Vector2d x = n > 0 ? Eigen::Vector2d(Median(xs), Median(ys))
                            : (prior ? prior->z_en_m : Eigen::Vector2d::Zero());
  const Eigen::Matrix2d prior_info =
      prior ? Eigen::Matrix2d(prior->cov_en_m2.inverse()) : Eigen::Matrix2d::Zero();
  const Eigen::Vector2d prior_eta = prior ? Eigen::Vector2d(prior_info * prior->z_en_m)
                                          : Eigen::Vector2d::Zero();
  result.weights.assign(n, 1.0);
  for (int it = 0; it < options.max_iterations; ++it) {
    Eigen::Matrix2d lambda = prior_info;
    Eigen::Vector2d eta = prior_eta;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d d = obs[i].z_en_m - x;
      const double r = std::sqrt(std::max(0.0, d.dot(info[i] * d)));
      const double w = RobustWeight(options.loss, r, options.scale);
      result.weights[i] = w;
      lambda += w * info[i];
      eta += w * info[i] * obs[i].z_en_m;
    }
    const Eigen::Vector2d next = lambda.ldlt().solve(eta);
    result.iterations = it + 1;
    const double step = (next - x).norm();
    x = next;
    if (options.loss == RobustLoss::kNone || step < options.tolerance_m) break;
  }
  // Covariance over the gated inliers, each with its final weight.
  Eigen::Matrix2d lambda = prior_info;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = obs[i].z_en_m - x;
    if (d.dot(info[i] * d) > options.gate_chi2) {
      result.weights[i] = 0.0;
      continue;
    }
    ++result.inliers;
    lambda += result.weights[i] * info[i];
  }
  result.mean_en_m = x;
  result.cov_en_m2 = lambda.determinant() > 0 ? Eigen::Matrix2d(lambda.inverse())
                                              : Eigen::Matrix2d::Identity() * 1e6;
  return result;
}

double MahalanobisSquared(const Eigen::Vector2d& a, const Eigen::Matrix2d& cov_a,
                          const Eigen::Vector2d& b, const Eigen::Matrix2d& cov_b) {
  const Eigen::Vector2d d = a - b;
  return d.dot((cov_a + cov_b).ldlt().solve(d));
}

PersistenceResult EvaluatePersistence(double last_seen_unix_s,
                                      const std::vector<MissRecord>& misses,
                                      const PersistenceOptions& options) {
  PersistenceResult result;
  std::vector<const MissRecord*> after;
  for (const MissRecord& m : misses) {
    if (m.time_unix_s > last_seen_unix_s) after.push_back(&m);
  }
  double t_first = 0, t_last = last_seen_unix_s;
  for (size_t i = 0; i < after.size(); ++i) {
    if (i == 0 || after[i]->time_unix_s < t_first) t_first = after[i]->time_unix_s;
    t_last = std::max(t_last, after[i]->time_unix_s);
  }
  const double age_s = last_seen_unix_s > 0 ? std::max(0.0, t_last - last_seen_unix_s) : 0.0;
  const double p0 = std::clamp(options.prior_existence * std::exp(-age_s / options.mean_lifetime_s),
                               1e-6, 1.0 - 1e-6);
  double l = std::log(p0 / (1.0 - p0));
  // Sum per drive, capped.
  std::vector<std::pair<std::string, double>> per_drive;
  for (const MissRecord* m : after) {
    const double p_miss_present = std::max(1e-9, std::exp(-m->expected_detections));
    const double dl = std::log(p_miss_present / options.miss_given_absent);
    auto it = std::find_if(per_drive.begin(), per_drive.end(),
                           [&](const auto& e) { return e.first == m->drive_id; });
    if (it == per_drive.end()) {
      per_drive.emplace_back(m->drive_id, dl);
    } else {
      it->second += dl;
    }
  }
  for (const auto& [drive, dl] : per_drive) {
    l += std::max(-options.max_drop_per_drive, std::min(0.0, dl));
    if (dl < 0) ++result.negative_drives;
  }
  result.log_odds = l;
  result.p_exists = 1.0 / (1.0 + std::exp(-l));
  result.unseen_span_s = after.empty() ? 0.0 : t_last - t_first;
  return result;
}

std::vector<std::vector<int>> ClusterPoints(const std::vector<Eigen::Vector2d>& points,
                                            double radius_m) {
  struct Cluster {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    std::vector<int> members;
    Eigen::Vector2d Mean() const { return sum / static_cast<double>(members.size()); }
  };
  std::vector<Cluster> clusters;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    int best = -1;
    double best_d = radius_m;
    for (int k = 0; k < static_cast<int>(clusters.size()); ++k) {
      const double d = (clusters[k].Mean() - points[i]).norm();
      if (d <= best_d) {
        best_d = d;
        best = k;
      }
    }
    if (best < 0) {
      clusters.emplace_back();
      best = static_cast<int>(clusters.size()) - 1;
    }
    clusters[best].sum += points[i];
    clusters[best].members.push_back(i);
  }
  // Merge clusters whose means drifted within the radius of each other.
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t a = 0; a < clusters.size() && !merged; ++a) {
      for (size_t b = a + 1; b < clusters.size() && !merged; ++b) {
        if ((clusters[a].Mean() - clusters[b].Mean()).norm() <= radius_m) {
          clusters[a].sum += clusters[b].sum;
          clusters[a].members.insert(clusters[a].members.end(), clusters[b].members.begin(),
                                     clusters[b].members.end());
          clusters.erase(clusters.begin() + static_cast<long>(b));
          merged = true;
        }
      }
    }
  }
  std::vector<std::vector<int>> out;
  for (Cluster& c : clusters) {
    std::sort(c.members.begin(), c.members.end());
    out.push_back(std::move(c.members));
  }
  return out;
}

PointClassInference InferPointClassFromMap(const Eigen::Vector2d& p_en_m,
                                           const PointClassContext& context,
                                           double corner_vertex_radius_m, double context_radius_m) {
  PointClassInference out;
  double nearest_vertex_m = corner_vertex_radius_m;
  bool at_vertex = false;
  for (const Eigen::Vector2d& v : context.wall_vertices_en_m) {
    const double d = (v - p_en_m).norm();
    if (d <= nearest_vertex_m) {
      nearest_vertex_m = d;
      at_vertex = true;
    }
  }
  char reason[160];
  if (at_vertex) {
    std::snprintf(reason, sizeof(reason), "class inferred from the map: a wall vertex %.2f m away",
                  nearest_vertex_m);
    out.landmark_class = LandmarkClass::kCorner;
    out.reason = reason;
    return out;
  }
  int poles = 0, trees = 0;
  for (const auto& [cls, q] : context.points_en_m) {
    if ((q - p_en_m).norm() > context_radius_m) continue;
    if (cls == LandmarkClass::kPole) ++poles;
    if (cls == LandmarkClass::kTree) ++trees;
  }
  if (poles == trees) {
    std::snprintf(reason, sizeof(reason), "no class: %d poles and %d trees within %.0f m", poles,
                  trees, context_radius_m);
    out.reason = reason;
    return out;
  }
  out.landmark_class = poles > trees ? LandmarkClass::kPole : LandmarkClass::kTree;
  std::snprintf(reason, sizeof(reason), "class inferred from the map: %d poles, %d trees within %.0f m",
                poles, trees, context_radius_m);
  out.reason = reason;
  return out;
}

}  // namespace rl::mapdb
