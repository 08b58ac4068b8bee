#include "localizer/slam/marginalization.h"

#include <algorithm>
#include <map>
#include <unordered_set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/status.h"

namespace rl::slam {

bool EvaluateWeighted(const ResidualTerm& term, Eigen::VectorXd* r, std::vector<RowMajorMatrix>* jac) {
  const int m = term.cost->num_residuals();
  const auto& sizes = term.cost->parameter_block_sizes();
  jac->resize(term.blocks.size());
  std::vector<double*> jac_ptr(term.blocks.size());
  for (size_t k = 0; k < term.blocks.size(); ++k) {
    (*jac)[k].resize(m, sizes[k]);
    jac_ptr[k] = (*jac)[k].data();
  }
  r->resize(m);
  std::vector<const double*> params(term.blocks.begin(), term.blocks.end());
  if (!term.cost->Evaluate(params.data(), r->data(), jac_ptr.data())) return false;
  if (term.loss != nullptr) {
    double rho[3];
    term.loss->Evaluate(r->squaredNorm(), rho);
    if (rho[1] <= 0.0) return false;
    const double w = std::sqrt(rho[1]);
    *r *= w;
    for (auto& j : *jac) j *= w;
  }
  return true;
}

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
  Eigen::VectorXd r;
  std::vector<RowMajorMatrix> jac;
  for (const ResidualTerm& term : terms) {
    if (!EvaluateWeighted(term, &r, &jac)) continue;
    const auto& sizes = term.cost->parameter_block_sizes();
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

std::optional<LinearSystem> LinearizeEliminated(const std::vector<ResidualTerm>& terms,
                                                const std::vector<double*>& kept,
                                                const std::unordered_map<double*, BlockLayout>& layouts,
                                                double regularisation) {
  LinearSystem sys;
  sys.order = kept;
  std::unordered_map<double*, int> offset_of;
  int n = 0;
  for (double* b : kept) {
    sys.offsets.push_back(n);
    offset_of[b] = n;
    n += layouts.at(b).size;
  }
  sys.H = Eigen::MatrixXd::Zero(n, n);
  sys.g = Eigen::VectorXd::Zero(n);
  // Per eliminated block: its own information H_ee, its coupling H_ef to each kept block, g_e.
  struct Eliminated {
    Eigen::MatrixXd H_ee;
    Eigen::VectorXd g_e;
    std::map<int, Eigen::MatrixXd> H_ef;  // Offset of the kept block -> coupling.
  };
  std::unordered_map<double*, Eliminated> eliminated;
  // The eliminated blocks in the order the terms first name them: the Schur updates below run
  // in this order, not in the hash order of the block addresses, which changes from run to run
  // (address space layout) and with it the rounding of H and g.
  std::vector<double*> eliminated_order;
  Eigen::VectorXd r;
  std::vector<RowMajorMatrix> jac;
  for (const ResidualTerm& term : terms) {
    double* e_block = nullptr;
    for (double* b : term.blocks) {
      if (offset_of.count(b)) continue;
      if (e_block != nullptr && e_block != b) return std::nullopt;  // Two eliminated blocks in one term.
      e_block = b;
    }
    if (!EvaluateWeighted(term, &r, &jac)) continue;
    const auto& sizes = term.cost->parameter_block_sizes();
    Eliminated* e = nullptr;
    int e_index = -1;
    if (e_block != nullptr) {
      if (eliminated.count(e_block) == 0) eliminated_order.push_back(e_block);
      e = &eliminated[e_block];
      const int size = layouts.at(e_block).size;
      if (e->H_ee.size() == 0) {
        e->H_ee = Eigen::MatrixXd::Identity(size, size) * regularisation;
        e->g_e = Eigen::VectorXd::Zero(size);
      }
      for (size_t a = 0; a < term.blocks.size(); ++a) {
        if (term.blocks[a] == e_block) e_index = static_cast<int>(a);
      }
      e->H_ee += jac[e_index].transpose() * jac[e_index];
      e->g_e += jac[e_index].transpose() * r;
    }
    for (size_t a = 0; a < term.blocks.size(); ++a) {
      auto it_a = offset_of.find(term.blocks[a]);
      if (it_a == offset_of.end()) continue;
      sys.g.segment(it_a->second, sizes[a]) += jac[a].transpose() * r;
      if (e != nullptr) {
        Eigen::MatrixXd& c = e->H_ef[it_a->second];
        if (c.size() == 0) c = Eigen::MatrixXd::Zero(e->H_ee.rows(), sizes[a]);
        c += jac[e_index].transpose() * jac[a];
      }
      for (size_t b = 0; b < term.blocks.size(); ++b) {
        auto it_b = offset_of.find(term.blocks[b]);
        if (it_b == offset_of.end()) continue;
        sys.H.block(it_a->second, it_b->second, sizes[a], sizes[b]) += jac[a].transpose() * jac[b];
      }
    }
  }
  // H_ff -= H_fe H_ee^-1 H_ef, g_f -= H_fe H_ee^-1 g_e, one eliminated block at a time.
  for (double* block : eliminated_order) {
    const Eliminated& e = eliminated.at(block);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(e.H_ee);
    if (ldlt.info() != Eigen::Success) return std::nullopt;
    for (const auto& [off_a, c_a] : e.H_ef) {
      const Eigen::MatrixXd X = ldlt.solve(c_a);  // H_ee^-1 H_ea.
      sys.g.segment(off_a, c_a.cols()) -= X.transpose() * e.g_e;
      for (const auto& [off_b, c_b] : e.H_ef) {
        sys.H.block(off_a, off_b, c_a.cols(), c_b.cols()) -= X.transpose() * c_b;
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

  // H* = P^T L D L^T P (pivoted LDLT, a third of a Cholesky's work instead of an
  // eigen-decomposition) -> S = D^1/2 L^T P, r0 = D^-1/2 L^-1 P g*. Pivots with D ~ 0 are
  // directions without information: dropped. Where LDLT fails (indefinite by round-off beyond
  // the threshold) the eigen-decomposition H* = V D V^T, S = D^1/2 V^T, r0 = D^-1/2 V^T g*.
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> r0;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(H_star);
  const Eigen::VectorXd D = ldlt.vectorD();
  const double d_scale = std::max(1.0, D.cwiseAbs().maxCoeff());
  if (ldlt.info() == Eigen::Success && D.minCoeff() > -min_eigenvalue * d_scale) {
    // L^T P as a matrix: row i of S is sqrt(D_i) (L^T P)_i.
    const Eigen::PermutationMatrix<Eigen::Dynamic> P(ldlt.transpositionsP());
    const Eigen::MatrixXd LtP = Eigen::MatrixXd(ldlt.matrixU()) * P;
    const Eigen::VectorXd y = ldlt.matrixL().solve(ldlt.transpositionsP() * g_star);
    for (int i = 0; i < n; ++i) {
      if (!(D[i] > min_eigenvalue * d_scale)) continue;
      rows.push_back(std::sqrt(D[i]) * LtP.row(i).transpose());
      r0.push_back(y[i] / std::sqrt(D[i]));
    }
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H_star);
    const double scale = std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
    for (int i = 0; i < n; ++i) {
      const double ev = es.eigenvalues()[i];
      if (!(ev > min_eigenvalue * scale)) continue;
      const Eigen::VectorXd v = es.eigenvectors().col(i);
      rows.push_back(std::sqrt(ev) * v);
      r0.push_back(v.dot(g_star) / std::sqrt(ev));
    }
  }
  if (rows.empty()) return std::nullopt;
  MarginalPrior prior;
  prior.blocks = kept;
  prior.x0.resize(n);
  for (size_t k = 0; k < kept.size(); ++k) {
    const BlockLayout l = layouts.at(kept[k]);
    prior.layouts.push_back(l);
    for (int i = 0; i < l.size; ++i) prior.x0[sys.offsets[marginalised.size() + k] - m + i] = kept[k][i];
  }
  prior.sqrt_information.resize(static_cast<int>(rows.size()), n);
  prior.r0.resize(static_cast<int>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    prior.sqrt_information.row(static_cast<int>(i)) = rows[i].transpose();
    prior.r0[static_cast<int>(i)] = r0[i];
  }
  return prior;
}

}  // namespace rl::slam
