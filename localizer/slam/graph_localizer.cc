#include "localizer/slam/graph_localizer.h"

#include <algorithm>
#include <cmath>

namespace rl::slam {
namespace {

Eigen::Matrix3d RotatedMotionCovariance(const SE2& T_map_node, const Eigen::Matrix3d& motion_cov) {
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J.topLeftCorner<2, 2>() = T_map_node.rotation();
  return J * motion_cov * J.transpose();
}

}  // namespace

Status GraphLocalizerOptions::Validate() const {
  RL_RETURN_IF_ERROR(window.Validate());
  RL_RETURN_IF_ERROR(motion.Validate());
  RL_RETURN_IF_ERROR(association.Validate());
  RL_RETURN_IF_ERROR(map_consensus.Validate());
  for (double v : {max_node_interval_s, radar_sigma_m, lidar_sigma_m, camera_sigma_m, camera_bearing_sigma_rad,
                   gnss_default_sigma_m,
                   gnss_min_sigma_m, map_search_radius_m, map_consistency_chi2, initial_pose_sigma_m,
                   initial_pose_sigma_yaw_rad, init_gnss_window_s, init_landmark_window_s,
                   divergence_distance_m, identified_outlier_distance_m, new_landmark_min_chi2,
                   map_support_window_s, map_support_chi2, map_consensus_anchor_window_s,
                   map_consensus_gate_min_sigma_m, map_consensus_gate_max_sigma_m, map_consensus_min_yaw_rad,
                   map_consensus_max_yaw_rad, map_support_ratio, local_search_radius_m,
                   local_grid_cell_m, init_map_window_s, init_map_max_window_s, init_map_merge_m,
                   init_map_min_radius_m,
                   init_map_max_sigma_m, map_alignment.yaw_step_rad, map_alignment.bin_m,
                   map_alignment.max_range_m, map_alignment.inlier_distance_m, map_alignment.ambiguity_ratio}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return InvalidArgumentError("graph localizer: sigmas, radii, windows and thresholds must be positive");
    }
  }
  if (!(radar_map_line_min_coverage >= 0.0 && radar_map_line_min_coverage <= 1.0) || !(map_line_chain_m >= 0.0) ||
      !(map_line_max_angle_rad > 0.0 && map_line_max_angle_rad < M_PI / 2) ||
      !(radar_map_line_max_angle_rad > 0.0 && radar_map_line_max_angle_rad < M_PI / 2)) {
    return InvalidArgumentError(
        "graph localizer: radar_map_line_min_coverage must be in [0, 1], map_line_chain_m >= 0, line angles in "
        "(0, pi/2)");
  }
  if (radar_sigma_per_m < 0 || lidar_sigma_per_m < 0 || camera_sigma_per_m < 0 || map_model_sigma_m < 0) {
    return InvalidArgumentError("graph localizer: range-dependent sigmas must be >= 0");
  }
  if (min_observations_for_map < 1 || confirm_observations < 1 || init_gnss_min_fixes < 2 ||
      divergence_consecutive < 1 || map_support_min_landmarks < 1 || map_alignment.min_inliers < 2 ||
      map_alignment.refine_peaks < 1 ||
      divergence_consecutive_with_map_support < divergence_consecutive) {
    return InvalidArgumentError(
        "graph localizer: counts must be >= 1 (init_gnss_min_fixes >= 2, divergence_consecutive_with_map_support >= "
        "divergence_consecutive)");
  }
  if (!(radar_yaw_rate_bias_sigma_rad_per_m >= 0.0 && radar_yaw_rate_bias_sigma_rad_per_m <= 0.1) ||
      !(radar_side_bias_sigma_rad >= 0.0 && radar_side_bias_sigma_rad <= 0.2) ||
      ((radar_yaw_rate_bias_sigma_rad_per_m == 0.0) != (radar_side_bias_sigma_rad == 0.0))) {
    return InvalidArgumentError(
        "graph localizer: radar_yaw_rate_bias_sigma_rad_per_m must be in [0, 0.1] rad/m and radar_side_bias_sigma_rad "
        "in [0, 0.2] rad, both 0 (no radar bias state) or both positive");
  }
  if (!(radar_line_model_sigma_m >= 0.0 && radar_line_model_sigma_m < 10.0) ||
      !(radar_line_model_sigma_rad >= 0.0 && radar_line_model_sigma_rad < 0.5)) {
    return InvalidArgumentError(
        "graph localizer: radar_line_model_sigma_m must be in [0, 10) m and radar_line_model_sigma_rad in [0, 0.5) rad");
  }
  if (local_gate_floor_m < 0 || local_gate_drift_mps < 0) {
    return InvalidArgumentError("graph localizer: local_gate_floor_m and local_gate_drift_mps must be >= 0");
  }
  if (init_gnss_min_travel_m < 0) return InvalidArgumentError("graph localizer: init_gnss_min_travel_m < 0");
  return Status::Ok();
}

GraphLocalizer::GraphLocalizer(const GraphLocalizerOptions& options)
    : options_(options),
      motion_(options.motion),
      graph_(options.window),
      point_grid_(options.local_grid_cell_m),
      line_grid_(options.local_grid_cell_m) {
  if (options_.radar_yaw_rate_bias_sigma_rad_per_m > 0.0 && options_.radar_side_bias_sigma_rad > 0.0) {
    graph_.EnableRadarBias(options_.radar_yaw_rate_bias_sigma_rad_per_m, options_.radar_side_bias_sigma_rad);
  }
}

StatusOr<std::unique_ptr<GraphLocalizer>> GraphLocalizer::Create(const GraphLocalizerOptions& options) {
  RL_RETURN_IF_ERROR(options.Validate());
  return std::make_unique<GraphLocalizer>(options);
}

void GraphLocalizer::SetMap(std::vector<LocalMapLandmark> map) {
  if (map.empty()) {
    map_.reset();
    return;
  }
  map_ = std::make_unique<MapIndex>(std::move(map), options_.map_index);
}

void GraphLocalizer::AddTwist(const TwistSample& s) { motion_.Add(s); }

void GraphLocalizer::AddGnss(const GnssMeasurement& g) {
  ++summary_.gnss_fixes;
  gnss_history_.push_back(g);
  while (!gnss_history_.empty() && g.t - gnss_history_.front().t > options_.init_gnss_window_s) {
    gnss_history_.pop_front();
  }
  pending_gnss_.push_back(g);
}

void GraphLocalizer::AddObservations(const ObservationBatch& batch) {
  summary_.observations += static_cast<int>(batch.observations.size());
  for (const Observation& o : batch.observations) {
    if (o.id.has_value() && o.kind == ObservationKind::kPoint) {
      id_history_.push_back({batch.t, *o.id, o.p0_in_vehicle});
    }
  }
  while (!id_history_.empty() && batch.t - id_history_.front().t > options_.init_landmark_window_s) {
    id_history_.pop_front();
  }
  if (!initialised_ && map_ && options_.init_from_map) {
    init_batches_.push_back(batch);
    init_batches_fresh_ = true;
    const double window_s = motion_.HasMotionSource() ? std::max(options_.init_map_window_s, options_.init_map_max_window_s)
                                                      : options_.init_map_window_s;
    while (!init_batches_.empty() && batch.t - init_batches_.front().t > window_s) {
      init_batches_.pop_front();
    }
  }
  pending_batches_.push_back(batch);
}

double GraphLocalizer::ObservationSigma(MeasurementSource src, const Observation& o) const {
  if (o.sigma_m > 0.0) return o.sigma_m;
  const double range = o.kind == ObservationKind::kPoint
                           ? o.p0_in_vehicle.norm()
                           : Segment2{o.p0_in_vehicle, o.p1_in_vehicle}.DistanceTo(Eigen::Vector2d::Zero());
  switch (src) {
    case MeasurementSource::kLidar: return options_.lidar_sigma_m + options_.lidar_sigma_per_m * range;
    case MeasurementSource::kCamera: return options_.camera_sigma_m + options_.camera_sigma_per_m * range;
    default: return options_.radar_sigma_m + options_.radar_sigma_per_m * range;
  }
}

std::vector<LandmarkClass> GraphLocalizer::MapClassesFor(const LandmarkState& s) const {
  if (s.landmark_class.has_value()) return {*s.landmark_class};
  if (s.kind == ObservationKind::kPoint) {
    return {LandmarkClass::kPole, LandmarkClass::kTree, LandmarkClass::kCorner};
  }
  // Radar lines see walls, fences, curbs and guardrails (paper Sec. III-A); a camera line
  // without a class is a lane marking.
  if (s.first_source == MeasurementSource::kCamera) return {LandmarkClass::kLaneMarking};
  if (s.first_source == MeasurementSource::kLidar) {
    return {LandmarkClass::kWall, LandmarkClass::kFence, LandmarkClass::kCurb, LandmarkClass::kGuardrail};
  }
  return {LandmarkClass::kWall, LandmarkClass::kFence, LandmarkClass::kCurb, LandmarkClass::kGuardrail};
}

std::optional<GraphLocalizer::Output> GraphLocalizer::Update(Timestamp t) {
  ++summary_.updates;
  motion_.AdvanceTo(t);
  bool fresh_start = false;
  if (!initialised_) {
    if (!TryInitialize(t)) {
      for (const auto& b : pending_batches_) summary_.observations_dropped += static_cast<int>(b.observations.size());
      pending_batches_.clear();
      pending_gnss_.clear();
      return std::nullopt;
    }
    fresh_start = true;
  }
  const NodeId newest = *graph_.Newest();
  const bool have_measurements = !pending_gnss_.empty() || !pending_batches_.empty();
  if (!fresh_start && !have_measurements && t - graph_.PoseTime(newest) < options_.max_node_interval_s) {
    Output out;
    const SE2 T_map_newest = graph_.Pose(newest);
    out.pose.t = t;
    out.pose.T_map_vehicle = T_map_newest * motion_.MotionSinceMark();
    out.pose.covariance = newest_covariance_ + RotatedMotionCovariance(T_map_newest, motion_.CovarianceSinceMark());
    return out;
  }
  const NodeId node = fresh_start ? newest : CreateNode(t);
  const SE2 T_map_node = graph_.Pose(node);
  const Eigen::Matrix3d pose_cov =
      fresh_start ? newest_covariance_
                  : Eigen::Matrix3d(newest_covariance_ + RotatedMotionCovariance(graph_.Pose(newest), last_motion_covariance_));
  AttachGnss(node, T_map_node);
  AttachObservations(node, T_map_node, pose_cov);
  const SolveReport r1 = graph_.Solve();
  ++summary_.solves;
  summary_.solver_iterations += r1.iterations;
  const int before = summary_.map_associations;
  AssociateToMap(t, pose_cov);
  if (summary_.map_associations > before) {
    const SolveReport r2 = graph_.Solve();
    ++summary_.solves;
    summary_.solver_iterations += r2.iterations;
  }
  const int rejected_before = summary_.map_rejected_inconsistent;
  CheckMapConsistency(t);
  const int rejected_now = summary_.map_rejected_inconsistent - rejected_before;
  RefreshLandmarkStates();
  OnLandmarksLeft(graph_.MarginalizeOldPoses());
  summary_.marginalised_poses = graph_.num_marginalised_poses();
  if (graph_.radar_bias_enabled()) {
    summary_.radar_yaw_rate_bias_rad_per_m = graph_.radar_bias()[0];
    summary_.radar_side_bias_rad = graph_.radar_bias()[1];
  }
  if (auto cov = graph_.PoseCovariance(node)) newest_covariance_ = *cov;

  // Recovery after a jump: the estimate and the absolute sensors disagree for a while, and the
  // map does not back the estimate (GNSS multipath while the landmarks agree is no jump).
  if (gnss_far_count_ > 0 && MapSupports(t, rejected_now)) {
    summary_.gnss_far_fixes_map_supported += gnss_far_count_;
    gnss_far_count_ = 0;
  }
  if (gnss_far_count_ >= options_.divergence_consecutive ||
      gnss_far_supported_count_ >= options_.divergence_consecutive_with_map_support ||
      id_far_count_ >= options_.divergence_consecutive) {
    Reinitialize(t);
  }
  Output out;
  out.pose.t = t;
  out.pose.T_map_vehicle = graph_.Pose(*graph_.Newest());
  out.pose.covariance = newest_covariance_;
  out.from_graph = true;
  return out;
}

NodeId GraphLocalizer::CreateNode(Timestamp t) {
  const NodeId prev = *graph_.Newest();
  const SE2 T_prev_node = motion_.MotionSinceMark();
  Eigen::Matrix3d cov = motion_.CovarianceSinceMark();
  cov.diagonal() += Eigen::Vector3d(1e-6, 1e-6, 1e-8);  // Keeps the information finite when stationary.
  const NodeId node = graph_.AddPose(t, graph_.Pose(prev) * T_prev_node);
  graph_.AddOdometry(prev, node, T_prev_node, cov, motion_.RadarYawLeverSinceMark(), motion_.RadarSideLeverSinceMark());
  last_motion_covariance_ = cov;
  motion_.Mark();
  ++summary_.nodes;
  return node;
}

void GraphLocalizer::AttachGnss(NodeId node, const SE2& T_map_node) {
  const Timestamp t_node = graph_.PoseTime(node);
  for (const GnssMeasurement& g : pending_gnss_) {
    const Eigen::Vector2d antenna_in_node = motion_.Relative(t_node, g.t) * g.antenna_in_vehicle;
    const double sigma = std::max(options_.gnss_min_sigma_m, g.sigma_m > 0.0 ? g.sigma_m : options_.gnss_default_sigma_m);
    const double innovation_m = (T_map_node * antenna_in_node - g.position_in_map).norm();
    if (innovation_m > std::max(options_.divergence_distance_m, 5.0 * sigma)) {
      if (gnss_far_count_ == 0 && gnss_far_supported_count_ == 0) far_since_ = g.t;
      ++gnss_far_count_;
      ++gnss_far_supported_count_;
    } else {
      gnss_far_count_ = 0;
      gnss_far_supported_count_ = 0;
    }
    graph_.AddGlobalPosition(node, g.position_in_map, antenna_in_node, sigma);
  }
  pending_gnss_.clear();
}

void GraphLocalizer::Reactivate(LandmarkState& s) {
  graph_.AddLandmark(s.id, s.kind, s.value);
  s.in_graph = true;
  auto match = map_match_.find(s.id);
  if (match != map_match_.end()) {
    SetMapPriorFor(s, match->second);
  } else if (s.num_observations >= options_.confirm_observations) {
    graph_.AddLandmarkPrior(s.id, s.value, s.covariance);
  }
}

LandmarkStateId GraphLocalizer::NewLandmark(const Observation& o, MeasurementSource src, Timestamp t,
                                            const Eigen::Vector2d& p0_map, const Eigen::Vector2d& p1_map) {
  LandmarkState s;
  s.id = next_landmark_++;
  s.kind = o.kind;
  s.landmark_class = o.landmark_class;
  s.first_source = src;
  s.sensor_id = o.id;
  s.first_seen = s.last_seen = t;
  if (o.kind == ObservationKind::kPoint) {
    s.value = p0_map;
  } else {
    s.value = LineFromSegment(p0_map, p1_map);
    const Eigen::Vector2d dir = LineDirection(s.value.x());
    s.extent_min_m = std::min(dir.dot(p0_map), dir.dot(p1_map));
    s.extent_max_m = std::max(dir.dot(p0_map), dir.dot(p1_map));
  }
  graph_.AddLandmark(s.id, s.kind, s.value);
  s.in_graph = true;
  if (o.id.has_value()) by_sensor_id_[*o.id] = s.id;
  landmarks_.emplace(s.id, s);
  UpdateGrid(s);
  ++summary_.observations_new_landmark;
  // A landmark whose identity the sensor reads is associated to the map by that identity.
  if (o.id.has_value() && map_) {
    const int idx = map_->FindById(*o.id);
    if (idx >= 0 && map_->landmarks()[idx].points_m.size() == 1) {
      LandmarkState& stored = landmarks_.at(s.id);
      stored.map_id = map_->landmarks()[idx].id;  // The map's id, which may differ from the read one.
      map_match_[s.id] = MapCandidate{idx, -1, 0.0};
      map_holder_[idx] = s.id;
      SetMapPriorFor(stored, map_match_[s.id]);
      ++summary_.map_associations;
    }
  }
  return s.id;
}

void GraphLocalizer::UpdateGrid(const LandmarkState& s) {
  if (s.kind == ObservationKind::kPoint) {
    point_grid_.Set(s.id, s.value, s.value);
  } else {
    const auto [e0, e1] = LineExtentEndpoints(s);
    line_grid_.Set(s.id, e0, e1);
  }
}

void GraphLocalizer::EraseLandmark(LandmarkStateId id) {
  point_grid_.Remove(id);
  line_grid_.Remove(id);
  info_sum_.erase(id);
  landmarks_.erase(id);
}

void GraphLocalizer::SetMapPriorFor(const LandmarkState& s, const MapCandidate& c) {
  const double sigma = std::hypot(map_->SigmaOf(c.landmark_index), options_.map_model_sigma_m);
  Segment2 geometry = map_->SegmentOf(c);
  if (s.kind == ObservationKind::kLine) {
    LineToMapSegmentChi2(s, map_->SegmentOf(c), 1.0, AssociationOptions{1e9, 0.0, M_PI / 2 - 1e-6, 1e9},
                         &geometry);
  }
  graph_.SetMapPrior(s.id, geometry, sigma);
}

}  // namespace rl::slam
