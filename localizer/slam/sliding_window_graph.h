#pragma once

// The sliding-window factor graph of paper Eq. (1) on Ceres: vehicle poses x^p of the last P
// nodes, landmark states x^l, and the factors between them (odometry, global position, point
// and line observations, map priors F^map of Eq. 2, and the marginal prior of everything that
// left the window). Owns the ceres::Problem; the localizer decides what goes in.
//
// Poses leaving the window are marginalised (Schur complement, marginalization.h) together
// with the landmarks that only they observe; the prior they leave keeps their information.

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "common/se2.h"
#include "common/segment.h"
#include "common/status.h"
#include "common/time.h"
#include "localizer/slam/factors.h"
#include "localizer/slam/marginalization.h"
#include "localizer/slam/node_slab.h"
#include "localizer/slam/slam_types.h"

namespace rl::slam {

struct SlidingWindowOptions {
  int max_poses = 40;                 // P. Longer: more smoothing and latency-free re-linearisation, more time.
  int max_iterations = 8;             // Per update; warm-started, so few are needed.
  // Relative cost change that ends a solve. 1e-4 halves the iterations of 1e-6 on the city
  // drives (most solves ran into max_iterations) with the same accuracy (slam README).
  double function_tolerance = 1e-4;
  // Robust kernels (scale in units of the residual's sigma). Observations: Huber (efficient
  // for inliers, linear beyond); GNSS and map priors: Cauchy (multipath and wrong associations
  // are gross errors).
  double observation_huber_scale = 2.0;
  double gnss_cauchy_scale = 2.0;
  double map_cauchy_scale = 2.0;
  // DENSE_SCHUR eliminates the landmarks (2x2 blocks, each tied only to poses) and factorises
  // the dense reduced system of the poses and of the landmarks a marginal prior ties to them:
  // 2x faster than SPARSE_NORMAL_CHOLESKY on a 40-pose window with lidar (the supernodal
  // factorisation of the whole system dominated), and single-threaded. SPARSE_SCHUR suits
  // windows of hundreds of poses; any other Ceres solver works.
  ceres::LinearSolverType linear_solver = ceres::DENSE_SCHUR;
  // Marginalisation: an observation from the leaving pose of a landmark with a map prior that
  // keeps at least this many observations in the window is dropped, not marginalised, so the
  // marginal prior ties fewer landmarks to the poses (0: all marginalised, the exact Schur
  // complement). Landmarks without a map prior are always marginalised: in mapping mode and
  // through a jump their old observations are the information that holds the trajectory.
  int marginal_drop_min_observations = 3;
  Status Validate() const;
};

using NodeId = int64_t;

struct SolveReport {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool converged = false;
};

class SlidingWindowGraph {
 public:
  explicit SlidingWindowGraph(const SlidingWindowOptions& options = {});
  ~SlidingWindowGraph();
  SlidingWindowGraph(const SlidingWindowGraph&) = delete;
  SlidingWindowGraph& operator=(const SlidingWindowGraph&) = delete;

  // --- states
  NodeId AddPose(Timestamp t, const SE2& initial_T_map_vehicle);
  void AddLandmark(LandmarkStateId id, ObservationKind kind, const Eigen::Vector2d& value);
  bool HasLandmark(LandmarkStateId id) const { return landmarks_.count(id) > 0; }
  bool HasPose(NodeId id) const { return poses_.count(id) > 0; }

  // --- factors
  void AddPosePrior(NodeId node, const SE2& T_map_vehicle, const Eigen::Matrix3d& covariance);
  void AddLandmarkPrior(LandmarkStateId id, const Eigen::Vector2d& value, const Eigen::Matrix2d& covariance);
  // `radar_yaw_lever_m`, `radar_side_lever_m`: the derivatives of the motion by the radar bias
  // state (RelativePoseRadarBiasError); with the state enabled the factor includes it.
  void AddOdometry(NodeId i, NodeId j, const SE2& T_i_j, const Eigen::Matrix3d& covariance,
                   double radar_yaw_lever_m = 0.0, double radar_side_lever_m = 0.0);
  // The radar odometry's systematic errors b = (k rad/m, delta rad) (the radar measures
  // omega + k vx and vy + delta vx) as one state of the graph with zero-mean priors of these
  // sigmas, shared by all odometry factors, never marginalised (the information of leaving
  // poses stays in the marginal prior). Survives Clear() with its value; the prior is set again.
  void EnableRadarBias(double k_sigma_rad_per_m, double delta_sigma_rad);
  bool radar_bias_enabled() const { return bias_prior_sigma_[0] > 0.0; }
  // (k rad/m, delta rad).
  Eigen::Vector2d radar_bias() const { return {bias_[0], bias_[1]}; }
  void AddGlobalPosition(NodeId node, const Eigen::Vector2d& z_in_map, const Eigen::Vector2d& antenna_in_node,
                         double sigma_m);
  void AddPointObservation(NodeId node, LandmarkStateId id, const Eigen::Vector2d& z_in_node, double sigma_m);
  void AddPointObservation(NodeId node, LandmarkStateId id, const Eigen::Vector2d& z_in_node,
                           const Eigen::Matrix2d& covariance);
  void AddLineObservation(NodeId node, LandmarkStateId id, const Eigen::Vector2d& a_in_node,
                          const Eigen::Vector2d& b_in_node, const LineObservationError::Sigmas& sigmas);
  // Map prior F^map (Eq. 2) of a landmark; replaces an earlier one. Point: segment.a == segment.b.
  void SetMapPrior(LandmarkStateId id, const Segment2& map_geometry, double sigma_m);
  void RemoveMapPrior(LandmarkStateId id);
  bool HasMapPrior(LandmarkStateId id) const { return map_priors_.count(id) > 0; }
  // Squared normalised residual of a landmark's map prior (no robust loss), at the current values.
  double MapPriorChi2(LandmarkStateId id) const;

  // --- solving
  SolveReport Solve();
  // Marginalises the oldest poses beyond max_poses. Returns the landmarks that left the graph.
  std::vector<LandmarkStateId> MarginalizeOldPoses();
  // Marginal covariance of a pose (east, north, yaw) from the linearised system of the window.
  std::optional<Eigen::Matrix3d> PoseCovariance(NodeId node) const;
  void Clear();

  // --- access
  SE2 Pose(NodeId node) const;
  Timestamp PoseTime(NodeId node) const;
  Eigen::Vector2d Landmark(LandmarkStateId id) const;
  std::vector<NodeId> Poses() const;      // Oldest first.
  std::vector<LandmarkStateId> Landmarks() const;
  std::optional<NodeId> Newest() const;
  int num_residual_blocks() const { return problem_->NumResidualBlocks(); }
  int num_marginalised_poses() const { return num_marginalised_poses_; }
  int prior_dimension() const;            // Rows of the current marginal prior(s).

 private:
  struct PoseNode {
    Timestamp t;
    double x[3];
  };
  struct LandmarkNode {
    ObservationKind kind;
    double x[2];
    std::vector<NodeId> observed_by;      // One entry per observation factor.
  };
  std::unordered_map<double*, BlockLayout> Layouts() const;
  ResidualTerm TermOf(ceres::ResidualBlockId id) const;
  void AddPrior(const MarginalPrior& prior);
  // Landmark (and pose) blocks that a marginal prior ties to other blocks.
  std::unordered_set<const double*> CoupledLandmarkBlocks() const;

  SlidingWindowOptions options_;
  std::unique_ptr<ceres::Problem> problem_;
  // Nodes live in slabs (node_slab.h: a reproducible address order for Ceres' ordering).
  NodeSlab<PoseNode> pose_slab_{4096};
  NodeSlab<LandmarkNode> landmark_slab_{1 << 16};
  std::map<NodeId, PoseNode*> poses_;
  std::map<LandmarkStateId, LandmarkNode*> landmarks_;
  std::map<LandmarkStateId, ceres::ResidualBlockId> map_priors_;
  std::vector<ceres::ResidualBlockId> priors_;
  std::unique_ptr<ceres::LossFunction> observation_loss_, gnss_loss_, map_loss_;
  NodeId next_node_ = 0;
  int num_marginalised_poses_ = 0;
  double bias_[2] = {0.0, 0.0};                // (k rad/m, delta rad), a parameter block when enabled.
  double bias_prior_sigma_[2] = {0.0, 0.0};    // > 0: enabled.
  void AddBiasBlock();
};

}  // namespace rl::slam
