#include "localizer/app/run_observations.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include <Eigen/Eigenvalues>

#include "localizer/client/observation_uploader.h"
#include "mapdb/landmark_proto.h"

namespace rl::app {
namespace {

constexpr double kCellM = 20.0;             // Grid cell of the view and occlusion queries.
constexpr double kTargetClearanceM = 0.5;   // A wall ending at the target (its corner) hides nothing.
constexpr double kMinVariance_m2 = 0.02 * 0.02;  // Floor: the server needs positive definite.
constexpr double kMaxVariance_m2 = 10.0 * 10.0;  // Above 10 m sigma a state is no evidence.

bool IsPointClass(LandmarkClass c) {
  return c == LandmarkClass::kPole || c == LandmarkClass::kTree || c == LandmarkClass::kCorner;
}

// Map classes that block a sensor's line of sight (building walls included).
bool IsOccluderClass(LandmarkClass c) {
  return c == LandmarkClass::kWall || c == LandmarkClass::kFence || c == LandmarkClass::kGuardrail;
}

// Whether segments a-b and c-d cross (proper intersection or touching).
bool SegmentsCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const Eigen::Vector2d r = b - a, s = d - c;
  const double denom = cross(r, s);
  if (std::abs(denom) < 1e-12) return false;  // Parallel: a grazing wall hides nothing here.
  const double t = cross(c - a, s) / denom;
  const double u = cross(c - a, r) / denom;
  return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

void SetCovariance(const Eigen::Matrix2d& c, proto::v1::Covariance2* out) {
  out->set_ee_m2(c(0, 0) + kMinVariance_m2);
  out->set_en_m2(0.5 * (c(0, 1) + c(1, 0)));
  out->set_nn_m2(c(1, 1) + kMinVariance_m2);
}

bool AddWgs84(const Projection& projection, const Eigen::Vector2d& p_m,
              google::protobuf::RepeatedPtrField<proto::v1::LatLon>* out) {
  const auto ll = projection.Inverse(p_m);
  if (!ll.ok()) return false;
  proto::v1::LatLon* q = out->Add();
  q->set_lat_deg(ll->lat_deg);
  q->set_lon_deg(ll->lon_deg);
  return true;
}

// Geometry (frame m) and east/north covariance of a landmark state. Lines (theta, d): the
// perpendicular error at along-line position s is e = s dtheta - dd, so
// var = s^2 C_tt - 2 s C_td + C_dd at the extent's middle; along the line the extent is only
// what was seen, so it gets the same sigma (the merge does not fuse linear landmarks).
bool StateGeometry(const slam::LandmarkState& s, std::vector<Eigen::Vector2d>* points,
                   Eigen::Matrix2d* covariance) {
  if (s.kind == ObservationKind::kPoint) {
    *points = {s.value};
    *covariance = s.covariance;
    return s.value.allFinite() && s.covariance.allFinite() &&
           s.covariance.diagonal().maxCoeff() <= kMaxVariance_m2;
  }
  if (s.extent_max_m - s.extent_min_m < 0.5) return false;
  const auto [a, b] = slam::LineExtentEndpoints(s);
  *points = {a, b};
  const double mid = 0.5 * (s.extent_min_m + s.extent_max_m);
  const Eigen::Matrix2d& c = s.covariance;
  const double var_perp = std::max(0.0, mid * mid * c(0, 0) - 2.0 * mid * c(0, 1) + c(1, 1));
  const Eigen::Vector2d n = slam::LineNormal(s.value.x()), t = slam::LineDirection(s.value.x());
  *covariance = var_perp * (n * n.transpose() + t * t.transpose());
  return a.allFinite() && b.allFinite() && covariance->allFinite() && var_perp <= kMaxVariance_m2;
}

}  // namespace

Status ObservationReportOptions::Validate() const {
  if (vehicle_id.empty() || drive_id.empty()) {
    return InvalidArgumentError("observation reports need a vehicle id and a drive id");
  }
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(batch_interval_s) || !positive(view_sample_interval_s) || !positive(pass_gap_s) ||
      !(settle_s >= 0.0) || !(seen_radius_m >= 0.0) || !positive(max_pose_sigma_m) || !positive(range_fraction) ||
      range_fraction > 1.0 || !(fov_margin_rad >= 0.0) || !(min_range_m >= 0.0) ||
      !(lidar_detections_per_s >= 0.0) || !(radar_detections_per_s >= 0.0) ||
      !positive(free_space_window_s) || !(free_space_beyond_m >= 0.0) || !(free_space_point_tolerance_m >= 0.0) ||
      !std::isfinite(unix_offset_s) || min_candidate_observations < 1 || !(map_model_sigma_m >= 0.0) ||
      !positive(map_default_sigma_m)) {
    return InvalidArgumentError("observation report options out of range");
  }
  return Status::Ok();
}

std::vector<ViewSensor> ViewSensorsOf(const DriveInfo& info, bool use_radar, bool use_lidar) {
  std::vector<ViewSensor> out;
  for (const SensorInfo& s : info.sensors) {
    if (!s.max_range_m || !(*s.max_range_m > 0.0)) continue;
    ViewSensor v;
    v.T_vehicle_sensor = s.T_vehicle_sensor;
    v.max_range_m = *s.max_range_m;
    if (s.type == SensorType::kLidar && use_lidar) {
      v.lidar = true;
      v.fov_rad = s.fov_rad.value_or(2.0 * M_PI);
    } else if (s.type == SensorType::kRadar && use_radar && s.fov_rad) {
      v.fov_rad = *s.fov_rad;
    } else {
      continue;
    }
    out.push_back(v);
  }
  return out;
}

ObservationReporter::ObservationReporter(ObservationReportOptions options, const Projection& projection,
                                         std::vector<ViewSensor> sensors,
                                         std::function<int64_t(const std::string&)> revision_of)
    : options_(std::move(options)),
      projection_(projection),
      sensors_(std::move(sensors)),
      revision_of_(std::move(revision_of)) {}

std::pair<int64_t, int64_t> ObservationReporter::CellOf(const Eigen::Vector2d& p) const {
  return {static_cast<int64_t>(std::floor(p.x() / kCellM)), static_cast<int64_t>(std::floor(p.y() / kCellM))};
}

void ObservationReporter::SetMap(const std::vector<LocalMapLandmark>& map) {
  // Indices are stable across SetMap calls (HttpRunMap appends), so passes_ stay valid.
  map_ = map;
  map_index_of_.clear();
  for (size_t i = 0; i < map_.size(); ++i) map_index_of_[map_[i].id] = static_cast<int>(i);
  grid_.clear();
  occluder_segments_.clear();
  for (size_t i = 0; i < map_.size(); ++i) {
    const LocalMapLandmark& l = map_[i];
    if (IsPointClass(l.landmark_class) && l.points_m.size() == 1) {
      grid_[CellOf(l.points_m[0])].points.push_back(static_cast<int>(i));
    } else if (IsOccluderClass(l.landmark_class)) {
      for (size_t k = 0; k + 1 < l.points_m.size(); ++k) {
        const Eigen::Vector2d a = l.points_m[k], b = l.points_m[k + 1];
        const int segment = static_cast<int>(occluder_segments_.size());
        occluder_segments_.push_back({a, b});
        // Every cell the segment's bounding box meets (walls are short compared with cells).
        const auto [x0, y0] = CellOf(a.cwiseMin(b));
        const auto [x1, y1] = CellOf(a.cwiseMax(b));
        for (int64_t x = x0; x <= x1; ++x) {
          for (int64_t y = y0; y <= y1; ++y) grid_[{x, y}].occluders.push_back(segment);
        }
      }
    }
  }
}

bool ObservationReporter::Occluded(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const {
  const auto [x0, y0] = CellOf(from.cwiseMin(to));
  const auto [x1, y1] = CellOf(from.cwiseMax(to));
  const Eigen::Vector2d dir = (to - from).normalized();
  const Eigen::Vector2d end = to - kTargetClearanceM * dir;  // Stop short of the target itself.
  for (int64_t x = x0; x <= x1; ++x) {
    for (int64_t y = y0; y <= y1; ++y) {
      const auto cell = grid_.find({x, y});
      if (cell == grid_.end()) continue;
      for (const int k : cell->second.occluders) {
        const auto& [a, b] = occluder_segments_[k];
        if (DistanceToSegment(to, a, b) < kTargetClearanceM) continue;  // The target's own wall.
        if (SegmentsCross(from, end, a, b)) return true;
      }
    }
  }
  return false;
}

bool ObservationReporter::SeenThrough(const Eigen::Vector2d& origin, const Eigen::Vector2d& target,
                                      bool lidar) const {
  const Eigen::Vector2d ray = target - origin;
  const double range_m = ray.norm();
  if (!(range_m > 0.0)) return false;
  const Eigen::Vector2d dir = ray / range_m;
  const Eigen::Vector2d normal(-dir.y(), dir.x());
  const double min_along_m = range_m + options_.free_space_beyond_m;
  for (const ObservedSurface& s : surfaces_) {
    if (s.lidar != lidar) continue;
    const Eigen::Vector2d a = s.a_m - origin, b = s.b_m - origin;
    const double na = normal.dot(a), nb = normal.dot(b);
    if ((s.a_m - s.b_m).squaredNorm() < 1e-12) {
      // A point: on the line of sight (within the tolerance), beyond the landmark.
      if (std::abs(na) <= options_.free_space_point_tolerance_m && dir.dot(a) >= min_along_m) return true;
      continue;
    }
    // A segment: where it crosses the line of sight (the ray extended past the landmark).
    if ((na > 0.0 && nb > 0.0) || (na < 0.0 && nb < 0.0) || na == nb) continue;
    const double f = na / (na - nb);
    if (dir.dot(a + f * (b - a)) >= min_along_m) return true;
  }
  return false;
}

void ObservationReporter::AddObservedSurfaces(double t_s, const SE2& T_map_vehicle,
                                              const std::vector<SurfaceInVehicle>& surfaces, bool lidar) {
  while (!surfaces_.empty() && surfaces_.front().t_s < t_s - options_.free_space_window_s) surfaces_.pop_front();
  for (const SurfaceInVehicle& v : surfaces) {
    const Eigen::Vector2d a = T_map_vehicle * v.a, b = T_map_vehicle * v.b;
    if (a.allFinite() && b.allFinite()) surfaces_.push_back({t_s, a, b, lidar});
  }
}

void ObservationReporter::CheckView(double t_s, const SE2& T_map_vehicle) {
  ++counts_.view_samples;
  while (!surfaces_.empty() && surfaces_.front().t_s < t_s - options_.free_space_window_s) surfaces_.pop_front();
  const double dt = options_.view_sample_interval_s;
  std::map<int, double> expected;  // Landmark index -> expected detections at this pose.
  for (const ViewSensor& sensor : sensors_) {
    const SE2 T_map_sensor = T_map_vehicle * sensor.T_vehicle_sensor;
    const SE2 T_sensor_map = T_map_sensor.Inverse();
    const double range_m = options_.range_fraction * sensor.max_range_m;
    const double half_fov = 0.5 * sensor.fov_rad - options_.fov_margin_rad;
    const Eigen::Vector2d origin = T_map_sensor.translation();
    const auto [x0, y0] = CellOf(origin - Eigen::Vector2d::Constant(range_m));
    const auto [x1, y1] = CellOf(origin + Eigen::Vector2d::Constant(range_m));
    const double rate = sensor.lidar ? options_.lidar_detections_per_s : options_.radar_detections_per_s;
    for (int64_t x = x0; x <= x1; ++x) {
      for (int64_t y = y0; y <= y1; ++y) {
        const auto cell = grid_.find({x, y});
        if (cell == grid_.end()) continue;
        for (const int i : cell->second.points) {
          const Eigen::Vector2d p_sensor = T_sensor_map * map_[i].points_m[0];
          const double r = p_sensor.norm();
          if (r < options_.min_range_m || r > range_m) continue;
          if (sensor.fov_rad < 2.0 * M_PI && std::abs(std::atan2(p_sensor.y(), p_sensor.x())) > half_fov) continue;
          if (Occluded(origin, map_[i].points_m[0])) continue;
          if (options_.require_free_space && !SeenThrough(origin, map_[i].points_m[0], sensor.lidar)) {
            ++counts_.views_without_free_space;
            continue;
          }
          // Radars overlap: a landmark in view of two radars is not twice as likely detected.
          double& e = expected[i];
          e = std::max(e, rate * dt);
        }
      }
    }
  }
  for (const auto& [i, e] : expected) {
    Pass& pass = passes_[i];
    if (pass.num_passes == 0 || t_s - pass.last_in_view_s > options_.pass_gap_s) {
      if (pass.num_passes == 0) pass.first_in_view_s = t_s;
      ++pass.num_passes;
    }
    pass.last_in_view_s = t_s;
    pass.expected_detections += e;
  }
}

void ObservationReporter::AddPose(double t_s, const SE2& T_map_vehicle, const Eigen::Matrix3d& covariance) {
  if (!have_window_start_) {
    window_start_s_ = t_s;
    have_window_start_ = true;
  }
  // The tolerance keeps a pose stream at exactly the sample interval from skipping samples.
  if (t_s - last_view_t_s_ < options_.view_sample_interval_s - 1e-6) return;
  last_view_t_s_ = t_s;
  if (!covariance.allFinite()) return;
  pose_cov_sum_ += covariance;
  ++pose_cov_count_;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance.topLeftCorner<2, 2>());
  const double sigma_m = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
  if (sigma_m <= options_.max_pose_sigma_m && !sensors_.empty()) CheckView(t_s, T_map_vehicle);
}

bool ObservationReporter::AddAssociated(const slam::LandmarkState& s, int num_detections,
                                        proto::v1::ObservationBatch* b) {
  std::vector<Eigen::Vector2d> points;
  Eigen::Matrix2d cov;
  if (!StateGeometry(s, &points, &cov) || num_detections < 1) return false;
  char* end = nullptr;
  const long long id = std::strtoll(s.map_id->c_str(), &end, 10);
  if (end == s.map_id->c_str() || *end != '\0' || id <= 0) return false;  // Not a map-service id.
  proto::v1::AssociatedObservation a;
  a.set_landmark_id(id);
  a.set_map_revision(revision_of_ ? revision_of_(*s.map_id) : 0);
  if (s.kind == ObservationKind::kPoint) points = {WithoutMapPrior(s)};
  for (const auto& p : points) {
    if (!AddWgs84(projection_, p, a.mutable_estimated_geometry_wgs84())) return false;
  }
  SetCovariance(cov, a.mutable_covariance());
  a.set_num_detections(num_detections);
  a.set_first_seen_unix_s(s.first_seen.seconds + options_.unix_offset_s);
  a.set_last_seen_unix_s(s.last_seen.seconds + options_.unix_offset_s);
  *b->add_associated() = std::move(a);
  return true;
}

// The localizer's estimate of an associated point is the fusion of its observations (information
// Lambda_obs = covariance^-1: the state's covariance counts the observations only) with the map
// prior (x_map, lambda_map I): x_post = (Lambda_obs + lambda_map I)^-1 (Lambda_obs x_obs +
// lambda_map x_map). Solved for the observations' estimate:
//   x_obs = x_post + lambda_map Lambda_obs^-1 (x_post - x_map).
// First order: it leaves out the coupling through the poses (which the map also pulls) and the
// robust loss on the prior (which weakens it at large residuals); lines are reported as held.
Eigen::Vector2d ObservationReporter::WithoutMapPrior(const slam::LandmarkState& s) {
  if (!options_.remove_map_prior || !s.map_id) return s.value;
  const auto it = map_index_of_.find(*s.map_id);
  if (it == map_index_of_.end() || map_[it->second].points_m.size() != 1) return s.value;
  const LocalMapLandmark& l = map_[it->second];
  const double sigma_map_m = std::hypot(l.sigma_m && *l.sigma_m > 0.0 ? *l.sigma_m : options_.map_default_sigma_m,
                                        options_.map_model_sigma_m);
  const double lambda_map = 1.0 / (sigma_map_m * sigma_map_m);
  if (!std::isfinite(lambda_map) || s.covariance.determinant() <= 0.0) return s.value;
  const Eigen::Vector2d x_obs = s.value + lambda_map * s.covariance * (s.value - l.points_m[0]);
  if (!x_obs.allFinite()) return s.value;
  ++counts_.map_prior_removed;
  return x_obs;
}

bool ObservationReporter::AddCandidate(const slam::LandmarkState& s, proto::v1::ObservationBatch* b) {
  if (s.num_observations < options_.min_candidate_observations) return false;
  if (!s.landmark_class && !options_.report_unclassified_candidates) return false;
  std::vector<Eigen::Vector2d> points;
  Eigen::Matrix2d cov;
  if (!StateGeometry(s, &points, &cov)) return false;
  proto::v1::LandmarkCandidate c;
  c.set_candidate_id("slam-" + std::to_string(s.id));
  if (s.landmark_class) {
    // Lidar and camera states carry their class.
    c.set_landmark_class(mapdb::ToProto(*s.landmark_class));
  } else {
    // A radar feature: a point (pole, tree or corner, the merge resolves which) or a wall-like
    // line (paper Sec. III: radar point and line features).
    c.set_kind(s.kind == ObservationKind::kLine ? proto::v1::CANDIDATE_KIND_LINE
                                                 : proto::v1::CANDIDATE_KIND_POINT);
    ++counts_.candidates_without_class;
  }
  for (const auto& p : points) {
    if (!AddWgs84(projection_, p, c.mutable_geometry_wgs84())) return false;
  }
  SetCovariance(cov, c.mutable_covariance());
  c.set_num_detections(s.num_observations);
  c.set_first_seen_unix_s(s.first_seen.seconds + options_.unix_offset_s);
  *b->add_candidates() = std::move(c);
  return true;
}

void ObservationReporter::AddDetections(const SE2& T_map_vehicle,
                                        const std::vector<Eigen::Vector2d>& points_in_vehicle) {
  for (const Eigen::Vector2d& p : points_in_vehicle) MarkSeenNear(T_map_vehicle * p);
}

void ObservationReporter::MarkSeenNear(const Eigen::Vector2d& p_m) {
  if (!p_m.allFinite()) return;
  const double r = options_.seen_radius_m;
  const auto [x0, y0] = CellOf(p_m - Eigen::Vector2d::Constant(r));
  const auto [x1, y1] = CellOf(p_m + Eigen::Vector2d::Constant(r));
  for (int64_t x = x0; x <= x1; ++x) {
    for (int64_t y = y0; y <= y1; ++y) {
      const auto cell = grid_.find({x, y});
      if (cell == grid_.end()) continue;
      for (const int i : cell->second.points) {
        if ((map_[i].points_m[0] - p_m).norm() <= r) seen_near_state_.insert(i);
      }
    }
  }
}

std::vector<proto::v1::ObservationBatch> ObservationReporter::Collect(
    double t_s, const std::vector<slam::LandmarkState>& states, int64_t map_revision, bool final) {
  std::vector<proto::v1::ObservationBatch> out;
  if (!have_window_start_ || (!final && t_s - window_start_s_ < options_.batch_interval_s)) return out;
  const double settled_before = final ? std::numeric_limits<double>::infinity() : t_s - options_.settle_s;

  proto::v1::ObservationBatch b;
  b.set_batch_id(client::MakeBatchId(options_.vehicle_id, options_.drive_id, window_index_));
  b.set_vehicle_id(options_.vehicle_id);
  b.set_drive_id(options_.drive_id);
  b.set_start_unix_s(window_start_s_ + options_.unix_offset_s);
  b.set_end_unix_s(std::max(t_s, window_start_s_) + options_.unix_offset_s);
  b.set_map_revision(std::max<int64_t>(0, map_revision));
  if (pose_cov_count_ > 0) {
    const Eigen::Matrix3d mean = pose_cov_sum_ / pose_cov_count_;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) b.add_pose_covariance(0.5 * (mean(r, c) + mean(c, r)));
    }
  }

  // States: associated map landmarks and new-landmark candidates, once each.
  for (const slam::LandmarkState& s : states) {
    if (s.map_id) associated_map_ids_.insert(*s.map_id);
    if (s.kind == ObservationKind::kPoint) MarkSeenNear(s.value);
    if (s.last_seen.seconds >= settled_before) continue;
    if (s.map_id && options_.report_each_visit) {
      int& reported = reported_detections_[s.id];
      if (s.num_observations > reported && AddAssociated(s, s.num_observations - reported, &b)) {
        reported = s.num_observations;
      }
      continue;
    }
    if (reported_.count(s.id)) continue;
    const bool added = s.map_id ? AddAssociated(s, s.num_observations, &b) : AddCandidate(s, &b);
    // A state too young for a candidate may still grow; everything else is decided.
    if (added || s.map_id || s.num_observations >= options_.min_candidate_observations || final) {
      reported_.insert(s.id);
    }
  }
  // Negative evidence: passes that ended, for map landmarks nothing was associated to.
  for (auto it = passes_.begin(); it != passes_.end();) {
    const Pass& pass = it->second;
    if (pass.last_in_view_s >= settled_before) {
      ++it;
      continue;
    }
    const LocalMapLandmark& l = map_[it->first];
    char* end = nullptr;
    const long long id = std::strtoll(l.id.c_str(), &end, 10);
    const bool detected = associated_map_ids_.count(l.id) > 0 || seen_near_state_.count(it->first) > 0;
    if (!detected && end != l.id.c_str() && *end == '\0' && id > 0 && pass.expected_detections > 0.0) {
      proto::v1::NegativeEvidence* n = b.add_negative();
      n->set_landmark_id(id);
      n->set_num_passes(pass.num_passes);
      n->set_expected_detections(std::min(1e6, pass.expected_detections));
      n->set_last_checked_unix_s(pass.last_in_view_s + options_.unix_offset_s);
    }
    it = passes_.erase(it);
  }

  const int items = b.associated_size() + b.candidates_size() + b.negative_size();
  if (items > 0) {
    counts_.batches += 1;
    counts_.associated += b.associated_size();
    counts_.candidates += b.candidates_size();
    counts_.negative += b.negative_size();
    out.push_back(std::move(b));
  }
  ++window_index_;  // Batch ids follow the windows, so a re-run of a drive names them alike.
  window_start_s_ = t_s;
  pose_cov_sum_.setZero();
  pose_cov_count_ = 0;
  return out;
}

}  // namespace rl::app
