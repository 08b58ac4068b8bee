// GraphLocalizer, part 2: local association (measurements -> landmark states) and map
// association (landmark states -> map landmarks), paper Sec. III-A steps 1 and 2.

#include <algorithm>
#include <array>
#include <cmath>

#include "localizer/slam/graph_localizer.h"

namespace rl::slam {
namespace {

// Whether two segments intersect (their distance is then zero although no end point is near).
bool SegmentsCross(const Segment2& p, const Segment2& q) {
  auto side = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const Eigen::Vector2d u = b - a, v = c - a;
    return u.x() * v.y() - u.y() * v.x();
  };
  return side(p.a, p.b, q.a) * side(p.a, p.b, q.b) <= 0.0 && side(q.a, q.b, p.a) * side(q.a, q.b, p.b) <= 0.0;
}

bool ClassesMatch(const std::optional<LandmarkClass>& a, const std::optional<LandmarkClass>& b) {
  return !a.has_value() || !b.has_value() || *a == *b;
}

// One observation mapped into the node frame and (with the predicted pose) into m.
struct PreparedObservation {
  const Observation* o = nullptr;
  MeasurementSource source = MeasurementSource::kRadar;
  Timestamp t;
  Eigen::Vector2d a_node, b_node, a_map, b_map;
  double sigma_m = 0.0;      // The sensor's.
  Eigen::Matrix2d covariance_in_node = Eigen::Matrix2d::Zero();  // Points: sigma_m^2 I, or the camera ellipse.
  double gate_var_m2 = 0.0;  // Sensor + pose position + range x yaw, for gating.
  // Lines: the factor's sigmas (offset across the line, direction).
  LineObservationError::Sigmas line_sigmas;
};

}  // namespace

void GraphLocalizer::AttachObservations(NodeId node, const SE2& T_map_node, const Eigen::Matrix3d& pose_cov) {
  const Timestamp t_node = graph_.PoseTime(node);
  // Local association compares a measurement with landmark states of the same window: what
  // counts is the pose's uncertainty relative to them (the motion since the last node), not
  // its absolute uncertainty, which they share.
  (void)pose_cov;
  const double pose_var = 0.5 * last_motion_covariance_.topLeftCorner<2, 2>().trace() +
                          options_.local_gate_floor_m * options_.local_gate_floor_m;
  const double yaw_var = last_motion_covariance_(2, 2);
  std::vector<PreparedObservation> prepared;
  const std::vector<ObservationBatch> batches = std::move(pending_batches_);  // `prepared` points into it.
  pending_batches_.clear();
  for (const ObservationBatch& batch : batches) {
    const SE2 T_node_meas = motion_.Relative(t_node, batch.t);
    for (const Observation& o : batch.observations) {
      PreparedObservation p;
      p.o = &o;
      p.source = batch.source;
      p.t = batch.t;
      p.a_node = T_node_meas * o.p0_in_vehicle;
      p.b_node = T_node_meas * (o.kind == ObservationKind::kLine ? o.p1_in_vehicle : o.p0_in_vehicle);
      p.a_map = T_map_node * p.a_node;
      p.b_map = T_map_node * p.b_node;
      p.sigma_m = ObservationSigma(batch.source, o);
      p.covariance_in_node = Eigen::Matrix2d::Identity() * p.sigma_m * p.sigma_m;
      if (o.kind == ObservationKind::kPoint && o.sigma_m <= 0.0 && batch.source == MeasurementSource::kCamera &&
          p.a_node.norm() > 0.1) {
        const Eigen::Matrix2d R = Rotation2(std::atan2(p.a_node.y(), p.a_node.x()));
        const double sb = options_.camera_bearing_sigma_rad * p.a_node.norm();
        p.covariance_in_node = R * Eigen::Vector2d(p.sigma_m * p.sigma_m, sb * sb).asDiagonal() * R.transpose();
      }
      const double range = std::max(p.a_node.norm(), p.b_node.norm());
      p.gate_var_m2 = p.sigma_m * p.sigma_m + pose_var + range * range * yaw_var;
      if (o.kind == ObservationKind::kLine) {
        p.line_sigmas = LineObservationError::EndPointSigmas(p.a_node, p.b_node, p.sigma_m);
        if (batch.source == MeasurementSource::kRadar) {
          // Radar line model error (paper Sec. III-C step 5 features; see the options): in the
          // factor and in the local association gate (a line state and a new observation of its
          // structure differ by the model error). The map association keeps the fit's sigma:
          // which mapped structure a line state is (a container 2 m in front of a wall) is told
          // by where its points lie.
          p.line_sigmas.offset_m = std::hypot(p.line_sigmas.offset_m, options_.radar_line_model_sigma_m);
          p.line_sigmas.angle_rad = std::hypot(p.line_sigmas.angle_rad, options_.radar_line_model_sigma_rad);
          p.gate_var_m2 += options_.radar_line_model_sigma_m * options_.radar_line_model_sigma_m;
        }
      }
      prepared.push_back(p);
    }
  }

  auto add_factor = [&](const PreparedObservation& p, LandmarkState& s) {
    if (!s.in_graph) Reactivate(s);
    if (s.kind == ObservationKind::kPoint) {
      graph_.AddPointObservation(node, s.id, p.a_node, p.covariance_in_node);
    } else {
      graph_.AddLineObservation(node, s.id, p.a_node, p.b_node, p.line_sigmas);
      const Eigen::Vector2d dir = LineDirection(s.value.x());
      s.extent_min_m = std::min({s.extent_min_m, dir.dot(p.a_map), dir.dot(p.b_map)});
      s.extent_max_m = std::max({s.extent_max_m, dir.dot(p.a_map), dir.dot(p.b_map)});
      UpdateGrid(s);
    }
    ++s.num_observations;
    s.last_seen = p.t;
    info_sum_[s.id] += 1.0 / (p.sigma_m * p.sigma_m);
  };

  // Identified observations (a barcode, a tag) go to the landmark of that identity; an
  // observation far from it is a misread and counts towards divergence.
  std::vector<int> unidentified;
  for (int k = 0; k < static_cast<int>(prepared.size()); ++k) {
    const PreparedObservation& p = prepared[k];
    if (!p.o->id.has_value() || p.o->kind != ObservationKind::kPoint) {
      unidentified.push_back(k);
      continue;
    }
    auto it = by_sensor_id_.find(*p.o->id);
    if (it == by_sensor_id_.end()) {
      const LandmarkStateId id = NewLandmark(*p.o, p.source, p.t, p.a_map, p.b_map);
      LandmarkState& s = landmarks_.at(id);
      graph_.AddPointObservation(node, id, p.a_node, p.covariance_in_node);
      ++s.num_observations;
      info_sum_[id] += 1.0 / (p.sigma_m * p.sigma_m);
      continue;
    }
    LandmarkState& s = landmarks_.at(it->second);
    Eigen::Vector2d reference = s.value;
    auto match = map_match_.find(s.id);
    if (match != map_match_.end()) reference = map_->SegmentOf(match->second).a;
    const double d = (p.a_map - reference).norm();
    if (d > options_.identified_outlier_distance_m + 3.0 * std::sqrt(p.gate_var_m2)) {
      ++summary_.identified_outliers;
      if (id_far_count_ == 0) far_since_ = p.t;
      ++id_far_count_;
      continue;
    }
    id_far_count_ = 0;
    add_factor(p, s);
    ++summary_.observations_associated;
  }

  // Unidentified: gated nearest-neighbour with the ambiguity test, points and lines apart.
  for (ObservationKind kind : {ObservationKind::kPoint, ObservationKind::kLine}) {
    std::vector<int> queries;
    for (int k : unidentified) {
      if (prepared[k].o->kind == kind) queries.push_back(k);
    }
    if (queries.empty()) continue;
    std::vector<CandidatePair> pairs;
    std::vector<LandmarkStateId> targets;
    std::vector<double> nearest_chi2(queries.size(), std::numeric_limits<double>::infinity());
    // Candidate states near any query (grid), in id order as the full scan would visit them.
    const LandmarkGrid& grid = kind == ObservationKind::kPoint ? point_grid_ : line_grid_;
    std::vector<LandmarkStateId> near;
    for (int k : queries) {
      const std::vector<LandmarkStateId> ids =
          grid.Query(prepared[k].a_map, prepared[k].b_map, options_.local_search_radius_m);
      near.insert(near.end(), ids.begin(), ids.end());
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    const double max_d2 = options_.local_search_radius_m * options_.local_search_radius_m;
    for (const LandmarkStateId id : near) {
      LandmarkState& s = landmarks_.at(id);
      if (s.kind != kind || s.sensor_id.has_value()) continue;
      // A landmark not seen for a while has drifted relative to the current pose.
      const double unseen_s = std::max(0.0, t_node - s.last_seen);
      const double lm_var = (info_sum_.count(id) ? 1.0 / info_sum_.at(id) : 1.0) +
                            std::pow(options_.local_gate_drift_mps * unseen_s, 2);
      bool any = false;
      for (int q = 0; q < static_cast<int>(queries.size()); ++q) {
        const PreparedObservation& p = prepared[queries[q]];
        if (!ClassesMatch(p.o->landmark_class, s.landmark_class)) continue;
        double chi2;
        if (kind == ObservationKind::kPoint) {
          if ((p.a_map - s.value).squaredNorm() > max_d2) continue;
          chi2 = PointChi2(p.a_map, p.gate_var_m2 * Eigen::Matrix2d::Identity(), s.value,
                           lm_var * Eigen::Matrix2d::Identity());
        } else {
          const auto [e0, e1] = LineExtentEndpoints(s);
          const Segment2 extent{e0, e1}, seen{p.a_map, p.b_map};
          const double d = std::min({extent.DistanceTo(seen.a), extent.DistanceTo(seen.b), seen.DistanceTo(extent.a),
                                     seen.DistanceTo(extent.b)});
          if (d * d > max_d2 && !SegmentsCross(extent, seen)) continue;
          chi2 = SegmentToLineChi2(seen, s, std::sqrt(p.gate_var_m2 + lm_var), options_.association);
        }
        nearest_chi2[q] = std::min(nearest_chi2[q], chi2);
        if (chi2 > options_.association.gate_chi2) continue;
        if (!any) {
          targets.push_back(id);
          any = true;
        }
        pairs.push_back({q, static_cast<int>(targets.size()) - 1, chi2});
      }
    }
    const auto decisions = Associate(static_cast<int>(queries.size()), pairs,
                                     /*exclusive_targets=*/kind == ObservationKind::kPoint, options_.association);
    for (int q = 0; q < static_cast<int>(queries.size()); ++q) {
      const PreparedObservation& p = prepared[queries[q]];
      switch (decisions[q].outcome) {
        case AssociationOutcome::kAssociated:
          add_factor(p, landmarks_.at(targets[decisions[q].b]));
          ++summary_.observations_associated;
          break;
        case AssociationOutcome::kAmbiguous:
          ++summary_.observations_ambiguous;
          break;
        case AssociationOutcome::kNoCandidate: {
          if (nearest_chi2[q] < options_.new_landmark_min_chi2) {
            ++summary_.observations_dropped;  // Too close to an existing landmark to be another one.
            break;
          }
          const LandmarkStateId id = NewLandmark(*p.o, p.source, p.t, p.a_map, p.b_map);
          LandmarkState& s = landmarks_.at(id);
          if (kind == ObservationKind::kPoint) {
            graph_.AddPointObservation(node, id, p.a_node, p.covariance_in_node);
          } else {
            graph_.AddLineObservation(node, id, p.a_node, p.b_node, p.line_sigmas);
          }
          ++s.num_observations;
          info_sum_[id] += 1.0 / (p.sigma_m * p.sigma_m);
          break;
        }
      }
    }
  }
}

void GraphLocalizer::AssociateToMap(Timestamp t, const Eigen::Matrix3d& pose_cov) {
  if (!map_) return;
  const double pose_var = 0.5 * pose_cov.topLeftCorner<2, 2>().trace();
  const double consensus_pose_var = std::clamp(pose_var, std::pow(options_.map_consensus_gate_min_sigma_m, 2),
                                               std::pow(options_.map_consensus_gate_max_sigma_m, 2));
  // Radar-first states (no class: any pole, tree or corner fits) go through the consensus;
  // lidar and camera states carry their class and centimetre precision, and are decided alone.
  auto by_consensus = [&](const LandmarkState& s) {
    return options_.map_consensus_enabled && s.first_source == MeasurementSource::kRadar && !s.landmark_class;
  };
  // The candidates of one kind: pairs that pass the individual gate (absolute pose uncertainty).
  struct KindCandidates {
    std::vector<LandmarkStateId> queries;
    std::vector<CandidatePair> pairs;
    std::vector<MapCandidate> target_geometry;  // Best segment per (query, map landmark).
    std::map<std::pair<int, int>, int> pair_index;
  };
  // A landmark line matches a map wall only where they overlap (a collinear wall beyond the
  // map segment's end is another wall, or an unmapped one) and run near parallel.
  AssociationOptions map_line_options = options_.association;
  map_line_options.line_extent_margin_m = options_.map_line_extent_margin_m;
  map_line_options.line_max_angle_rad = options_.map_line_max_angle_rad;
  AssociationOptions radar_map_line_options = map_line_options;
  radar_map_line_options.line_max_angle_rad = options_.radar_map_line_max_angle_rad;
  std::array<KindCandidates, 2> candidates;  // Decided alone.
  std::array<KindCandidates, 2> radar_candidates;  // Decided by the consensus.
  const std::array<ObservationKind, 2> kinds = {ObservationKind::kPoint, ObservationKind::kLine};
  for (int k = 0; k < 2; ++k) {
    const ObservationKind kind = kinds[k];
    for (const LandmarkStateId id : graph_.Landmarks()) {
      const LandmarkState& s = landmarks_.at(id);
      if (s.kind != kind || s.map_id.has_value() || s.sensor_id.has_value() ||
          s.num_observations < options_.min_observations_for_map) {
        continue;
      }
      const bool consensus = by_consensus(s);
      KindCandidates& kc = consensus ? radar_candidates[k] : candidates[k];
      const double lm_var = 1.0 / info_sum_.at(id) + (consensus ? consensus_pose_var : pose_var);
      const int q = static_cast<int>(kc.queries.size());
      kc.queries.push_back(id);
      Eigen::Vector2d center = s.value;
      double radius = options_.map_search_radius_m + 3.0 * std::sqrt(lm_var);
      if (kind == ObservationKind::kLine) {
        const auto [e0, e1] = LineExtentEndpoints(s);
        center = 0.5 * (e0 + e1);
        radius += 0.5 * (e1 - e0).norm();
      }
      const std::vector<MapCandidate> nearby = map_->Query(center, radius, MapClassesFor(s));
      std::vector<Segment2> nearby_segments;
      if (kind == ObservationKind::kLine) {
        for (const MapCandidate& c : nearby) nearby_segments.push_back(map_->SegmentOf(c));
      }
      for (const MapCandidate& c : nearby) {
        if (map_blacklist_.count({id, c.landmark_index})) continue;
        auto holder = map_holder_.find(c.landmark_index);
        if (kind == ObservationKind::kPoint && holder != map_holder_.end() && holder->second != id &&
            landmarks_.count(holder->second) && landmarks_.at(holder->second).in_graph) {
          continue;  // Held by a landmark state that is still in the window.
        }
        const double map_var = std::pow(map_->SigmaOf(c.landmark_index), 2) + std::pow(options_.map_model_sigma_m, 2);
        double chi2;
        if (kind == ObservationKind::kPoint) {
          chi2 = PointChi2(s.value, lm_var * Eigen::Matrix2d::Identity(), map_->SegmentOf(c).a,
                           map_var * Eigen::Matrix2d::Identity());
        } else {
          const Segment2 segment = map_->SegmentOf(c);
          const bool radar_line = s.first_source == MeasurementSource::kRadar && !s.landmark_class;
          chi2 = LineToMapSegmentChi2(s, segment, std::sqrt(lm_var + map_var),
                                      radar_line ? radar_map_line_options : map_line_options);
          if (radar_line && std::isfinite(chi2) && options_.radar_map_line_min_coverage > 0.0 &&
              LineCoverage(s, segment, nearby_segments, options_.map_line_extent_margin_m,
                           options_.map_line_chain_m) < options_.radar_map_line_min_coverage) {
            continue;
          }
        }
        if (!(chi2 <= options_.association.gate_chi2)) continue;
        // One pair per map landmark (the best of its segments).
        auto key = std::make_pair(q, c.landmark_index);
        auto it = kc.pair_index.find(key);
        if (it == kc.pair_index.end()) {
          kc.pair_index[key] = static_cast<int>(kc.pairs.size());
          kc.pairs.push_back({q, c.landmark_index, chi2});
          kc.target_geometry.push_back(c);
        } else if (chi2 < kc.pairs[it->second].chi2) {
          kc.pairs[it->second].chi2 = chi2;
          kc.target_geometry[it->second] = c;
        }
      }
    }
  }
  auto associate = [&](LandmarkStateId id, const MapCandidate& c, double chi2) {
    LandmarkState& s = landmarks_.at(id);
    s.map_id = map_->landmarks()[c.landmark_index].id;
    map_match_[s.id] = c;
    if (s.kind == ObservationKind::kPoint) map_holder_[c.landmark_index] = s.id;
    SetMapPriorFor(s, c);
    ++summary_.map_associations;
    RecordMapEvent(MapAssociationEvent::Kind::kAssociated, t, s, c, chi2);
  };

  // Decided alone: gate, runner-up margin, exclusivity (association.h).
  for (int k = 0; k < 2; ++k) {
    const KindCandidates& kc = candidates[k];
    const auto decisions = Associate(static_cast<int>(kc.queries.size()), kc.pairs,
                                     /*exclusive_targets=*/kinds[k] == ObservationKind::kPoint, options_.association);
    for (int q = 0; q < static_cast<int>(kc.queries.size()); ++q) {
      if (decisions[q].outcome == AssociationOutcome::kAmbiguous) ++summary_.map_ambiguous;
      if (decisions[q].outcome != AssociationOutcome::kAssociated) continue;
      associate(kc.queries[q], kc.target_geometry[kc.pair_index.at({q, decisions[q].b})], decisions[q].chi2);
    }
  }

  // Consensus (map_consensus.h): the new pairs and the recent associations (anchors) must agree
  // on one correction of the window. Queries are numbered points first, then lines, then anchors.
  std::vector<ConsensusPair> pairs;
  std::vector<std::pair<int, int>> origin;  // (kind, pair) of each non-anchor consensus pair.
  auto geometry_of = [&](const LandmarkState& s) {
    if (s.kind == ObservationKind::kPoint) return Segment2{s.value, s.value};
    const auto [e0, e1] = LineExtentEndpoints(s);
    return Segment2{e0, e1};
  };
  auto sigma_of = [&](LandmarkStateId id, int landmark_index) {
    return std::sqrt(1.0 / info_sum_.at(id) + std::pow(map_->SigmaOf(landmark_index), 2) +
                     std::pow(options_.map_model_sigma_m, 2));
  };
  const int num_point_queries = static_cast<int>(radar_candidates[0].queries.size());
  for (int k = 0; k < 2; ++k) {
    const KindCandidates& kc = radar_candidates[k];
    for (int j = 0; j < static_cast<int>(kc.pairs.size()); ++j) {
      const CandidatePair& cp = kc.pairs[j];
      const LandmarkStateId id = kc.queries[cp.a];
      const LandmarkState& s = landmarks_.at(id);
      ConsensusPair p;
      p.query = (k == 0 ? 0 : num_point_queries) + cp.a;
      p.target = cp.b;
      p.kind = s.kind;
      p.state_in_map = geometry_of(s);
      p.map_geometry = map_->SegmentOf(kc.target_geometry[j]);
      p.sigma_m = sigma_of(id, cp.b);
      p.gate_chi2 = cp.chi2;
      pairs.push_back(p);
      origin.emplace_back(k, j);
    }
  }
  if (pairs.empty()) return;
  int next_query = num_point_queries + static_cast<int>(radar_candidates[1].queries.size());
  for (const LandmarkStateId id : graph_.Landmarks()) {
    const LandmarkState& s = landmarks_.at(id);
    auto match = map_match_.find(id);
    if (match == map_match_.end() || !graph_.HasMapPrior(id) || s.sensor_id.has_value() ||
        t - s.last_seen > options_.map_consensus_anchor_window_s) {
      continue;
    }
    ConsensusPair p;
    p.query = next_query++;
    p.target = match->second.landmark_index;
    p.anchor = true;
    p.kind = s.kind;
    p.state_in_map = geometry_of(s);
    p.map_geometry = map_->SegmentOf(match->second);
    p.sigma_m = sigma_of(id, p.target);
    p.gate_chi2 = graph_.MapPriorChi2(id);
    pairs.push_back(p);
  }
  const double max_yaw_rad = std::clamp(3.0 * std::sqrt(std::max(0.0, pose_cov(2, 2))),
                                        options_.map_consensus_min_yaw_rad, options_.map_consensus_max_yaw_rad);
  const MapConsensus consensus = FindMapConsensus(pairs, max_yaw_rad, options_.map_consensus);
  if (consensus.outcome == MapConsensus::Outcome::kTooFewSupport) ++summary_.map_consensus_too_few;
  if (consensus.outcome == MapConsensus::Outcome::kAmbiguous) ++summary_.map_consensus_ambiguous;
  if (consensus.outcome != MapConsensus::Outcome::kAccepted) return;
  for (size_t n = 0; n < consensus.associated_pairs.size(); ++n) {
    const auto [k, j] = origin[consensus.associated_pairs[n]];
    const KindCandidates& kc = radar_candidates[k];
    associate(kc.queries[kc.pairs[j].a], kc.target_geometry[j], consensus.associated_chi2[n]);
  }
}

void GraphLocalizer::RecordMapEvent(MapAssociationEvent::Kind kind, Timestamp t, const LandmarkState& s,
                                    const MapCandidate& c, double chi2) {
  if (!options_.record_map_events) return;
  MapAssociationEvent e;
  e.kind = kind;
  e.t = t;
  e.state = s.id;
  e.state_kind = s.kind;
  e.map_id = map_->landmarks()[c.landmark_index].id;
  e.chi2 = chi2;
  e.num_observations = s.num_observations;
  if (s.kind == ObservationKind::kPoint) {
    e.state_in_map = Segment2{s.value, s.value};
  } else {
    const auto [e0, e1] = LineExtentEndpoints(s);
    e.state_in_map = Segment2{e0, e1};
  }
  e.map_geometry = map_->SegmentOf(c);
  e.T_map_node = graph_.Pose(*graph_.Newest());
  map_events_.push_back(e);
}

void GraphLocalizer::CheckMapConsistency(Timestamp t) {
  if (!map_) return;
  for (const LandmarkStateId id : graph_.Landmarks()) {
    LandmarkState& s = landmarks_.at(id);
    if (!graph_.HasMapPrior(id) || s.sensor_id.has_value()) continue;
    // The prior's chi2 uses the map sigma only; rescale to include the landmark's own spread.
    const MapCandidate& c = map_match_.at(id);
    const double map_var = std::pow(map_->SigmaOf(c.landmark_index), 2) + std::pow(options_.map_model_sigma_m, 2);
    const double chi2 = graph_.MapPriorChi2(id) * map_var / (map_var + 1.0 / info_sum_.at(id));
    if (chi2 <= options_.map_consistency_chi2) continue;
    RecordMapEvent(MapAssociationEvent::Kind::kRejectedInconsistent, t, s, c, chi2);
    graph_.RemoveMapPrior(id);
    map_blacklist_.insert({id, c.landmark_index});
    if (map_holder_.count(c.landmark_index) && map_holder_.at(c.landmark_index) == id) {
      map_holder_.erase(c.landmark_index);
    }
    map_match_.erase(id);
    s.map_id.reset();
    ++summary_.map_rejected_inconsistent;
  }
}

bool GraphLocalizer::MapSupports(Timestamp t, int rejected_now) const {
  if (!map_) return false;
  int agreeing = 0, disagreeing = rejected_now;
  for (const LandmarkStateId id : graph_.Landmarks()) {
    const LandmarkState& s = landmarks_.at(id);
    if (!graph_.HasMapPrior(id) || s.sensor_id.has_value() || t - s.last_seen > options_.map_support_window_s) {
      continue;
    }
    const MapCandidate& c = map_match_.at(id);
    const double map_var = std::pow(map_->SigmaOf(c.landmark_index), 2) + std::pow(options_.map_model_sigma_m, 2);
    const double chi2 = graph_.MapPriorChi2(id) * map_var / (map_var + 1.0 / info_sum_.at(id));
    (chi2 <= options_.map_support_chi2 ? agreeing : disagreeing)++;
  }
  // A drifting estimate keeps a few landmarks that still fit: the agreeing ones must dominate.
  return agreeing >= options_.map_support_min_landmarks && agreeing >= options_.map_support_ratio * disagreeing;
}

void GraphLocalizer::RefreshLandmarkStates() {
  for (const LandmarkStateId id : graph_.Landmarks()) {
    LandmarkState& s = landmarks_.at(id);
    const Eigen::Vector2d v = graph_.Landmark(id);
    if (s.kind == ObservationKind::kLine) {
      // Keep the extent's end points fixed in m while (theta, d) move.
      const auto [e0, e1] = LineExtentEndpoints(s);
      s.value = Eigen::Vector2d(WrapAngle(v.x()), v.y());
      const Eigen::Vector2d dir = LineDirection(s.value.x());
      s.extent_min_m = std::min(dir.dot(e0), dir.dot(e1));
      s.extent_max_m = std::max(dir.dot(e0), dir.dot(e1));
      auto match = map_match_.find(id);
      if (match != map_match_.end() && graph_.HasMapPrior(id)) SetMapPriorFor(s, match->second);
    } else {
      s.value = v;
    }
    UpdateGrid(s);
    s.covariance = Eigen::Matrix2d::Identity() / info_sum_.at(id);
  }
}

void GraphLocalizer::OnLandmarksLeft(const std::vector<LandmarkStateId>& ids) {
  for (const LandmarkStateId id : ids) {
    auto it = landmarks_.find(id);
    if (it == landmarks_.end()) continue;
    LandmarkState& s = it->second;
    s.in_graph = false;
    if (s.num_observations < options_.confirm_observations && !s.map_id.has_value() && !s.sensor_id.has_value()) {
      EraseLandmark(id);
      ++summary_.landmarks_forgotten;
    }
  }
}

std::vector<LandmarkState> GraphLocalizer::Landmarks() const {
  std::vector<LandmarkState> out;
  for (const auto& [id, s] : landmarks_) {
    if (s.num_observations >= options_.confirm_observations || s.map_id.has_value()) out.push_back(s);
  }
  return out;
}

}  // namespace rl::slam
