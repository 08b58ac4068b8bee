#pragma once

// A hand-written SVG plot (no plotting library): the range and azimuth histograms of several
// drives side by side, one coloured polyline per drive.

#include <string>
#include <vector>

#include "common/status.h"
#include "localizer/sim/realism.h"

namespace rl::sim {

std::string ComparisonSvg(const std::vector<RealismStats>& stats, const RealismOptions& options);
Status WriteComparisonSvg(const std::string& path, const std::vector<RealismStats>& stats,
                          const RealismOptions& options);

}  // namespace rl::sim
