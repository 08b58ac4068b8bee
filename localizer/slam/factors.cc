#include "localizer/slam/factors.h"

#include "common/status.h"

namespace rl::slam {

LinearPriorCost::LinearPriorCost(std::vector<BlockLayout> layouts, Eigen::VectorXd x0,
                                 Eigen::MatrixXd sqrt_information, Eigen::VectorXd r0)
    : layouts_(std::move(layouts)), x0_(std::move(x0)), sqrt_information_(std::move(sqrt_information)),
      r0_(std::move(r0)) {
  int offset = 0;
  for (const BlockLayout& l : layouts_) {
    offsets_.push_back(offset);
    mutable_parameter_block_sizes()->push_back(l.size);
    offset += l.size;
  }
  RL_CHECK(offset == x0_.size());
  RL_CHECK(sqrt_information_.cols() == offset);
  RL_CHECK(sqrt_information_.rows() == r0_.size());
  set_num_residuals(static_cast<int>(r0_.size()));
}

bool LinearPriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int n = static_cast<int>(x0_.size());
  Eigen::VectorXd dx(n);
  for (size_t k = 0; k < layouts_.size(); ++k) {
    for (int i = 0; i < layouts_[k].size; ++i) {
      double d = parameters[k][i] - x0_[offsets_[k] + i];
      if (i == layouts_[k].angle_index) d = WrapAngle(d);
      dx[offsets_[k] + i] = d;
    }
  }
  Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
  r = sqrt_information_ * dx + r0_;
  if (jacobians != nullptr) {
    for (size_t k = 0; k < layouts_.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(
          jacobians[k], num_residuals(), layouts_[k].size);
      j = sqrt_information_.middleCols(offsets_[k], layouts_[k].size);
    }
  }
  return true;
}

}  // namespace rl::slam
