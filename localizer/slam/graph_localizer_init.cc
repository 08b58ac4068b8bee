// GraphLocalizer, part 3: initialisation (initial pose, GNSS, identified landmarks, identity)
// and recovery after a jump.

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "localizer/slam/graph_localizer.h"
#include "localizer/slam/rigid_alignment.h"

namespace rl::slam {

bool GraphLocalizer::TryInitialize(Timestamp t) {
  if (options_.initial_pose.has_value() && !summary_.initialised_at.has_value()) {
    const double s = options_.initial_pose_sigma_m, sy = options_.initial_pose_sigma_yaw_rad;
    StartAt(t, *options_.initial_pose, Eigen::Vector3d(s * s, s * s, sy * sy).asDiagonal(), "initial_pose");
    return true;
  }
  double sigma_m = 0.0, sigma_yaw = 0.0;
  if (auto T = AlignGnss(t, &sigma_m, &sigma_yaw)) {
    StartAt(t, *T, Eigen::Vector3d(sigma_m * sigma_m, sigma_m * sigma_m, sigma_yaw * sigma_yaw).asDiagonal(),
            "gnss");
    return true;
  }
  if (auto T = AlignIdentified(t)) {
    StartAt(t, *T, Eigen::Vector3d(0.09, 0.09, 0.01).asDiagonal(), "landmark_ids");
    return true;
  }
  if (auto T = AlignToMapNearGnss(t, &sigma_m, &sigma_yaw)) {
    StartAt(t, *T, Eigen::Vector3d(sigma_m * sigma_m, sigma_m * sigma_m, sigma_yaw * sigma_yaw).asDiagonal(), "map");
    return true;
  }
  if (!map_ && !options_.expect_gnss) {
    // Mapping without any absolute reference: the map frame is the first pose.
    StartAt(t, SE2(), Eigen::Vector3d(1e-6, 1e-6, 1e-8).asDiagonal(), "identity");
    return true;
  }
  return false;
}

std::optional<SE2> GraphLocalizer::AlignToMapNearGnss(Timestamp t, double* sigma_m, double* sigma_yaw_rad) {
  if (!map_ || !options_.init_from_map || gnss_history_.empty() || !init_batches_fresh_) return std::nullopt;
  init_batches_fresh_ = false;
  const GnssMeasurement& g = gnss_history_.back();
  const double sigma = std::max(options_.gnss_min_sigma_m, g.sigma_m > 0.0 ? g.sigma_m : options_.gnss_default_sigma_m);
  // The antenna's lever arm is unknown in direction until the heading is: widen the radius.
  const double radius = std::max(options_.init_map_min_radius_m, 3.0 * sigma) + g.antenna_in_vehicle.norm();
  // Observations in the dead-reckoning frame; one per landmark (merge cell and classes).
  std::vector<AlignmentObservation> observations;
  std::set<std::tuple<int64_t, int64_t, int>> seen;
  for (const ObservationBatch& b : init_batches_) {
    const SE2 T_odom_vehicle = motion_.OdomPoseAt(b.t);
    for (const Observation& o : b.observations) {
      if (o.kind != ObservationKind::kPoint || ObservationSigma(b.source, o) > options_.init_map_max_sigma_m) continue;
      AlignmentObservation a;
      a.p_in_odom = T_odom_vehicle * o.p0_in_vehicle;
      const int class_key = o.landmark_class ? static_cast<int>(*o.landmark_class) : -1;
      const auto cell = std::make_tuple(static_cast<int64_t>(std::floor(a.p_in_odom.x() / options_.init_map_merge_m)),
                                        static_cast<int64_t>(std::floor(a.p_in_odom.y() / options_.init_map_merge_m)),
                                        class_key);
      if (!seen.insert(cell).second) continue;
      a.classes = o.landmark_class ? std::vector<LandmarkClass>{*o.landmark_class}
                                   : std::vector<LandmarkClass>{LandmarkClass::kPole, LandmarkClass::kTree,
                                                                LandmarkClass::kCorner};
      observations.push_back(a);
    }
  }
  // Retry only with new evidence: a new fix, or more landmarks seen than at the last attempt.
  if (init_map_last_fix_t_.has_value() && *init_map_last_fix_t_ == g.t &&
      observations.size() <= init_map_last_observations_) {
    return std::nullopt;
  }
  init_map_last_fix_t_ = g.t;
  init_map_last_observations_ = observations.size();
  MapAlignmentReport report;
  const auto a = AlignToMap(observations, motion_.OdomPoseAt(g.t), g.position_in_map, radius, *map_,
                            options_.map_alignment, &report);
  ++summary_.init_map_attempts;
  ++summary_.init_map_outcomes[MapAlignmentOutcomeName(report.outcome)];
  summary_.init_map_best_inliers = std::max(summary_.init_map_best_inliers, report.inliers);
  if (!a) return std::nullopt;
  // An alignment on few landmarks with a large residual is weaker than one on many: the start
  // uncertainty grows with the rms of the inlier pairs (at least 0.3 m, 0.03 rad), so that the
  // graph is free to move the first poses while the map associations accumulate.
  const double scale = std::sqrt(static_cast<double>(options_.map_alignment.min_inliers) / std::max(a->inliers, 1));
  *sigma_m = std::max(0.3, 3.0 * a->rms_m * scale);
  *sigma_yaw_rad = std::max(0.03, 0.1 * *sigma_m);
  init_batches_.clear();
  return a->T_map_odom * motion_.OdomPoseAt(t);
}

void GraphLocalizer::StartAt(Timestamp t, const SE2& T_map_vehicle, const Eigen::Matrix3d& covariance,
                             const std::string& how) {
  graph_.Clear();
  for (auto& [id, s] : landmarks_) s.in_graph = false;
  const NodeId node = graph_.AddPose(t, T_map_vehicle);
  graph_.AddPosePrior(node, T_map_vehicle, covariance);
  motion_.Mark();
  newest_covariance_ = covariance;
  last_motion_covariance_.setZero();
  gnss_far_count_ = 0;
  gnss_far_supported_count_ = 0;
  id_far_count_ = 0;
  ++summary_.nodes;
  if (!initialised_ && !summary_.initialised_at.has_value()) {
    summary_.initialised_by = how;
    summary_.initialised_at = t;
  }
  initialised_ = true;
}

std::optional<SE2> GraphLocalizer::AlignGnss(Timestamp t, double* sigma_m, double* sigma_yaw) const {
  return AlignGnssSince(t, Timestamp(-std::numeric_limits<double>::infinity()), std::nullopt, sigma_m, sigma_yaw);
}

std::optional<SE2> GraphLocalizer::AlignGnssSince(Timestamp t, Timestamp since, std::optional<double> yaw_hint,
                                                  double* sigma_m, double* sigma_yaw) const {
  std::vector<Eigen::Vector2d> from, to;
  std::vector<double> w;
  for (const GnssMeasurement& g : gnss_history_) {
    if (g.t < since || g.t > t) continue;
    from.push_back(motion_.OdomPoseAt(g.t) * g.antenna_in_vehicle);
    to.push_back(g.position_in_map);
    const double s = std::max(options_.gnss_min_sigma_m, g.sigma_m > 0.0 ? g.sigma_m : options_.gnss_default_sigma_m);
    w.push_back(1.0 / (s * s));
  }
  if (static_cast<int>(from.size()) < options_.init_gnss_min_fixes) return std::nullopt;
  double travel = 0.0;
  for (const auto& p : from) travel = std::max(travel, (p - from.front()).norm());
  std::optional<double> fixed_yaw;
  const SE2 T_odom_now = motion_.OdomPoseAt(t);
  if (travel < options_.init_gnss_min_travel_m) {
    if (!yaw_hint.has_value()) return std::nullopt;
    // Too little motion for a heading: keep the heading estimate, move the position.
    fixed_yaw = WrapAngle(*yaw_hint - T_odom_now.yaw());
  }
  double rms = 0.0;
  const auto T_map_odom = AlignRigid2D(from, to, w, fixed_yaw, &rms);
  if (!T_map_odom) return std::nullopt;
  const double s = std::max(1.0, rms);
  if (sigma_m) *sigma_m = s;
  if (sigma_yaw) *sigma_yaw = fixed_yaw ? 0.1 : std::clamp(2.0 * s / std::max(travel, 1.0), 0.02, 0.5);
  return *T_map_odom * T_odom_now;
}

std::optional<SE2> GraphLocalizer::AlignIdentified(Timestamp t, Timestamp since) const {
  if (!map_) return std::nullopt;
  std::vector<Eigen::Vector2d> from, to;
  std::set<std::string> ids;
  for (const IdentifiedSighting& s : id_history_) {
    if (s.t < since || s.t > t) continue;
    const int idx = map_->FindById(s.id);
    if (idx < 0 || map_->landmarks()[idx].points_m.size() != 1) continue;
    from.push_back(motion_.OdomPoseAt(s.t) * s.p_in_vehicle);
    to.push_back(map_->landmarks()[idx].points_m[0]);
    ids.insert(s.id);
  }
  if (ids.size() < 2) return std::nullopt;
  double spread = 0.0;
  for (const auto& p : to) spread = std::max(spread, (p - to.front()).norm());
  if (spread < 1.0) return std::nullopt;
  double rms = 0.0;
  const auto T_map_odom = AlignRigid2D(from, to, std::vector<double>(from.size(), 1.0), std::nullopt, &rms);
  if (!T_map_odom || rms > 1.0) return std::nullopt;
  return *T_map_odom * motion_.OdomPoseAt(t);
}

void GraphLocalizer::Reinitialize(Timestamp t) {
  const double yaw_now = graph_.Pose(*graph_.Newest()).yaw();
  double sigma_m = 0.0, sigma_yaw = 0.0;
  std::optional<SE2> T;
  if (gnss_far_count_ >= options_.divergence_consecutive ||
      gnss_far_supported_count_ >= options_.divergence_consecutive_with_map_support) {
    T = AlignGnssSince(t, far_since_, yaw_now, &sigma_m, &sigma_yaw);
  } else if (auto Ti = AlignIdentified(t, far_since_)) {
    T = Ti;
    sigma_m = 0.3;
    sigma_yaw = 0.1;
  }
  gnss_far_count_ = 0;
  gnss_far_supported_count_ = 0;
  id_far_count_ = 0;
  if (!T) return;
  ++summary_.reinitialisations;
  // Landmarks built while diverged are in the wrong place: with a map, keep only the
  // map-associated and identified ones.
  if (map_) {
    std::vector<LandmarkStateId> stale;
    for (const auto& [id, state] : landmarks_) {
      if (!state.map_id.has_value() && !state.sensor_id.has_value()) stale.push_back(id);
    }
    for (const LandmarkStateId id : stale) EraseLandmark(id);
  }
  StartAt(t, *T, Eigen::Vector3d(sigma_m * sigma_m, sigma_m * sigma_m, sigma_yaw * sigma_yaw).asDiagonal(),
          "reinit");
}

}  // namespace rl::slam
