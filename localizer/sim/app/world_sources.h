#pragma once

// Reads the world of a scenario from its source file (the app's only world I/O).

#include <cstdint>
#include <string>

#include "common/status.h"
#include "localizer/sim/world.h"

namespace rl::sim {

// The file a scenario reads by default: the bundled excerpt under localizer/sim/data, falling
// back to ../shared/data when the excerpt is missing. Empty for "terminal" (procedural).
std::string DefaultWorldSource(const std::string& scenario);

// Loads (or, for the terminal, generates) the world of a scenario. `source` overrides the default
// file ("" = default). Errors name the file and, when it is missing, the --map option.
StatusOr<World> LoadWorld(const std::string& scenario, const std::string& source, uint64_t seed,
                          std::string* used_source);

}  // namespace rl::sim
