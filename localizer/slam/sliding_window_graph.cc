#include "localizer/slam/sliding_window_graph.h"

#include <algorithm>
#include <unordered_set>

#include <Eigen/Cholesky>

#include "localizer/slam/factors.h"

namespace rl::slam {
namespace {

Eigen::Matrix3d SqrtInformation3(const Eigen::Matrix3d& covariance) {
  // Upper Cholesky factor of the information: |U e|^2 = e^T Sigma^-1 e.
  const Eigen::Matrix3d info = covariance.inverse();
  return info.llt().matrixU();
}

}  // namespace

Status SlidingWindowOptions::Validate() const {
  if (max_poses < 2) return InvalidArgumentError("sliding window: max_poses must be >= 2");
  if (max_iterations < 1) return InvalidArgumentError("sliding window: max_iterations must be >= 1");
  if (!(function_tolerance > 0.0)) return InvalidArgumentError("sliding window: function_tolerance must be positive");
  if (marginal_drop_min_observations < 0) {
    return InvalidArgumentError("sliding window: marginal_drop_min_observations must be >= 0");
  }
  if (!(observation_huber_scale > 0.0) || !(gnss_cauchy_scale > 0.0) || !(map_cauchy_scale > 0.0)) {
    return InvalidArgumentError("sliding window: robust kernel scales must be positive");
  }
  return Status::Ok();
}

SlidingWindowGraph::SlidingWindowGraph(const SlidingWindowOptions& options)
    : options_(options),
      observation_loss_(new ceres::HuberLoss(options.observation_huber_scale)),
      gnss_loss_(new ceres::CauchyLoss(options.gnss_cauchy_scale)),
      map_loss_(new ceres::CauchyLoss(options.map_cauchy_scale)) {
  Clear();
}

SlidingWindowGraph::~SlidingWindowGraph() = default;

void SlidingWindowGraph::Clear() {
  ceres::Problem::Options po;
  po.enable_fast_removal = true;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_ = std::make_unique<ceres::Problem>(po);
  poses_.clear();
  landmarks_.clear();
  pose_slab_.Clear();
  landmark_slab_.Clear();
  map_priors_.clear();
  priors_.clear();
  if (radar_bias_enabled()) AddBiasBlock();
}

void SlidingWindowGraph::EnableRadarBias(double k_sigma_rad_per_m, double delta_sigma_rad) {
  RL_CHECK(k_sigma_rad_per_m > 0.0 && delta_sigma_rad > 0.0);
  const bool was = radar_bias_enabled();
  bias_prior_sigma_[0] = k_sigma_rad_per_m;
  bias_prior_sigma_[1] = delta_sigma_rad;
  if (!was) AddBiasBlock();
}

void SlidingWindowGraph::AddBiasBlock() {
  problem_->AddParameterBlock(bias_, 2);
  // Around zero, not the current value: the prior is the calibration's uncertainty.
  MarginalPrior p;
  p.blocks = {bias_};
  p.layouts = {BlockLayout{2, -1}};
  p.x0 = Eigen::Vector2d::Zero();
  p.sqrt_information = Eigen::Vector2d(1.0 / bias_prior_sigma_[0], 1.0 / bias_prior_sigma_[1]).asDiagonal();
  p.r0 = Eigen::Vector2d::Zero();
  AddPrior(p);
}

NodeId SlidingWindowGraph::AddPose(Timestamp t, const SE2& initial) {
  const NodeId id = next_node_++;
  PoseNode* node = pose_slab_.New();
  node->t = t;
  node->x[0] = initial.x();
  node->x[1] = initial.y();
  node->x[2] = initial.yaw();
  problem_->AddParameterBlock(node->x, 3);
  poses_.emplace(id, node);
  return id;
}

void SlidingWindowGraph::AddLandmark(LandmarkStateId id, ObservationKind kind, const Eigen::Vector2d& value) {
  RL_CHECK(!HasLandmark(id));
  LandmarkNode* node = landmark_slab_.New();
  node->kind = kind;
  node->x[0] = value.x();
  node->x[1] = value.y();
  problem_->AddParameterBlock(node->x, 2);
  landmarks_.emplace(id, node);
}

void SlidingWindowGraph::AddPrior(const MarginalPrior& prior) {
  priors_.push_back(problem_->AddResidualBlock(prior.MakeCost(), nullptr, prior.blocks));
}

void SlidingWindowGraph::AddPosePrior(NodeId node, const SE2& T, const Eigen::Matrix3d& covariance) {
  MarginalPrior p;
  p.blocks = {poses_.at(node)->x};
  p.layouts = {BlockLayout{3, 2}};
  p.x0 = T.ToVector();
  p.sqrt_information = SqrtInformation3(covariance);
  p.r0 = Eigen::Vector3d::Zero();
  AddPrior(p);
}

void SlidingWindowGraph::AddLandmarkPrior(LandmarkStateId id, const Eigen::Vector2d& value,
                                          const Eigen::Matrix2d& covariance) {
  LandmarkNode& l = *landmarks_.at(id);
  MarginalPrior p;
  p.blocks = {l.x};
  p.layouts = {BlockLayout{2, l.kind == ObservationKind::kLine ? 0 : -1}};
  p.x0 = value;
  const Eigen::Matrix2d info = covariance.inverse();
  p.sqrt_information = info.llt().matrixU();
  p.r0 = Eigen::Vector2d::Zero();
  AddPrior(p);
}

void SlidingWindowGraph::AddOdometry(NodeId i, NodeId j, const SE2& T_i_j, const Eigen::Matrix3d& covariance,
                                     double radar_yaw_lever_m, double radar_side_lever_m) {
  if (radar_bias_enabled() && (radar_yaw_lever_m != 0.0 || radar_side_lever_m != 0.0)) {
    problem_->AddResidualBlock(RelativePoseRadarBiasError::Create(T_i_j, SqrtInformation3(covariance),
                                                                  radar_yaw_lever_m, radar_side_lever_m),
                               nullptr, poses_.at(i)->x, poses_.at(j)->x, bias_);
    return;
  }
  problem_->AddResidualBlock(RelativePoseError::Create(T_i_j, SqrtInformation3(covariance)), nullptr,
                             poses_.at(i)->x, poses_.at(j)->x);
}

void SlidingWindowGraph::AddGlobalPosition(NodeId node, const Eigen::Vector2d& z, const Eigen::Vector2d& a,
                                           double sigma_m) {
  problem_->AddResidualBlock(GlobalPositionError::Create(z, a, sigma_m), gnss_loss_.get(), poses_.at(node)->x);
}

void SlidingWindowGraph::AddPointObservation(NodeId node, LandmarkStateId id, const Eigen::Vector2d& z,
                                             double sigma_m) {
  AddPointObservation(node, id, z, Eigen::Matrix2d(Eigen::Matrix2d::Identity() * sigma_m * sigma_m));
}

void SlidingWindowGraph::AddPointObservation(NodeId node, LandmarkStateId id, const Eigen::Vector2d& z,
                                             const Eigen::Matrix2d& covariance) {
  LandmarkNode& l = *landmarks_.at(id);
  RL_CHECK(l.kind == ObservationKind::kPoint);
  const Eigen::Matrix2d info = covariance.inverse();
  const Eigen::Matrix2d sqrt_info = info.llt().matrixU();
  problem_->AddResidualBlock(PointObservationError::Create(z, sqrt_info), observation_loss_.get(),
                             poses_.at(node)->x, l.x);
  l.observed_by.push_back(node);
}

void SlidingWindowGraph::AddLineObservation(NodeId node, LandmarkStateId id, const Eigen::Vector2d& a,
                                            const Eigen::Vector2d& b, const LineObservationError::Sigmas& sigmas) {
  LandmarkNode& l = *landmarks_.at(id);
  RL_CHECK(l.kind == ObservationKind::kLine);
  problem_->AddResidualBlock(LineObservationError::Create(a, b, sigmas), observation_loss_.get(),
                             poses_.at(node)->x, l.x);
  l.observed_by.push_back(node);
}

void SlidingWindowGraph::SetMapPrior(LandmarkStateId id, const Segment2& m, double sigma_m) {
  RemoveMapPrior(id);
  LandmarkNode& l = *landmarks_.at(id);
  ceres::CostFunction* cost = l.kind == ObservationKind::kPoint ? MapPointError::Create(m.a, sigma_m)
                                                                : MapLineError::Create(m.a, m.b, sigma_m);
  map_priors_[id] = problem_->AddResidualBlock(cost, map_loss_.get(), l.x);
}

void SlidingWindowGraph::RemoveMapPrior(LandmarkStateId id) {
  auto it = map_priors_.find(id);
  if (it == map_priors_.end()) return;
  problem_->RemoveResidualBlock(it->second);
  map_priors_.erase(it);
}

double SlidingWindowGraph::MapPriorChi2(LandmarkStateId id) const {
  auto it = map_priors_.find(id);
  if (it == map_priors_.end()) return 0.0;
  double cost = 0.0;
  problem_->EvaluateResidualBlock(it->second, /*apply_loss_function=*/false, &cost, nullptr, nullptr);
  return 2.0 * cost;
}

SolveReport SlidingWindowGraph::Solve() {
  SolveReport report;
  if (problem_->NumResidualBlocks() == 0) return report;
  ceres::Solver::Options so;
  so.linear_solver_type = options_.linear_solver;
  so.max_num_iterations = options_.max_iterations;
  so.function_tolerance = options_.function_tolerance;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  if (so.linear_solver_type == ceres::DENSE_SCHUR || so.linear_solver_type == ceres::SPARSE_SCHUR) {
    // Schur elimination of the landmarks (each couples only to poses and its own priors); the
    // landmarks a marginal prior ties together stay with the poses in the reduced system.
    const std::unordered_set<const double*> coupled = CoupledLandmarkBlocks();
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    int eliminated = 0;
    for (const auto& [id, l] : landmarks_) {
      const bool e = coupled.count(l->x) == 0;
      ordering->AddElementToGroup(l->x, e ? 0 : 1);
      eliminated += e ? 1 : 0;
    }
    for (const auto& [id, p] : poses_) ordering->AddElementToGroup(p->x, 1);
    if (radar_bias_enabled()) ordering->AddElementToGroup(bias_, 1);
    if (eliminated > 0) {
      so.linear_solver_ordering = ordering;
    } else {
      so.linear_solver_type = ceres::DENSE_QR;
    }
  }
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem_.get(), &summary);
  report.iterations = static_cast<int>(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  // Keep yaw and line angles wrapped (residuals wrap; this keeps the numbers readable).
  for (auto& [id, p] : poses_) p->x[2] = WrapAngle(p->x[2]);
  return report;
}

std::unordered_map<double*, BlockLayout> SlidingWindowGraph::Layouts() const {
  std::unordered_map<double*, BlockLayout> layouts;
  for (const auto& [id, p] : poses_) layouts[p->x] = BlockLayout{3, 2};
  for (const auto& [id, l] : landmarks_) {
    layouts[l->x] = BlockLayout{2, l->kind == ObservationKind::kLine ? 0 : -1};
  }
  if (radar_bias_enabled()) layouts[const_cast<double*>(bias_)] = BlockLayout{2, -1};
  return layouts;
}

ResidualTerm SlidingWindowGraph::TermOf(ceres::ResidualBlockId id) const {
  ResidualTerm t;
  t.cost = problem_->GetCostFunctionForResidualBlock(id);
  t.loss = problem_->GetLossFunctionForResidualBlock(id);
  problem_->GetParameterBlocksForResidualBlock(id, &t.blocks);
  return t;
}

std::vector<LandmarkStateId> SlidingWindowGraph::MarginalizeOldPoses() {
  std::vector<LandmarkStateId> left;
  while (static_cast<int>(poses_.size()) > options_.max_poses) {
    const NodeId oldest = poses_.begin()->first;
    PoseNode& p = *poses_.begin()->second;
    // The landmarks whose every observation is from the oldest pose leave with it.
    std::vector<LandmarkStateId> leaving;
    for (const auto& [id, l] : landmarks_) {
      if (std::all_of(l->observed_by.begin(), l->observed_by.end(), [&](NodeId n) { return n == oldest; })) {
        leaving.push_back(id);
      }
    }
    std::vector<double*> marginalised = {p.x};
    for (LandmarkStateId id : leaving) marginalised.push_back(landmarks_.at(id)->x);
    std::unordered_set<ceres::ResidualBlockId> blocks;
    for (double* b : marginalised) {
      std::vector<ceres::ResidualBlockId> r;
      problem_->GetResidualBlocksForParameterBlock(b, &r);
      blocks.insert(r.begin(), r.end());
    }
    // Sparsification: an observation of a map-anchored landmark that stays in the window with
    // enough other observations is dropped instead of marginalised, so that the prior does not
    // tie that landmark to the poses (a dense prior over every landmark of the oldest pose
    // makes every solve pay for it). Information is lost, never invented.
    std::unordered_map<const double*, int> other_observations;
    if (options_.marginal_drop_min_observations > 0) {
      for (const auto& [id, l] : landmarks_) {
        if (!map_priors_.count(id)) continue;
        other_observations[l->x] = static_cast<int>(
            std::count_if(l->observed_by.begin(), l->observed_by.end(), [&](NodeId n) { return n != oldest; }));
      }
    }
    // The terms in the problem's residual order: `blocks` (a hash set of addresses, as is
    // Ceres' per-block residual set with fast removal) iterates in an order that changes from
    // run to run, and the sums of the linearisation would round differently with it.
    std::vector<ceres::ResidualBlockId> all_blocks;
    problem_->GetResidualBlocks(&all_blocks);
    std::vector<ResidualTerm> terms;
    for (ceres::ResidualBlockId id : all_blocks) {
      if (!blocks.count(id)) continue;
      ResidualTerm term = TermOf(id);
      if (options_.marginal_drop_min_observations > 0 && term.blocks.size() == 2 && term.blocks[0] == p.x) {
        auto it = other_observations.find(term.blocks[1]);
        if (it != other_observations.end() && it->second >= options_.marginal_drop_min_observations) continue;
      }
      terms.push_back(term);
    }
    const std::optional<MarginalPrior> prior = Marginalize(terms, marginalised, Layouts());
    // The factors that touch the marginalised blocks go first, in the problem's residual order:
    // RemoveParameterBlock would remove them in the order of Ceres' per-block hash set of
    // addresses, and each removal moves the problem's last residual into the gap, so the
    // residual order of every later solve (and its rounding) would change from run to run.
    for (ceres::ResidualBlockId id : all_blocks) {
      if (!blocks.count(id)) continue;
      priors_.erase(std::remove(priors_.begin(), priors_.end(), id), priors_.end());
      problem_->RemoveResidualBlock(id);
    }
    for (LandmarkStateId id : leaving) {
      map_priors_.erase(id);
      problem_->RemoveParameterBlock(landmarks_.at(id)->x);
      landmark_slab_.Delete(landmarks_.at(id));
      landmarks_.erase(id);
      left.push_back(id);
    }
    problem_->RemoveParameterBlock(p.x);
    pose_slab_.Delete(poses_.at(oldest));
    poses_.erase(oldest);
    for (auto& [id, l] : landmarks_) {
      l->observed_by.erase(std::remove(l->observed_by.begin(), l->observed_by.end(), oldest), l->observed_by.end());
    }
    if (prior.has_value()) AddPrior(*prior);
    ++num_marginalised_poses_;
  }
  return left;
}

std::unordered_set<const double*> SlidingWindowGraph::CoupledLandmarkBlocks() const {
  std::unordered_set<const double*> coupled;
  for (ceres::ResidualBlockId id : priors_) {
    std::vector<double*> blocks;
    problem_->GetParameterBlocksForResidualBlock(id, &blocks);
    if (blocks.size() > 1) coupled.insert(blocks.begin(), blocks.end());
  }
  return coupled;
}

std::optional<Eigen::Matrix3d> SlidingWindowGraph::PoseCovariance(NodeId node) const {
  auto it = poses_.find(node);
  if (it == poses_.end()) return std::nullopt;
  std::vector<ceres::ResidualBlockId> ids;
  problem_->GetResidualBlocks(&ids);
  std::vector<ResidualTerm> terms;
  for (auto id : ids) terms.push_back(TermOf(id));
  // The landmarks that no marginal prior ties together are eliminated one by one (Schur
  // complement); the poses and the tied landmarks remain, the pose asked for last.
  const std::unordered_set<const double*> coupled = CoupledLandmarkBlocks();
  std::vector<double*> order;
  for (const auto& [id, l] : landmarks_) {
    if (coupled.count(l->x)) order.push_back(l->x);
  }
  if (radar_bias_enabled()) order.push_back(const_cast<double*>(bias_));
  for (const auto& [id, p] : poses_) {
    if (id != node) order.push_back(p->x);
  }
  order.push_back(it->second->x);
  std::optional<LinearSystem> reduced = LinearizeEliminated(terms, order, Layouts());
  if (!reduced.has_value()) {
    // A term couples two eliminated landmarks: the whole system.
    order.clear();
    for (const auto& [id, l] : landmarks_) order.push_back(l->x);
    if (radar_bias_enabled()) order.push_back(const_cast<double*>(bias_));
    for (const auto& [id, p] : poses_) {
      if (id != node) order.push_back(p->x);
    }
    order.push_back(it->second->x);
    reduced = Linearize(terms, order, Layouts());
  }
  LinearSystem& sys = *reduced;
  // With H = L L^T and the pose last, the pose's marginal information is L22 L22^T.
  const int n = static_cast<int>(sys.H.rows());
  if (n < 3) return std::nullopt;
  sys.H.diagonal().array() += 1e-9;
  Eigen::LLT<Eigen::MatrixXd> llt(sys.H);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix3d L22 = Eigen::MatrixXd(llt.matrixL()).bottomRightCorner(3, 3);
  return (L22 * L22.transpose()).inverse();
}

SE2 SlidingWindowGraph::Pose(NodeId node) const {
  const PoseNode& p = *poses_.at(node);
  return SE2(p.x[0], p.x[1], p.x[2]);
}

Timestamp SlidingWindowGraph::PoseTime(NodeId node) const { return poses_.at(node)->t; }

Eigen::Vector2d SlidingWindowGraph::Landmark(LandmarkStateId id) const {
  const LandmarkNode& l = *landmarks_.at(id);
  return {l.x[0], l.x[1]};
}

std::vector<NodeId> SlidingWindowGraph::Poses() const {
  std::vector<NodeId> out;
  for (const auto& [id, p] : poses_) out.push_back(id);
  return out;
}

std::vector<LandmarkStateId> SlidingWindowGraph::Landmarks() const {
  std::vector<LandmarkStateId> out;
  for (const auto& [id, l] : landmarks_) out.push_back(id);
  return out;
}

std::optional<NodeId> SlidingWindowGraph::Newest() const {
  if (poses_.empty()) return std::nullopt;
  return poses_.rbegin()->first;
}

int SlidingWindowGraph::prior_dimension() const {
  int n = 0;
  for (auto id : priors_) n += problem_->GetCostFunctionForResidualBlock(id)->num_residuals();
  return n;
}

}  // namespace rl::slam
