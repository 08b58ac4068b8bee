#pragma once

// SVG figures of a localization run: the CDF of the errors (paper Fig. 5) and the driven path
// coloured by the absolute error, with the radar odometry's path (Fig. 4). Plain SVG text.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "localizer/eval/localization_eval.h"

namespace rl::eval {

std::string ErrorCdfSvg(const LocalizationEval& eval, const std::string& title);

// `estimate` is drawn thin grey, `odometry` blue; the reference path is coloured by the
// absolute error (green 0 m, yellow 0.5 m, red >= `max_color_error_m`).
std::string ErrorPathSvg(const LocalizationEval& eval, const std::vector<Eigen::Vector2d>& estimate,
                         const std::vector<Eigen::Vector2d>& odometry, const std::string& title,
                         double max_color_error_m = 1.0);

}  // namespace rl::eval
