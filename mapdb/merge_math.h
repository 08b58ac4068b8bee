#pragma once

// The estimators of the fleet merge (mapdb/README.md, "Fleet merge"): robust fusion of point
// observations in information form, and the log-odds persistence of a landmark under negative
// evidence. Pure functions: no database, no clock.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/geodesy.h"
#include "common/landmark_class.h"

namespace rl::mapdb {

// A local east/north frame (metres) tangent at `origin`, on the WGS84 semi-major-axis sphere:
// the scale error is below 1e-5 within 1 km, i.e. < 1 mm over the few metres a merge spans.
class LocalEnFrame {
 public:
  explicit LocalEnFrame(const LatLon& origin);
  Eigen::Vector2d ToEn(const LatLon& p) const;
  LatLon ToLatLon(const Eigen::Vector2d& en_m) const;

 private:
  LatLon origin_;
  double m_per_deg_lat_;
  double m_per_deg_lon_;
};

struct PointObservation {
  Eigen::Vector2d z_en_m;    // Observed position in a LocalEnFrame.
  Eigen::Matrix2d cov_en_m2; // Its covariance (observation + pose).
};

enum class RobustLoss { kNone, kHuber, kCauchy };

struct FusionOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  // Scale of the loss on the Mahalanobis residual r (1-sigma units). 2.3849 gives Cauchy 95 %
  // efficiency under Gaussian noise; Huber's usual 1.345.
  double scale = 2.3849;
  int max_iterations = 30;
  double tolerance_m = 1e-6;
  // An observation whose final residual r^2 exceeds this is an outlier (chi-square 2 dof,
  // 99.9 %: 13.82). Outliers get weight 0 in the returned covariance and the inlier count.
  double gate_chi2 = 13.82;
};

struct FusionResult {
  Eigen::Vector2d mean_en_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_en_m2 = Eigen::Matrix2d::Identity();
  std::vector<double> weights;   // Final IRLS weight per observation (0 for gated outliers).
  int inliers = 0;
  int iterations = 0;
};

// Iteratively reweighted least squares in information form:
//   Lambda = Lambda_prior + sum_i w_i C_i^-1,  eta = Lambda_prior x_prior + sum_i w_i C_i^-1 z_i,
//   x = Lambda^-1 eta,
// with w_i = rho'(r_i)/r_i of the robust loss on r_i = ||z_i - x||_{C_i} (Huber 1964; Zhang
// 1997, "Parameter estimation techniques: a tutorial with application to conic fitting"). The
// prior (the map's position and covariance), when given, enters unweighted. Starts at the
// component-wise median of the observations, so a redescending loss (Cauchy) discards gross
// outliers. The returned covariance is Lambda^-1 over the gated inliers. Needs >= 1 observation.
FusionResult FusePoints(const std::vector<PointObservation>& observations,
                        const std::optional<PointObservation>& prior,
                        const FusionOptions& options = {});

// Squared Mahalanobis distance between two uncertain points (covariances add).
double MahalanobisSquared(const Eigen::Vector2d& a, const Eigen::Matrix2d& cov_a,
                          const Eigen::Vector2d& b, const Eigen::Matrix2d& cov_b);

// One negative evidence record: the landmark was in view (range, field of view, not occluded
// by the vehicle's own model) and `expected_detections` detections were predicted but none
// made.
struct MissRecord {
  std::string drive_id;
  double time_unix_s = 0.0;
  double expected_detections = 0.0;
};

struct PersistenceOptions {
  // P(landmark still there) right after it was last seen.
  double prior_existence = 0.95;
  // Mean lifetime of a landmark (exponential survival, Rosen et al. 2016): the prior decays
  // with the time since the last sighting. Street furniture lives years.
  double mean_lifetime_s = 5.0 * 365.0 * 86400.0;
  // P(no detection | landmark absent): 1 - false-alarm rate of an association at its place.
  double miss_given_absent = 0.99;
  // Largest log-odds decrease one drive can cause: a drive's misses are correlated (the same
  // parked truck hides a pole on every pass), so a drive counts as one verdict "missed", worth
  // at most log(P(verdict | absent) / P(verdict | present)) = -log(q) for q the share of present
  // landmarks a whole drive misses. The fleet experiment measured q = 0.7-1.5 % (landmark-drive
  // pairs of present poles, trees and corners with misses and no sighting; 31 of 36 of gone
  // ones; mapdb/MERGE.md): 3.5 assumes q = 3 %. It sets the drives a retirement needs:
  // ceil((logit(prior_existence) - logit(retire threshold)) / cap) = ceil(5.89 / 3.5) = 2 with
  // strong misses (more when the misses were weakly predicted), and one drive alone never
  // (3.5 < 5.89). 2.0 (q = 13 %) needs 3 drives.
  double max_drop_per_drive = 3.5;
};

struct PersistenceResult {
  double log_odds = 0.0;          // Of "the landmark still exists".
  double p_exists = 1.0;
  int negative_drives = 0;        // Distinct drives with misses after the last sighting.
  double unseen_span_s = 0.0;     // From the first to the last miss after the last sighting.
};

// Log-odds persistence filter (binary Bayes filter as in occupancy mapping, Thrun et al.,
// "Probabilistic Robotics" 2005, ch. 4.2; with the survival prior of Rosen, Mason, Leonard,
// "Towards lifelong feature-based mapping in semi-static environments", ICRA 2016):
//   l = logit(p0 * exp(-(t - t_seen) / lifetime)) + sum_drives max(-cap, sum_misses log(
//       P(miss | present) / P(miss | absent))),  P(miss | present) = exp(-expected_detections)
// (zero detections of a Poisson count). Only misses after `last_seen_unix_s` count: a sighting
// resets the filter.
PersistenceResult EvaluatePersistence(double last_seen_unix_s,
                                      const std::vector<MissRecord>& misses,
                                      const PersistenceOptions& options = {});

// Clusters of points of one class: leader clustering with a running mean, then a merge pass of
// clusters whose means are within `radius_m`. Returns the member indices of each cluster.
std::vector<std::vector<int>> ClusterPoints(const std::vector<Eigen::Vector2d>& points_en_m,
                                            double radius_m);

// The map around a point candidate of unknown class (a radar point feature), in a LocalEnFrame.
struct PointClassContext {
  std::vector<Eigen::Vector2d> wall_vertices_en_m;  // Vertices of the mapped walls near it.
  // Mapped poles and trees near it (other classes are ignored).
  std::vector<std::pair<LandmarkClass, Eigen::Vector2d>> points_en_m;
};

struct PointClassInference {
  std::optional<LandmarkClass> landmark_class;  // nullopt: the map does not suggest one.
  std::string reason;                           // Why, for the reviewer ("at a wall vertex 0.21 m").
};

// The class the map suggests for an unclassified point landmark at `p_en_m`: a building corner
// when a vertex of a mapped wall lies within corner_vertex_radius_m (radar sees building corners
// as strong point reflectors; paper Sec. III), else the more frequent of pole and tree among the
// mapped ones within context_radius_m (street furniture comes in rows of one kind), else none
// (also on a tie). A guess from the surroundings: the additions it feeds wait for review.
PointClassInference InferPointClassFromMap(const Eigen::Vector2d& p_en_m,
                                           const PointClassContext& context,
                                           double corner_vertex_radius_m, double context_radius_m);

}  // namespace rl::mapdb
