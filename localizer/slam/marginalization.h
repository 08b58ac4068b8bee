#pragma once

// Marginalisation of states leaving the sliding window by the Schur complement on the
// linearised system (Gauss-Newton normal equations), as in sliding-window smoothers
// (Sibley et al., "Sliding window filter with application to planetary landing", JFR 2010).
// The result is a LinearPriorCost on the states that remain (the Markov blanket).

#include <optional>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "localizer/slam/factors.h"

namespace rl::slam {

// One residual block of the problem as Ceres holds it.
struct ResidualTerm {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;  // nullptr: squared loss.
  std::vector<double*> blocks;
};

// The normal equations H dx = -g of sum_k rho(|r_k(x0 + dx)|^2) around the current values,
// over `order` (each block's layout from `layouts`). A robust loss enters through the first-order
// reweighting sqrt(rho'(s)) of residual and Jacobian.
struct LinearSystem {
  std::vector<double*> order;
  std::vector<int> offsets;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
};
LinearSystem Linearize(const std::vector<ResidualTerm>& terms, const std::vector<double*>& order,
                       const std::unordered_map<double*, BlockLayout>& layouts);

// The residual and Jacobians (row-major, one per block) of one term at the current values,
// reweighted by sqrt(rho') of its robust loss. False where the term does not count (the cost
// fails to evaluate, or the loss gives it no weight).
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
bool EvaluateWeighted(const ResidualTerm& term, Eigen::VectorXd* r, std::vector<RowMajorMatrix>* jacobians);

// Information H_ff of the blocks `kept` after eliminating every other block the terms touch
// by the Schur complement, where the eliminated blocks are independent (no term touches two
// of them: the landmarks of a window without a marginal prior between them) so that each is
// eliminated on its own, O(k^2) for a landmark seen from k poses, instead of factorising the
// whole system. Terms that touch two eliminated blocks make it return nullopt.
std::optional<LinearSystem> LinearizeEliminated(const std::vector<ResidualTerm>& terms,
                                                const std::vector<double*>& kept,
                                                const std::unordered_map<double*, BlockLayout>& layouts,
                                                double regularisation = 1e-9);

struct MarginalPrior {
  std::vector<double*> blocks;          // The remaining blocks it constrains.
  std::vector<BlockLayout> layouts;
  Eigen::VectorXd x0;                   // Linearisation point.
  Eigen::MatrixXd sqrt_information;     // S with S^T S = H* (Schur complement).
  Eigen::VectorXd r0;                   // S^-T g*, so that |S dx + r0|^2 = dx^T H* dx + 2 g*^T dx + c.

  ceres::CostFunction* MakeCost() const;
};

// Eliminates `marginalised` from the system of `terms` (all terms touching them). Returns nullopt
// when no block remains. Directions with eigenvalue below `min_eigenvalue` (unobservable from
// these terms) are dropped from the prior instead of being made up.
std::optional<MarginalPrior> Marginalize(const std::vector<ResidualTerm>& terms,
                                         const std::vector<double*>& marginalised,
                                         const std::unordered_map<double*, BlockLayout>& layouts,
                                         double min_eigenvalue = 1e-9);

}  // namespace rl::slam
