#pragma once

// A procedural container terminal, after the paper's Hamburg harbour scenario: blocks of
// container stacks (walls along the stack faces, corners at their ends) in a grid of 20 m
// driving lanes, light masts (poles) at the lane crossings and along the lanes, the quay edge
// (curb) along the water, parked containers and trailers along the lanes (not in the map),
// scatterers (twistlocks, lashing gear) along the stack faces.

#include <cstdint>

#include "common/status.h"
#include "localizer/sim/world.h"

namespace rl::sim {

struct TerminalWorldOptions {
  int blocks_x = 6;                // Blocks along the quay...
  int blocks_y = 4;                // ...and inland.
  double bay_length_m = 12.2;      // One 40 ft container.
  int bays_per_block = 5;
  double block_depth_m = 26.0;     // Ten container rows.
  double lane_width_m = 20.0;
  double empty_bay_rate = 0.12;    // Bays without a stack (the terminal is not full).
  double parked_per_block = 1.0;   // Parked containers/trailers per block (not in the map).
  uint64_t seed = 1;
  Status Validate() const;
};

StatusOr<World> BuildTerminalWorld(const TerminalWorldOptions& options);

}  // namespace rl::sim
