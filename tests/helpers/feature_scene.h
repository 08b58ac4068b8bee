#pragma once

// Synthetic point scenes for the radar feature tests (OPTICS, line MSAC, features) and the
// scikit-learn comparison: blobs, noisy segments, clutter, and a runner for the python
// reference scripts in tests/localizer/radar/.

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rl::testing {

// n points around `center`, isotropic Gaussian with sigma_m.
std::vector<Eigen::Vector2d> GaussianBlob(const Eigen::Vector2d& center, double sigma_m, int n,
                                          std::mt19937* rng);
// n points uniformly along the segment a-b, perpendicular Gaussian noise sigma_m.
std::vector<Eigen::Vector2d> NoisySegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                          double sigma_m, int n, std::mt19937* rng);
// n points uniform in the box [lo, hi].
std::vector<Eigen::Vector2d> UniformClutter(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                            int n, std::mt19937* rng);
void Append(const std::vector<Eigen::Vector2d>& more, std::vector<Eigen::Vector2d>* points);

// Writes `x,y` rows with 17 significant digits.
void WritePointsCsv(const std::string& path, const std::vector<Eigen::Vector2d>& points);

// Runs /usr/bin/python3 SCRIPT ARGS... (script relative to tests/localizer/radar/); returns the
// exit status and puts stderr+stdout into *output.
int RunPythonReference(const std::string& script, const std::vector<std::string>& args,
                       std::string* output);

// Reads a CSV with a header into rows of strings.
std::vector<std::vector<std::string>> ReadCsvRows(const std::string& path,
                                                  std::vector<std::string>* header);

}  // namespace rl::testing
