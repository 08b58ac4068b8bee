#include "tests/helpers/sim_scenes.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tests/helpers/test_paths.h"

namespace rl::sim::testing {

World StraightStreet() {
  World w;
  w.name = "street";
  w.origin = {53.5, 10.0};
  Road road{"road", "residential", {{0.0, 0.0}, {200.0, 0.0}, {400.0, 0.0}}, 10.0, 8.3, true, false};
  w.roads.push_back(road);
  int id = 0;
  for (double x = 5.0; x < 400.0; x += 10.0) {
    w.points.push_back({"pole_" + std::to_string(++id), LandmarkClass::kPole, {x, 6.0}, 0.1});
    w.points.push_back({"pole_" + std::to_string(++id), LandmarkClass::kPole, {x, -6.0}, 0.1});
  }
  w.lines.push_back({"wall_1", LandmarkClass::kWall, {{100.0, 12.0}, {200.0, 12.0}}, true});
  w.boxes.push_back({"parked_car_1", "parked_car", SE2(150.0, -4.0, 0.0), 4.5, 1.8});
  return w;
}

World PoleBehindWall(bool with_wall) {
  World w;
  w.name = "pole_behind_wall";
  w.origin = {53.5, 10.0};
  w.points.push_back({"pole", LandmarkClass::kPole, {20.0, 0.0}, 0.1});
  if (with_wall) w.lines.push_back({"wall", LandmarkClass::kWall, {{10.0, -5.0}, {10.0, 5.0}}, true});
  return w;
}

VehicleState StateAt(double x_m, double y_m, double yaw_rad, double vx_mps, double vy_mps, double yaw_rate_radps) {
  VehicleState s;
  s.T_map_vehicle = SE2(x_m, y_m, yaw_rad);
  s.vx_mps = vx_mps;
  s.vy_mps = vy_mps;
  s.yaw_rate_radps = yaw_rate_radps;
  s.speed_mps = std::hypot(vx_mps, vy_mps);
  return s;
}

SensorInfo FrontRadar(int id) {
  const RadarSpec spec;
  SensorInfo s;
  s.id = SensorId(id);
  s.type = SensorType::kRadar;
  s.type_name = "radar";
  s.fov_rad = spec.fov_rad;
  s.max_range_m = spec.max_range_m;
  return s;
}

int RunDrivesim(const std::vector<std::string>& args, std::string* output) {
  std::string cmd = rl::testing::BinaryDir() + "/bin/drivesim";
  for (const auto& a : args) cmd += " '" + a + "'";
  const std::string log = rl::testing::MakeTempDir("rl_drivesim_log") + "/out.txt";
  cmd += " > '" + log + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (output != nullptr) *output = ReadFileBytes(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rl::sim::testing
