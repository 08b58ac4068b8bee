#include "localizer/slam/map_alignment.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "localizer/slam/rigid_alignment.h"

namespace rl::slam {
namespace {

struct Peak {
  int votes = 0;
  SE2 T_map_odom;
};

// Inliers of T: distinct map landmarks nearest (within d) to a transformed observation.
int CountInliers(const std::vector<AlignmentObservation>& obs, const SE2& T, const MapIndex& map, double d,
                 std::vector<Eigen::Vector2d>* from, std::vector<Eigen::Vector2d>* to) {
  std::set<int> used;
  if (from) from->clear();
  if (to) to->clear();
  for (const AlignmentObservation& o : obs) {
    const Eigen::Vector2d p = T * o.p_in_odom;
    const std::vector<MapCandidate> c = map.Query(p, d, o.classes);
    if (c.empty()) continue;
    used.insert(c.front().landmark_index);
    if (from) from->push_back(o.p_in_odom);
    if (to) to->push_back(map.SegmentOf(c.front()).a);
  }
  return static_cast<int>(used.size());
}

}  // namespace

const char* MapAlignmentOutcomeName(MapAlignmentReport::Outcome outcome) {
  switch (outcome) {
    case MapAlignmentReport::Outcome::kAligned: return "aligned";
    case MapAlignmentReport::Outcome::kTooFewObservations: return "too_few_observations";
    case MapAlignmentReport::Outcome::kNoPeak: return "no_peak";
    case MapAlignmentReport::Outcome::kTooFewInliers: return "too_few_inliers";
    case MapAlignmentReport::Outcome::kAmbiguous: return "ambiguous";
    case MapAlignmentReport::Outcome::kOutsidePrior: return "outside_prior";
  }
  return "unknown";
}

std::optional<MapAlignment> AlignToMap(const std::vector<AlignmentObservation>& observations,
                                       const SE2& vehicle_in_odom, const Eigen::Vector2d& prior_in_map,
                                       double prior_radius_m, const MapIndex& map,
                                       const MapAlignmentOptions& options, MapAlignmentReport* report) {
  MapAlignmentReport local_report;
  MapAlignmentReport& rep = report != nullptr ? *report : local_report;
  rep = MapAlignmentReport{};
  using Outcome = MapAlignmentReport::Outcome;
  // Observations relative to the vehicle, near enough for the heading steps.
  std::vector<AlignmentObservation> obs;
  std::vector<Eigen::Vector2d> in_vehicle;
  const SE2 T_vehicle_odom = vehicle_in_odom.Inverse();
  for (const AlignmentObservation& o : observations) {
    const Eigen::Vector2d v = T_vehicle_odom * o.p_in_odom;
    if (v.norm() > options.max_range_m || o.classes.empty()) continue;
    obs.push_back(o);
    in_vehicle.push_back(v);
  }
  rep.observations = static_cast<int>(obs.size());
  if (static_cast<int>(obs.size()) < options.min_inliers) return std::nullopt;
  rep.outcome = Outcome::kNoPeak;

  // 1. Votes: per heading, translation bins of the vehicle position, one vote per map landmark.
  const int num_yaw = static_cast<int>(std::ceil(2.0 * M_PI / options.yaw_step_rad));
  std::vector<Peak> peaks;
  for (int k = 0; k < num_yaw; ++k) {
    const double yaw = -M_PI + k * options.yaw_step_rad;
    const Eigen::Matrix2d R = Rotation2(yaw);
    std::vector<std::tuple<int, int, int>> votes;  // (bin x, bin y, map landmark)
    for (size_t i = 0; i < obs.size(); ++i) {
      const Eigen::Vector2d offset = R * in_vehicle[i];
      for (const MapCandidate& c : map.Query(prior_in_map + offset, prior_radius_m, obs[i].classes)) {
        const Eigen::Vector2d position = map.SegmentOf(c).a - offset;  // Vehicle position voted for.
        votes.push_back({static_cast<int>(std::floor(position.x() / options.bin_m)),
                      static_cast<int>(std::floor(position.y() / options.bin_m)), c.landmark_index});
      }
    }
    std::sort(votes.begin(), votes.end());
    votes.erase(std::unique(votes.begin(), votes.end()), votes.end());
    std::map<std::pair<int, int>, int> count;
    for (const auto& [bx, by, id] : votes) ++count[{bx, by}];
    for (const auto& [bin, n] : count) {
      if (n < options.min_inliers / 2) continue;
      const Eigen::Vector2d position((bin.first + 0.5) * options.bin_m, (bin.second + 0.5) * options.bin_m);
      const SE2 T_map_vehicle(position.x(), position.y(), yaw);
      peaks.push_back({n, T_map_vehicle * T_vehicle_odom});
    }
  }
  if (peaks.empty()) return std::nullopt;
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.votes > b.votes; });

  // 2. Refine the strongest peaks (those of other headings and positions included).
  std::vector<MapAlignment> refined;
  const int limit = std::min<int>(static_cast<int>(peaks.size()), 4 * options.refine_peaks);
  for (int p = 0; p < limit && static_cast<int>(refined.size()) < options.refine_peaks; ++p) {
    const SE2 T0 = peaks[p].T_map_odom;
    bool near_refined = false;
    for (const MapAlignment& r : refined) {
      const SE2 d = r.T_map_odom.Inverse() * T0;
      near_refined |= d.translation().norm() < 0.5 * options.bin_m && std::abs(d.yaw()) < options.yaw_step_rad;
    }
    if (near_refined) continue;
    MapAlignment a;
    a.T_map_odom = T0;
    std::vector<Eigen::Vector2d> from, to;
    for (double d : {2.0 * options.bin_m, options.bin_m, options.inlier_distance_m}) {
      if (CountInliers(obs, a.T_map_odom, map, d, &from, &to) < 2) break;
      if (auto T = AlignRigid2D(from, to, std::vector<double>(from.size(), 1.0), std::nullopt, &a.rms_m)) {
        a.T_map_odom = *T;
      }
    }
    a.inliers = CountInliers(obs, a.T_map_odom, map, options.inlier_distance_m, nullptr, nullptr);
    refined.push_back(a);
  }
  if (refined.empty()) return std::nullopt;
  rep.outcome = Outcome::kTooFewInliers;
  std::sort(refined.begin(), refined.end(),
            [](const MapAlignment& a, const MapAlignment& b) { return a.inliers > b.inliers; });
  MapAlignment best = refined.front();
  for (size_t k = 1; k < refined.size(); ++k) {
    const SE2 d = best.T_map_odom.Inverse() * refined[k].T_map_odom;
    const bool distinct = d.translation().norm() > options.distinct_distance_m ||
                          std::abs(WrapAngle(d.yaw())) > options.distinct_yaw_rad;
    if (distinct) best.runner_up = std::max(best.runner_up, refined[k].inliers);
  }
  rep.inliers = best.inliers;
  rep.runner_up = best.runner_up;
  if (best.inliers < options.min_inliers) return std::nullopt;
  rep.outcome = Outcome::kAmbiguous;
  if (best.inliers < options.ambiguity_ratio * best.runner_up) return std::nullopt;
  // The prior bounds the vehicle position.
  rep.outcome = Outcome::kOutsidePrior;
  const Eigen::Vector2d vehicle = best.T_map_odom * vehicle_in_odom.translation();
  if ((vehicle - prior_in_map).norm() > prior_radius_m + options.bin_m) return std::nullopt;
  rep.outcome = Outcome::kAligned;
  return best;
}

}  // namespace rl::slam
