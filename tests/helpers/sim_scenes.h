#pragma once

// Small hand-made worlds and states for the simulator tests: a straight street with poles, a
// wall and a parked car, whose ground truth every test can compute by hand.

#include <string>
#include <vector>

#include "localizer/sim/drive_simulator.h"
#include "localizer/sim/world.h"

namespace rl::sim::testing {

// A 400 m straight east-west road (y = 0) with poles every 10 m at y = +-6 m, a wall along
// y = 12 m from x = 100 to 200 and a parked car at (150, -4).
World StraightStreet();

// One pole at (20, 0) and, if with_wall, an occluding wall from (10, -5) to (10, 5) between it
// and the sensor at the origin looking along +x.
World PoleBehindWall(bool with_wall);

// A vehicle state at (x, y, yaw) with the given motion (t = 0).
VehicleState StateAt(double x_m, double y_m, double yaw_rad, double vx_mps, double vy_mps,
                     double yaw_rate_radps);

// A front radar (boresight +x) at the vehicle origin with the RadarScenes figures.
SensorInfo FrontRadar(int id = 1);

// Runs `drivesim` with the given arguments; returns its exit status (stdout/stderr to files in
// the output folder when out_dir is given).
int RunDrivesim(const std::vector<std::string>& args, std::string* output = nullptr);

// The bytes of a file ("" when missing).
std::string ReadFileBytes(const std::string& path);

}  // namespace rl::sim::testing
