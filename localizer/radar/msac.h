#pragma once

// Generic MSAC (M-estimator sample consensus; Torr & Zisserman, "MLESAC: A new robust estimator
// with application to estimating image geometry", CVIU 2000). Like RANSAC, but a hypothesis is
// scored by the truncated quadratic cost sum_i min(r_i^2, T_i^2) instead of the inlier count,
// which prefers the hypothesis that fits its inliers best. Header-only and allocation-light, so
// that callers with any model type can use it (Step 2 of the radar odometry uses a 2D model).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace rl::radar {

struct MsacOptions {
  int max_iterations = 100;     // Upper bound on hypotheses; more = robust to more outliers.
  double confidence = 0.999;    // Stop early once an outlier-free sample was drawn with this
                                // probability (adaptive count from the best inlier ratio).
  uint32_t seed = 42;           // Runs are reproducible.
};

template <typename Model>
struct MsacResult {
  std::optional<Model> model;
  std::vector<int> inliers;     // Indices with r_i^2 <= T_i^2 under the best model.
  double cost = std::numeric_limits<double>::infinity();
  int iterations = 0;
};

// A small, portable PRNG (SplitMix64) so results do not depend on the standard library.
class MsacRandom {
 public:
  explicit MsacRandom(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  int Uniform(int n) { return static_cast<int>(Next() % static_cast<uint64_t>(n)); }

 private:
  uint64_t state_;
};

// fit(const int* sample, int sample_size) -> std::optional<Model> (nullopt: degenerate sample);
// residual_sq(const Model&, int i) -> r_i^2; threshold_sq[i] = T_i^2.
template <typename Model, typename FitFn, typename ResidualFn>
MsacResult<Model> RunMsac(int num_points, int sample_size, const std::vector<double>& threshold_sq,
                          const MsacOptions& options, FitFn fit, ResidualFn residual_sq) {
  MsacResult<Model> result;
  if (num_points < sample_size || sample_size <= 0) return result;
  MsacRandom rng(options.seed);
  std::vector<int> sample(sample_size);
  int needed = options.max_iterations;
  int best_inliers = 0;
  int it = 0;
  for (; it < needed && it < options.max_iterations; ++it) {
    // Distinct random indices.
    for (int k = 0; k < sample_size; ++k) {
      int idx;
      bool duplicate;
      do {
        idx = rng.Uniform(num_points);
        duplicate = std::find(sample.begin(), sample.begin() + k, idx) != sample.begin() + k;
      } while (duplicate);
      sample[k] = idx;
    }
    std::optional<Model> model = fit(sample.data(), sample_size);
    if (!model) continue;
    double cost = 0.0;
    int inliers = 0;
    for (int i = 0; i < num_points && cost < result.cost; ++i) {
      const double r2 = residual_sq(*model, i);
      if (r2 <= threshold_sq[i]) {
        cost += r2;
        ++inliers;
      } else {
        cost += threshold_sq[i];
      }
    }
    if (cost < result.cost) {
      result.cost = cost;
      result.model = model;
      best_inliers = inliers;
      // Adaptive number of iterations (Hartley & Zisserman, Eq. 4.18).
      const double w = static_cast<double>(best_inliers) / num_points;
      const double p_good = std::pow(w, sample_size);
      if (p_good >= 1.0 - 1e-12) {
        needed = it + 1;
      } else if (p_good > 0.0) {
        needed = std::min<double>(options.max_iterations,
                                  std::ceil(std::log(1.0 - options.confidence) /
                                            std::log(1.0 - p_good)));
      }
    }
  }
  result.iterations = it;
  if (result.model) {
    for (int i = 0; i < num_points; ++i) {
      if (residual_sq(*result.model, i) <= threshold_sq[i]) result.inliers.push_back(i);
    }
  }
  return result;
}

}  // namespace rl::radar
