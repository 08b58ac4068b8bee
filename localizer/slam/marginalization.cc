#include "localizer/slam/marginalization.h"

#include <algorithm>
#include <unordered_set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/status.h"

namespace rl::slam {

LinearSystem Linearize(const std::vector<ResidualTerm>& terms, const std::vector<double*>& order,
                       const std::unordered_map<double*, BlockLayout>& layouts) {
  LinearSystem sys;
  sys.order = order;
  std::unordered_map<double*, int> offset_of;
  int n = 0;
  for (double* b : order) {
    sys.offsets.push_back(n);
    offset_of[b] = n;
    n += layouts.at(b).size;
  }
  sys.H = Eigen::MatrixXd::Zero(n, n);
  sys.g = Eigen::VectorXd::Zero(n);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (const ResidualTerm& term : terms) {
    const int m = term.cost->num_residuals();
    const auto& sizes = term.cost->parameter_block_sizes();
    std::vector<RowMajor> jac(term.blocks.size());
    std::vector<double*> jac_ptr(term.blocks.size());
    for (size_t k = 0; k < term.blocks.size(); ++k) {
      jac[k].resize(m, sizes[k]);
      jac_ptr[k] = jac[k].data();
    }
    Eigen::VectorXd r(m);
    std::vector<const double*> params(term.blocks.begin(), term.blocks.end());
    if (!term.cost->Evaluate(params.data(), r.data(), jac_ptr.data())) continue;
    if (term.loss != nullptr) {
      double rho[3];
      term.loss->Evaluate(r.squaredNorm(), rho);
      if (rho[1] <= 0.0) continue;
      const double w = std::sqrt(rho[1]);
      r *= w;
      for (auto& j : jac) j *= w;
    }
    for (size_t a = 0; a < term.blocks.size(); ++a) {
      auto it_a = offset_of.find(term.blocks[a]);
      if (it_a == offset_of.end()) continue;  // A block held constant or not asked for.
      sys.g.segment(it_a->second, sizes[a]) += jac[a].transpose() * r;
      for (size_t b = 0; b < term.blocks.size(); ++b) {
        auto it_b = offset_of.find(term.blocks[b]);
        if (it_b == offset_of.end()) continue;
        sys.H.block(it_a->second, it_b->second, sizes[a], sizes[b]) += jac[a].transpose() * jac[b];
      }
    }
  }
  return sys;
}

ceres::CostFunction* MarginalPrior::MakeCost() const {
  return new LinearPriorCost(layouts, x0, sqrt_information, r0);
}

std::optional<MarginalPrior> Marginalize(const std::vector<ResidualTerm>& terms,
                                         const std::vector<double*>& marginalised,
                                         const std::unordered_map<double*, BlockLayout>& layouts,
                                         double min_eigenvalue) {
  // Order: marginalised blocks first, then every other block the terms touch.
  std::unordered_set<double*> marg_set(marginalised.begin(), marginalised.end());
  std::vector<double*> order = marginalised;
  std::vector<double*> kept;
  std::unordered_set<double*> seen(marginalised.begin(), marginalised.end());
  for (const ResidualTerm& t : terms) {
    for (double* b : t.blocks) {
      if (seen.insert(b).second) kept.push_back(b);
    }
  }
  if (kept.empty()) return std::nullopt;
  order.insert(order.end(), kept.begin(), kept.end());
  const LinearSystem sys = Linearize(terms, order, layouts);
  int m = 0;
  for (double* b : marginalised) m += layouts.at(b).size;
  const int n = static_cast<int>(sys.g.size()) - m;

  // Schur complement: H* = H_kk - H_km H_mm^-1 H_mk, g* = g_k - H_km H_mm^-1 g_m. H_mm is
  // inverted through its eigen-decomposition so that a direction the terms do not constrain
  // (a landmark seen once, by a line) contributes nothing instead of blowing up.
  const Eigen::MatrixXd H_mm = 0.5 * (sys.H.topLeftCorner(m, m) + sys.H.topLeftCorner(m, m).transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es_m(H_mm);
  Eigen::VectorXd inv_ev = es_m.eigenvalues();
  for (int i = 0; i < inv_ev.size(); ++i) inv_ev[i] = inv_ev[i] > min_eigenvalue ? 1.0 / inv_ev[i] : 0.0;
  const Eigen::MatrixXd H_mm_inv = es_m.eigenvectors() * inv_ev.asDiagonal() * es_m.eigenvectors().transpose();
  const Eigen::MatrixXd H_km = sys.H.bottomLeftCorner(n, m);
  Eigen::MatrixXd H_star = sys.H.bottomRightCorner(n, n) - H_km * H_mm_inv * H_km.transpose();
  H_star = 0.5 * (H_star + H_star.transpose());
  const Eigen::VectorXd g_star = sys.g.tail(n) - H_km * H_mm_inv * sys.g.head(m);

  // H* = V D V^T -> S = D^1/2 V^T, r0 = D^-1/2 V^T g* (directions with D ~ 0 are dropped).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H_star);
  std::vector<int> keep;
  const double scale = std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
  for (int i = 0; i < n; ++i) {
    if (es.eigenvalues()[i] > min_eigenvalue * scale) keep.push_back(i);
  }
  if (keep.empty()) return std::nullopt;
  MarginalPrior prior;
  prior.blocks = kept;
  prior.x0.resize(n);
  for (size_t k = 0; k < kept.size(); ++k) {
    const BlockLayout l = layouts.at(kept[k]);
    prior.layouts.push_back(l);
    for (int i = 0; i < l.size; ++i) prior.x0[sys.offsets[marginalised.size() + k] - m + i] = kept[k][i];
  }
  prior.sqrt_information.resize(static_cast<int>(keep.size()), n);
  prior.r0.resize(static_cast<int>(keep.size()));
  for (size_t r = 0; r < keep.size(); ++r) {
    const double ev = es.eigenvalues()[keep[r]];
    const Eigen::VectorXd v = es.eigenvectors().col(keep[r]);
    prior.sqrt_information.row(static_cast<int>(r)) = std::sqrt(ev) * v.transpose();
    prior.r0[static_cast<int>(r)] = v.dot(g_star) / std::sqrt(ev);
  }
  return prior;
}

}  // namespace rl::slam
