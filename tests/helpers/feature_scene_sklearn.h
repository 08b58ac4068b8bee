#pragma once

// Runs scikit-learn's OPTICS (optics_reference.py) on the same points and compares ordering,
// reachability, core distances, predecessors and xi labels with localizer/radar/optics.h.
// Fails (does not skip) when /usr/bin/python3 has no scikit-learn: the reference is required.

#include <vector>

#include <Eigen/Core>

namespace rl::radar {

void ExpectOpticsMatchesScikitLearn(const std::vector<Eigen::Vector2d>& points, int min_samples,
                                    double max_eps_m, double xi);

}  // namespace rl::radar
