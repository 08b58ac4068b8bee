// Every factor's Jacobian against ceres::NumericDiffCostFunction (central differences), at
// random points.

#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "localizer/slam/factors.h"

namespace rl::slam {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Evaluates `a` and `b` at the same parameters; expects equal residuals and Jacobians.
void ExpectSameDerivatives(const ceres::CostFunction& a, const ceres::CostFunction& b,
                           const std::vector<std::vector<double>>& params, double tol = 1e-6) {
  ASSERT_EQ(a.num_residuals(), b.num_residuals());
  const int m = a.num_residuals();
  std::vector<const double*> p;
  for (const auto& v : params) p.push_back(v.data());
  std::vector<RowMajor> ja, jb;
  std::vector<double*> pa, pb;
  for (size_t k = 0; k < params.size(); ++k) {
    ja.emplace_back(m, static_cast<int>(params[k].size()));
    jb.emplace_back(m, static_cast<int>(params[k].size()));
  }
  for (size_t k = 0; k < params.size(); ++k) {
    pa.push_back(ja[k].data());
    pb.push_back(jb[k].data());
  }
  Eigen::VectorXd ra(m), rb(m);
  ASSERT_TRUE(a.Evaluate(p.data(), ra.data(), pa.data()));
  ASSERT_TRUE(b.Evaluate(p.data(), rb.data(), pb.data()));
  EXPECT_LT((ra - rb).norm(), 1e-9);
  for (size_t k = 0; k < params.size(); ++k) {
    EXPECT_LT((ja[k] - jb[k]).cwiseAbs().maxCoeff(), tol) << "block " << k << "\n" << ja[k] << "\nvs\n" << jb[k];
  }
}

class FactorJacobianTest : public ::testing::TestWithParam<int> {
 protected:
  std::mt19937 rng_{static_cast<uint32_t>(GetParam())};
  double U(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  std::vector<double> Pose() { return {U(-50, 50), U(-50, 50), U(-3.1, 3.1)}; }
  std::vector<double> Point() { return {U(-50, 50), U(-50, 50)}; }
  std::vector<double> Line() { return {U(-3.1, 3.1), U(-30, 30)}; }
  Eigen::Matrix3d SqrtInfo3() {
    Eigen::Matrix3d a = Eigen::Matrix3d::Random() * 0.3 + Eigen::Matrix3d::Identity() * 2.0;
    return a.triangularView<Eigen::Upper>();
  }
};

TEST_P(FactorJacobianTest, RelativePoseMatchesNumericDiff) {
  const SE2 z(U(-2, 2), U(-1, 1), U(-0.5, 0.5));
  const Eigen::Matrix3d s = SqrtInfo3();
  std::unique_ptr<ceres::CostFunction> ad(RelativePoseError::Create(z, s));
  ceres::NumericDiffCostFunction<RelativePoseError, ceres::CENTRAL, 3, 3, 3> nd(new RelativePoseError(z, s));
  ExpectSameDerivatives(*ad, nd, {Pose(), Pose()});
}

TEST_P(FactorJacobianTest, GlobalPositionMatchesNumericDiff) {
  const Eigen::Vector2d z(U(-50, 50), U(-50, 50)), a(U(-2, 2), U(-1, 1));
  std::unique_ptr<ceres::CostFunction> ad(GlobalPositionError::Create(z, a, 0.7));
  ceres::NumericDiffCostFunction<GlobalPositionError, ceres::CENTRAL, 2, 3> nd(new GlobalPositionError(z, a, 0.7));
  ExpectSameDerivatives(*ad, nd, {Pose()});
}

TEST_P(FactorJacobianTest, PointObservationMatchesNumericDiff) {
  const Eigen::Vector2d z(U(-30, 30), U(-30, 30));
  const Eigen::Matrix2d s = Eigen::Matrix2d::Identity() * 4.0;
  std::unique_ptr<ceres::CostFunction> ad(PointObservationError::Create(z, s));
  ceres::NumericDiffCostFunction<PointObservationError, ceres::CENTRAL, 2, 3, 2> nd(new PointObservationError(z, s));
  ExpectSameDerivatives(*ad, nd, {Pose(), Point()});
}

TEST_P(FactorJacobianTest, LineObservationMatchesNumericDiff) {
  const Eigen::Vector2d a(U(-30, 30), U(-30, 30)), b(U(-30, 30), U(-30, 30));
  const LineObservationError::Sigmas sigmas{0.2, 0.03};
  std::unique_ptr<ceres::CostFunction> ad(LineObservationError::Create(a, b, sigmas));
  ceres::NumericDiffCostFunction<LineObservationError, ceres::CENTRAL, 2, 3, 2> nd(
      new LineObservationError(a, b, sigmas));
  ExpectSameDerivatives(*ad, nd, {Pose(), Line()}, 1e-4);
}

// The offset/angle form with EndPointSigmas is the end-point form: the same squared norm.
TEST_P(FactorJacobianTest, LineObservationEndPointSigmasEqualEndPointDistances) {
  const Eigen::Vector2d a(U(-30, 30), U(-30, 30)), b(U(-30, 30), U(-30, 30));
  const double sigma = 0.2;
  const LineObservationError f(a, b, LineObservationError::EndPointSigmas(a, b, sigma));
  const std::vector<double> pose = Pose(), line = Line();
  double r[2];
  ASSERT_TRUE(f(pose.data(), line.data(), r));
  const SE2 T(pose[0], pose[1], pose[2]);
  const Eigen::Vector2d n(std::cos(line[0]), std::sin(line[0]));
  const double ea = n.dot(T * a) - line[1], eb = n.dot(T * b) - line[1];
  EXPECT_NEAR(r[0] * r[0] + r[1] * r[1], (ea * ea + eb * eb) / (sigma * sigma), 1e-9 * (1.0 + ea * ea + eb * eb));
}

TEST_P(FactorJacobianTest, MapPriorsMatchNumericDiff) {
  const Eigen::Vector2d m(U(-30, 30), U(-30, 30)), m2(U(-30, 30), U(-30, 30));
  std::unique_ptr<ceres::CostFunction> ad_p(MapPointError::Create(m, 0.1));
  ceres::NumericDiffCostFunction<MapPointError, ceres::CENTRAL, 2, 2> nd_p(new MapPointError(m, 0.1));
  ExpectSameDerivatives(*ad_p, nd_p, {Point()}, 1e-5);
  std::unique_ptr<ceres::CostFunction> ad_l(MapLineError::Create(m, m2, 0.1));
  ceres::NumericDiffCostFunction<MapLineError, ceres::CENTRAL, 2, 2> nd_l(new MapLineError(m, m2, 0.1));
  ExpectSameDerivatives(*ad_l, nd_l, {Line()}, 1e-4);
}

// The hand-written Jacobian of the linear prior, through a functor the numeric oracle can call.
struct PriorAsFunctor {
  const LinearPriorCost* cost;
  bool operator()(const double* pose, const double* line, double* residual) const {
    const double* p[2] = {pose, line};
    return cost->Evaluate(p, residual, nullptr);
  }
};

TEST_P(FactorJacobianTest, LinearPriorJacobianMatchesNumericDiff) {
  const Eigen::VectorXd x0 = Eigen::VectorXd::Random(5) * 2.0;
  const Eigen::MatrixXd S = Eigen::MatrixXd::Random(4, 5);
  const Eigen::VectorXd r0 = Eigen::VectorXd::Random(4);
  LinearPriorCost prior({BlockLayout{3, 2}, BlockLayout{2, 0}}, x0, S, r0);
  ceres::NumericDiffCostFunction<PriorAsFunctor, ceres::CENTRAL, 4, 3, 2> nd(new PriorAsFunctor{&prior});
  // Away from the angle wrap, where the derivative is the identity.
  std::vector<double> pose = {x0[0] + 0.3, x0[1] - 0.2, x0[2] + 0.1}, line = {x0[3] - 0.05, x0[4] + 1.0};
  ExpectSameDerivatives(prior, nd, {pose, line});
}

TEST(LinearPriorCost, WrapsAngleDifferences) {
  LinearPriorCost prior({BlockLayout{3, 2}}, Eigen::Vector3d(0, 0, M_PI - 0.01), Eigen::Matrix3d::Identity(),
                        Eigen::Vector3d::Zero());
  const double pose[3] = {0.0, 0.0, -M_PI + 0.01};
  const double* p[1] = {pose};
  Eigen::Vector3d r;
  ASSERT_TRUE(prior.Evaluate(p, r.data(), nullptr));
  EXPECT_NEAR(r[2], 0.02, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Seeds, FactorJacobianTest, ::testing::Values(1, 2, 3, 4, 5));

}  // namespace
}  // namespace rl::slam
