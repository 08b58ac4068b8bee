#pragma once

// Weighted least-squares rigid alignment in the plane (2D Kabsch/Umeyama without scale):
// the T_to_from minimising sum_i w_i |to_i - T from_i|^2. Used to initialise the localizer from
// GNSS fixes or identified landmarks against the dead reckoning.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/se2.h"

namespace rl::slam {

// Returns nullopt for fewer than 2 pairs or a degenerate (all-coincident) `from`. `fixed_yaw`
// aligns the translation only. `rms_m` receives the weighted RMS residual.
std::optional<SE2> AlignRigid2D(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                                const std::vector<double>& weights, std::optional<double> fixed_yaw = std::nullopt,
                                double* rms_m = nullptr);

}  // namespace rl::slam
