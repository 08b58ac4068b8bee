#pragma once

// Writes a simulated drive as a drive-log folder (rl-drive/1, through localizer/io) plus the
// simulator's evaluation files: world.geojson (the true world), truth_calibration.json (the true
// radar mountings) and sim.json (how the drive was made).

#include <string>

#include "common/json.h"
#include "common/status.h"
#include "localizer/sim/drive_simulator.h"

namespace rl::sim {

// `provenance` goes into sim.json as it is (command line, scenario, seed, options, sources).
Status WriteSimulatedDrive(const std::string& dir, const SimulatedDrive& drive,
                           const json::Value& provenance);

}  // namespace rl::sim
