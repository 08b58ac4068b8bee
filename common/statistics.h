#pragma once

// Small order statistics shared by the modules (pure, header-only).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace rl {

// The upper median: element n / 2 of the sorted values (for an even count the larger of the two
// middle ones, so the result is always one of the values). 0 for no values. Linear time.
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace rl
