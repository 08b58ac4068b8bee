#include "localizer/slam/map_consensus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "localizer/slam/rigid_alignment.h"

namespace rl::slam {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Squared normalised residual of a pair after the correction, or infinity.
double PairChi2(const ConsensusPair& p, const SE2& correction, const MapConsensusOptions& options) {
  const double var = p.sigma_m * p.sigma_m + options.slack_m * options.slack_m;
  const Eigen::Vector2d a = correction * p.state_in_map.a;
  if (p.kind == ObservationKind::kPoint) return (a - p.map_geometry.a).squaredNorm() / var;
  const Eigen::Vector2d b = correction * p.state_in_map.b;
  const Eigen::Vector2d d = p.map_geometry.b - p.map_geometry.a;
  const double length = d.norm();
  if (length < 1e-9 || (b - a).norm() < 1e-9) return kInf;
  const Segment2 corrected{a, b};
  if (UndirectedAngleDifference(corrected.UndirectedAngle(), p.map_geometry.UndirectedAngle()) >
      options.line_max_angle_rad) {
    return kInf;
  }
  const Eigen::Vector2d n(-d.y() / length, d.x() / length);
  const double ea = n.dot(a - p.map_geometry.a), eb = n.dot(b - p.map_geometry.a);
  return 0.5 * (ea * ea + eb * eb) / var;
}

// Distinct landmark states that agree with the correction (each map landmark counted once),
// the sum of their chi2 (ties between equally supported corrections go to the tighter one),
// and the agreeing point pairs (for the refinement).
struct Score {
  int support = 0;
  double chi2_sum = 0.0;
  std::vector<int> point_pairs;
  std::vector<int> agreeing_pairs;
  bool BetterThan(const Score& o) const { return support > o.support || (support == o.support && chi2_sum < o.chi2_sum); }
};

Score Support(const std::vector<ConsensusPair>& pairs, const SE2& correction, const MapConsensusOptions& options) {
  Score score;
  std::vector<int> queries, targets;  // Few (the support), so linear search.
  for (size_t k = 0; k < pairs.size(); ++k) {
    const ConsensusPair& p = pairs[k];
    if (std::find(queries.begin(), queries.end(), p.query) != queries.end() ||
        std::find(targets.begin(), targets.end(), p.target) != targets.end()) {
      continue;
    }
    const double chi2 = PairChi2(p, correction, options);
    if (chi2 <= options.gate_chi2) {
      queries.push_back(p.query);
      targets.push_back(p.target);
      score.chi2_sum += chi2;
      score.agreeing_pairs.push_back(static_cast<int>(k));
      if (p.kind == ObservationKind::kPoint) score.point_pairs.push_back(static_cast<int>(k));
    }
  }
  score.support = static_cast<int>(queries.size());
  return score;
}

// The hypotheses: none, each point's translation, two points' rigid transform, a point with a
// line's rotation.
std::vector<SE2> Hypotheses(const std::vector<ConsensusPair>& pairs, double max_yaw_rad,
                            const MapConsensusOptions& options) {
  std::vector<int> seeds(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) seeds[k] = static_cast<int>(k);
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](int a, int b) { return pairs[a].gate_chi2 < pairs[b].gate_chi2; });
  if (static_cast<int>(seeds.size()) > options.max_seed_pairs) seeds.resize(options.max_seed_pairs);
  std::vector<SE2> out{SE2::Identity()};
  auto add = [&](double yaw, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    if (std::abs(yaw) > max_yaw_rad) return;
    const SE2 rotation(Eigen::Vector2d::Zero(), yaw);
    out.emplace_back(to - rotation * from, yaw);
  };
  for (size_t i = 0; i < seeds.size(); ++i) {
    const ConsensusPair& p = pairs[seeds[i]];
    if (p.kind != ObservationKind::kPoint) continue;
    add(0.0, p.state_in_map.a, p.map_geometry.a);
    for (size_t j = 0; j < seeds.size(); ++j) {
      const ConsensusPair& q = pairs[seeds[j]];
      if (q.query == p.query || q.target == p.target) continue;
      if (q.kind == ObservationKind::kPoint) {
        if (j <= i) continue;
        const Eigen::Vector2d ds = q.state_in_map.a - p.state_in_map.a, dm = q.map_geometry.a - p.map_geometry.a;
        if (ds.norm() < options.min_point_separation_m || std::abs(ds.norm() - dm.norm()) > options.max_length_mismatch_m) {
          continue;
        }
        const double yaw = WrapAngle(std::atan2(dm.y(), dm.x()) - std::atan2(ds.y(), ds.x()));
        add(yaw, 0.5 * (p.state_in_map.a + q.state_in_map.a), 0.5 * (p.map_geometry.a + q.map_geometry.a));
      } else {
        // Undirected line angles: the rotation within +-pi/2.
        double yaw = WrapAngle(q.map_geometry.UndirectedAngle() - q.state_in_map.UndirectedAngle());
        if (yaw > M_PI / 2) yaw -= M_PI;
        if (yaw < -M_PI / 2) yaw += M_PI;
        add(yaw, p.state_in_map.a, p.map_geometry.a);
      }
    }
  }
  return out;
}

// A competing explanation: fewer than half of its agreeing pairs (state -> map landmark) agree
// with the best. (Corrections close to the best explain the same pairs and do not compete.)
bool Distinct(const Score& a, const Score& best) {
  int shared = 0;
  for (int k : a.agreeing_pairs) {
    shared += std::count(best.agreeing_pairs.begin(), best.agreeing_pairs.end(), k) > 0 ? 1 : 0;
  }
  return 2 * shared < a.support;
}

}  // namespace

Status MapConsensusOptions::Validate() const {
  if (min_support < 1 || max_seed_pairs < 1) {
    return InvalidArgumentError("map consensus: min_support and max_seed_pairs must be >= 1");
  }
  for (double v : {gate_chi2, ambiguity_ratio, line_max_angle_rad, max_length_mismatch_m}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return InvalidArgumentError("map consensus: gate, ratio, distances and angles must be positive");
    }
  }
  if (slack_m < 0.0 || ambiguity_margin_chi2 < 0.0 || min_point_separation_m < 0.0) {
    return InvalidArgumentError("map consensus: slack_m, ambiguity_margin_chi2, min_point_separation_m must be >= 0");
  }
  return Status::Ok();
}

MapConsensus FindMapConsensus(const std::vector<ConsensusPair>& pairs, double max_yaw_rad,
                              const MapConsensusOptions& options) {
  MapConsensus out;
  if (std::none_of(pairs.begin(), pairs.end(), [](const ConsensusPair& p) { return !p.anchor; })) return out;

  // 1. Score every hypothesis by its support; keep the best and the best distinct one.
  const std::vector<SE2> hypotheses = Hypotheses(pairs, max_yaw_rad, options);
  std::vector<Score> scores(hypotheses.size());
  int best = 0;
  for (size_t h = 0; h < hypotheses.size(); ++h) {
    scores[h] = Support(pairs, hypotheses[h], options);
    if (scores[h].BetterThan(scores[best])) best = static_cast<int>(h);
  }
  out.correction = hypotheses[best];
  out.support = scores[best].support;
  for (size_t h = 0; h < hypotheses.size(); ++h) {
    if (Distinct(scores[h], scores[best])) out.runner_up = std::max(out.runner_up, scores[h].support);
  }
  // 2. Refine with the agreeing points (least squares, AlignRigid2D), kept if it explains as much.
  const std::vector<int>& inliers = scores[best].point_pairs;
  if (inliers.size() >= 2) {
    std::vector<Eigen::Vector2d> from, to;
    for (int k : inliers) {
      from.push_back(pairs[k].state_in_map.a);
      to.push_back(pairs[k].map_geometry.a);
    }
    const std::vector<double> weights(from.size(), 1.0);
    std::optional<SE2> refined = AlignRigid2D(from, to, weights);
    if (refined && std::abs(refined->yaw()) <= max_yaw_rad) {
      const Score s = Support(pairs, *refined, options);
      if (!scores[best].BetterThan(s)) {
        out.correction = *refined;
        out.support = s.support;
      }
    }
  }
  if (out.support < options.min_support) {
    out.outcome = MapConsensus::Outcome::kTooFewSupport;
    return out;
  }
  if (out.support < options.ambiguity_ratio * out.runner_up) {
    out.outcome = MapConsensus::Outcome::kAmbiguous;
    return out;
  }

  // 3. Each new query takes its best target under the correction, if clearly better than its
  // runner-up; a map landmark held by an anchor, or wanted by two queries, goes to none.
  std::set<int> anchor_targets;
  for (const ConsensusPair& p : pairs) {
    if (p.anchor) anchor_targets.insert(p.target);
  }
  struct Choice {
    int pair = -1;
    double best = kInf, second = kInf;
  };
  std::map<int, Choice> by_query;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const ConsensusPair& p = pairs[k];
    if (p.anchor || anchor_targets.count(p.target)) continue;
    const double chi2 = PairChi2(p, out.correction, options);
    if (!(chi2 <= options.gate_chi2)) continue;
    Choice& c = by_query[p.query];
    if (chi2 < c.best) {
      c.second = c.best;
      c.best = chi2;
      c.pair = static_cast<int>(k);
    } else if (chi2 < c.second) {
      c.second = chi2;
    }
  }
  std::map<int, int> target_count;
  for (const auto& [query, c] : by_query) {
    const ConsensusPair& p = pairs[c.pair];
    if (p.kind == ObservationKind::kPoint && c.second - c.best >= options.ambiguity_margin_chi2) ++target_count[p.target];
  }
  for (const auto& [query, c] : by_query) {
    const ConsensusPair& p = pairs[c.pair];
    // Point targets are exclusive; a wall may hold several line states (seen in pieces).
    if (c.second - c.best < options.ambiguity_margin_chi2 ||
        (p.kind == ObservationKind::kPoint && target_count[p.target] > 1)) {
      continue;
    }
    out.associated_pairs.push_back(c.pair);
    out.associated_chi2.push_back(c.best);
  }
  out.outcome = MapConsensus::Outcome::kAccepted;
  return out;
}

}  // namespace rl::slam
