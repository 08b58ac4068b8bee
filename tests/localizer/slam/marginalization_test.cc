// The marginal prior keeps the information of the poses that left the window: a sliding
// window of 4 poses over a 14-pose problem ends where the full batch solution ends, with the
// same covariance, while dropping the old poses instead loses information.

#include <array>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "localizer/slam/marginalization.h"
#include "localizer/slam/sliding_window_graph.h"

namespace rl::slam {
namespace {

struct Problem {
  std::vector<SE2> truth;
  std::vector<SE2> odometry;                  // odometry[i]: T_i_(i+1), noisy.
  std::vector<std::optional<Eigen::Vector2d>> gnss;
  std::vector<Eigen::Vector2d> landmarks;
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> sightings;  // Per pose.
};

Problem MakeProblem(uint32_t seed, int n, double noise = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Problem p;
  SE2 T(0, 0, 0.2);
  for (int i = 0; i < n; ++i) {
    p.truth.push_back(T);
    const SE2 step(1.0, 0.0, 0.15);
    T = T * step;
  }
  p.landmarks = {{2.0, 4.0}, {5.0, 1.0}, {6.0, 7.0}, {-1.0, 2.0}};
  p.sightings.resize(n);
  p.gnss.resize(n);
  for (int i = 0; i < n; ++i) {
    if (i + 1 < n) {
      const SE2 rel = p.truth[i].Inverse() * p.truth[i + 1];
      p.odometry.push_back(SE2(rel.x() + noise * 0.02 * n01(rng), rel.y() + noise * 0.02 * n01(rng),
                               rel.yaw() + noise * 0.005 * n01(rng)));
    }
    if (i % 3 == 0) p.gnss[i] = p.truth[i].translation() + noise * 0.3 * Eigen::Vector2d(n01(rng), n01(rng));
    for (int k = 0; k < static_cast<int>(p.landmarks.size()); ++k) {
      if ((i + k) % 2 == 0 || (k == 3 && i > 4)) continue;  // Landmark 3 is only seen early.
      const Eigen::Vector2d z = p.truth[i].Inverse() * p.landmarks[k];
      p.sightings[i].push_back({k, z + noise * 0.05 * Eigen::Vector2d(n01(rng), n01(rng))});
    }
  }
  return p;
}

// Adds pose i and its factors; returns the node id.
NodeId AddStep(const Problem& p, int i, SlidingWindowGraph* g, std::vector<NodeId>* nodes, bool prior_on_first) {
  const SE2 init = nodes->empty() ? p.truth[i] : g->Pose(nodes->back()) * p.odometry[i - 1];
  const NodeId id = g->AddPose(Timestamp(i), init);
  if (i == 0 && prior_on_first) g->AddPosePrior(id, p.truth[0], Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
  if (!nodes->empty() && g->HasPose(nodes->back())) {
    g->AddOdometry(nodes->back(), id, p.odometry[i - 1], Eigen::Vector3d(4e-4, 4e-4, 2.5e-5).asDiagonal());
  }
  if (p.gnss[i]) g->AddGlobalPosition(id, *p.gnss[i], Eigen::Vector2d::Zero(), 0.3);
  for (const auto& [k, z] : p.sightings[i]) {
    if (!g->HasLandmark(k)) g->AddLandmark(k, ObservationKind::kPoint, p.truth[i] * z);
    g->AddPointObservation(id, k, z, 0.05);
  }
  nodes->push_back(id);
  return id;
}

SlidingWindowOptions Options(int max_poses) {
  SlidingWindowOptions o;
  o.max_poses = max_poses;
  o.max_iterations = 50;
  o.function_tolerance = 1e-12;
  o.marginal_drop_min_observations = 0;  // The exact Schur complement.
  // Quadratic losses, so that batch and window minimise the same function.
  o.observation_huber_scale = 1e6;
  o.gnss_cauchy_scale = 1e6;
  return o;
}

class MarginalizationTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(MarginalizationTest, SlidingWindowMatchesFullBatch) {
  const int n = 14;
  // Small noise: the window's linearisation points (earlier estimates) are then close to the
  // batch optimum, and the only difference left would be a loss of information.
  const Problem p = MakeProblem(GetParam(), n, 0.1);
  SlidingWindowGraph batch(Options(1000));
  std::vector<NodeId> batch_nodes;
  for (int i = 0; i < n; ++i) AddStep(p, i, &batch, &batch_nodes, true);
  batch.Solve();
  const SE2 last_batch = batch.Pose(batch_nodes.back());
  const Eigen::Matrix3d cov_batch = *batch.PoseCovariance(batch_nodes.back());

  SlidingWindowGraph window(Options(4));
  std::vector<NodeId> nodes;
  for (int i = 0; i < n; ++i) {
    AddStep(p, i, &window, &nodes, true);
    window.Solve();
    window.MarginalizeOldPoses();
  }
  window.Solve();
  EXPECT_EQ(window.Poses().size(), 4u);
  EXPECT_EQ(window.num_marginalised_poses(), n - 4);
  EXPECT_FALSE(window.HasLandmark(3));  // Seen only by poses that left: marginalised with them.
  const SE2 last = window.Pose(nodes.back());
  const Eigen::Matrix3d cov = *window.PoseCovariance(nodes.back());
  EXPECT_LT((last.translation() - last_batch.translation()).norm(), 2e-4);
  EXPECT_LT(std::abs(WrapAngle(last.yaw() - last_batch.yaw())), 2e-5);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cov(i, i), cov_batch(i, i), 0.05 * cov_batch(i, i)) << i;

  // Dropping the old poses instead (only the last 4 poses' factors, the oldest anchored by its
  // odometry-free GNSS) gives a clearly larger covariance: information is lost.
  SlidingWindowGraph dropped(Options(1000));
  std::vector<NodeId> dn;
  for (int i = n - 4; i < n; ++i) AddStep(p, i, &dropped, &dn, false);
  dropped.AddPosePrior(dn.front(), dropped.Pose(dn.front()), Eigen::Vector3d(100, 100, 1).asDiagonal());
  dropped.Solve();
  const Eigen::Matrix3d cov_dropped = *dropped.PoseCovariance(dn.back());
  const double trace_dropped = cov_dropped.topLeftCorner(2, 2).trace();
  const double trace_window = cov.topLeftCorner(2, 2).trace();
  EXPECT_GT(trace_dropped, 1.5 * trace_window);
}

// Sparsified marginalisation (observations of well-observed map-anchored landmarks dropped,
// not marginalised) loses a little information and never invents any: the covariance lies between
// the exact window's and that of dropping the old poses, and the prior ties fewer blocks.
TEST_P(MarginalizationTest, DroppedObservationsLoseInformationOnly) {
  const int n = 14;
  const Problem p = MakeProblem(GetParam(), n, 0.1);
  auto run = [&](int drop_min_observations, int* prior_dimension) {
    SlidingWindowOptions o = Options(4);
    o.marginal_drop_min_observations = drop_min_observations;
    SlidingWindowGraph window(o);
    std::vector<NodeId> nodes;
    for (int i = 0; i < n; ++i) {
      AddStep(p, i, &window, &nodes, true);
      // Map priors (only observations of map-anchored landmarks are ever dropped).
      for (int k = 0; k < 3; ++k) {
        if (window.HasLandmark(k) && !window.HasMapPrior(k)) {
          window.SetMapPrior(k, Segment2{p.landmarks[k], p.landmarks[k]}, 0.5);
        }
      }
      window.Solve();
      window.MarginalizeOldPoses();
    }
    window.Solve();
    *prior_dimension = window.prior_dimension();
    return std::make_pair(window.Pose(nodes.back()), *window.PoseCovariance(nodes.back()));
  };
  int dim_exact = 0, dim_sparse = 0;
  const auto [pose_exact, cov_exact] = run(0, &dim_exact);
  const auto [pose_sparse, cov_sparse] = run(1, &dim_sparse);
  EXPECT_LT(dim_sparse, dim_exact);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(cov_sparse(i, i), 0.999 * cov_exact(i, i)) << i;
    EXPECT_LT(cov_sparse(i, i), 3.0 * cov_exact(i, i)) << i;
  }
  EXPECT_LT((pose_sparse.translation() - pose_exact.translation()).norm(), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Seeds, MarginalizationTest, ::testing::Values(1u, 2u, 3u));

// LinearizeEliminated (landmarks eliminated one at a time) equals the Schur complement of the
// whole system onto the poses.
TEST(Marginalize, EliminatedLandmarksMatchDenseSchurComplement) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<std::array<double, 3>> poses(5);
  std::vector<std::array<double, 2>> landmarks(7);
  for (int i = 0; i < 5; ++i) poses[i] = {1.0 * i + 0.1 * n01(rng), 0.2 * n01(rng), 0.1 * i};
  for (auto& l : landmarks) l = {3.0 * n01(rng), 3.0 * n01(rng)};
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<ResidualTerm> terms;
  std::unordered_map<double*, BlockLayout> layouts;
  for (auto& x : poses) layouts[x.data()] = BlockLayout{3, 2};
  for (auto& l : landmarks) layouts[l.data()] = BlockLayout{2, -1};
  for (int i = 0; i + 1 < 5; ++i) {
    costs.emplace_back(RelativePoseError::Create(SE2(1.0, 0.0, 0.1), Eigen::Matrix3d::Identity() * 10.0));
    terms.push_back({costs.back().get(), nullptr, {poses[i].data(), poses[i + 1].data()}});
  }
  for (int i = 0; i < 5; ++i) {
    for (int k = 0; k < 7; ++k) {
      if ((i + k) % 3 == 0) continue;
      const Eigen::Vector2d z(n01(rng), n01(rng));
      costs.emplace_back(PointObservationError::Create(z, Eigen::Matrix2d::Identity() * 5.0));
      terms.push_back({costs.back().get(), nullptr, {poses[i].data(), landmarks[k].data()}});
    }
  }
  costs.emplace_back(MapPointError::Create(Eigen::Vector2d(1.0, 1.0), 0.2));
  terms.push_back({costs.back().get(), nullptr, {landmarks[0].data()}});
  std::vector<double*> kept, all;
  for (auto& l : landmarks) all.push_back(l.data());
  for (auto& x : poses) {
    kept.push_back(x.data());
    all.push_back(x.data());
  }
  const auto reduced = LinearizeEliminated(terms, kept, layouts, 0.0);
  ASSERT_TRUE(reduced.has_value());
  const LinearSystem full = Linearize(terms, all, layouts);
  const int m = 14, n = 15;
  const Eigen::MatrixXd H_mm = full.H.topLeftCorner(m, m);
  const Eigen::MatrixXd H_km = full.H.bottomLeftCorner(n, m);
  const Eigen::MatrixXd H_star = full.H.bottomRightCorner(n, n) - H_km * H_mm.inverse() * H_km.transpose();
  const Eigen::VectorXd g_star = full.g.tail(n) - H_km * H_mm.inverse() * full.g.head(m);
  EXPECT_LT((reduced->H - H_star).norm(), 1e-8 * H_star.norm());
  EXPECT_LT((reduced->g - g_star).norm(), 1e-8 * std::max(1.0, g_star.norm()));

  // A term on two eliminated blocks cannot be eliminated block by block.
  costs.emplace_back(RelativePoseError::Create(SE2(), Eigen::Matrix3d::Identity()));
  std::vector<ResidualTerm> coupled = terms;
  coupled.push_back({costs.back().get(), nullptr, {poses[0].data(), poses[1].data()}});
  EXPECT_FALSE(LinearizeEliminated(coupled, {poses[2].data()}, layouts).has_value());
}

// r1 = x - (1, 2) and r2 = 2 x - y + c on 2D points: H = [5 -2; -2 1] (per axis), so the
// marginal information on y is 1 - 4/5 = 0.2, and its mean is y = 2 x + c with x = (1, 2).
struct LinearPair {
  bool operator()(const double* x, const double* y, double* r) const {
    r[0] = 2.0 * x[0] - y[0] + 1.0;
    r[1] = 2.0 * x[1] - y[1] - 1.0;
    return true;
  }
};
struct LinearUnary {
  bool operator()(const double* x, double* r) const {
    r[0] = x[0] - 1.0;
    r[1] = x[1] - 2.0;
    return true;
  }
};

TEST(Marginalize, SchurComplementOfLinearTermsIsExact) {
  double x[2] = {0.3, -0.4}, y[2] = {0.5, 0.1};
  ceres::NumericDiffCostFunction<LinearPair, ceres::CENTRAL, 2, 2, 2> pair(new LinearPair);
  ceres::NumericDiffCostFunction<LinearUnary, ceres::CENTRAL, 2, 2> unary(new LinearUnary);
  std::unordered_map<double*, BlockLayout> layouts = {{x, BlockLayout{2, -1}}, {y, BlockLayout{2, -1}}};
  const auto prior = Marginalize({ResidualTerm{&pair, nullptr, {x, y}}, ResidualTerm{&unary, nullptr, {x}}}, {x},
                                 layouts);
  ASSERT_TRUE(prior.has_value());
  const Eigen::MatrixXd H = prior->sqrt_information.transpose() * prior->sqrt_information;
  EXPECT_LT((H - 0.2 * Eigen::Matrix2d::Identity()).norm(), 1e-6);
  // The prior's minimum: S (y - y0) + r0 = 0.
  const Eigen::VectorXd y_min = prior->x0 - H.inverse() * prior->sqrt_information.transpose() * prior->r0;
  EXPECT_NEAR(y_min[0], 3.0, 1e-6);
  EXPECT_NEAR(y_min[1], 3.0, 1e-6);
}

}  // namespace
}  // namespace rl::slam
