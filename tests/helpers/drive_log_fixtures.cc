#include "tests/helpers/drive_log_fixtures.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tests/helpers/test_paths.h"

namespace rl::testing {

DriveInfo SmallDriveInfo() {
  DriveInfo info;
  info.name = "small-test-drive";
  info.origin = {53.576, 9.9558};
  info.vehicle.kind = "car";
  info.vehicle.wheelbase_m = 2.6;
  auto add = [&](int id, SensorType type, SE2 mount) -> SensorInfo& {
    SensorInfo s;
    s.id = SensorId(id);
    s.type = type;
    s.type_name = std::string(SensorTypeName(type));
    s.T_vehicle_sensor = mount;
    info.sensors.push_back(s);
    return info.sensors.back();
  };
  for (int id : {1, 2}) {
    SensorInfo& r = add(id, SensorType::kRadar, SE2(3.66, id == 1 ? -0.87 : 0.87,
                                                     id == 1 ? -1.484 : 1.484));
    r.fov_rad = 2.09;
    r.max_range_m = 100.0;
    r.sigma_range_m = 0.15;
    r.sigma_azimuth_rad = 0.0087;
    r.sigma_doppler_mps = 0.03;
  }
  add(10, SensorType::kLidar, SE2(1.2, 0.0, 0.0)).max_range_m = 60.0;
  add(20, SensorType::kCamera, SE2(1.8, 0.0, 0.0));
  add(30, SensorType::kGnss, SE2(1.0, 0.0, 0.0));
  add(40, SensorType::kWheel, SE2());
  add(41, SensorType::kImu, SE2());
  return info;
}

std::string SmallRadarCsv() {
  return "t,sensor,range,azimuth,doppler,rcs,label\n"
         "10.00,1,12.5,0.10,-3.25,-10.5,static\n"
         "10.00,1,20.0,-0.25,-2.5,,moving\n"
         "10.02,2,8.0,0.5,-1.0,-5,static\n"
         "10.05,1,13.0,0.11,-3.2,-11,static\n"
         "10.05,1,21.0,-0.2,-2.4,-12,\n"
         "10.05,1,5.5,0.7,-0.5,3.5,static\n"
         "10.07,2,9.0,0.45,-1.1,-6,static\n";
}

std::string SmallWheelCsv() {
  return "t,speed,yaw_rate\n"
         "10.00,5.0,0.01\n"
         "10.01,5.1,\n"
         "10.02,5.2,0.02\n";
}

std::string SmallImuCsv() {
  return "t,yaw_rate,ax,ay\n"
         "10.000,0.011,0.2,-0.1\n"
         "10.005,0.012,0.21,-0.11\n"
         "10.010,0.013,,\n";
}

std::string SmallGnssCsv() {
  return "t,lat,lon,sigma_h\n"
         "10.0,53.576001,9.955801,2.5\n"
         "11.0,53.576010,9.955850,\n";
}

std::string SmallLandmarksCsv() {
  return "t,sensor,kind,x0,y0,x1,y1,sigma,class,id\n"
         "10.0,10,point,5.0,1.0,,,0.1,pole,lamp-7\n"
         "10.0,20,line,2.0,-1.5,12.0,-1.6,0.05,lane_marking,\n"
         "10.1,10,point,7.5,-2.0,,,,tree,\n";
}

std::string SmallTruthCsv() {
  return "t,east,north,yaw,vx,vy,yaw_rate\n"
         "10.00,100.0,200.0,0.5,5.0,0.01,0.01\n"
         "10.01,100.044,200.024,0.5001,5.1,0.01,0.01\n"
         "10.02,100.088,200.048,0.5002,5.2,0.01,0.02\n";
}

std::string SmallPosesCsv() {
  return "t,east,north,yaw,cov_ee,cov_en,cov_nn,cov_yy,source\n"
         "10.0,100.1,200.1,0.51,0.04,0.001,0.05,0.0001,graph\n"
         "10.1,100.6,200.4,0.52,,,,,odometry\n";
}

std::string SmallOdometryCsv() {
  return "t,vx,vy,yaw_rate,status\n"
         "10.05,5.0,0.02,0.011,ok\n"
         "10.10,5.1,0.01,0.012,predicted\n"
         "10.15,5.1,0.0,0.0,failed\n";
}

std::string SmallFeaturesCsv() {
  return "t,kind,x0,y0,x1,y1,sigma,n_points\n"
         "10.5,point,4.0,1.0,,,0.2,12\n"
         "10.5,line,-2.0,3.0,8.0,3.1,0.1,40\n"
         "11.0,point,3.0,1.2,,,,\n";
}

void WriteFileOrDie(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) {
    std::cerr << "cannot write " << path << "\n";
    std::abort();
  }
}

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "cannot read " << path << "\n";
    std::abort();
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string WriteSmallDrive(const std::string& dir) {
  std::filesystem::create_directories(dir);
  // drive.json written by hand (not by the writer under test).
  WriteFileOrDie(dir + "/drive.json", R"({
  "format": "rl-drive/1",
  "name": "small-test-drive",
  "origin": {"lat": 53.576, "lon": 9.9558},
  "vehicle": {"kind": "car", "wheelbase_m": 2.6},
  "sensors": [
    {"id": 1, "type": "radar", "x": 3.66, "y": -0.87, "yaw": -1.484,
     "fov_rad": 2.09, "max_range_m": 100.0,
     "sigma_range_m": 0.15, "sigma_azimuth_rad": 0.0087, "sigma_doppler_mps": 0.03},
    {"id": 2, "type": "radar", "x": 3.66, "y": 0.87, "yaw": 1.484,
     "fov_rad": 2.09, "max_range_m": 100.0,
     "sigma_range_m": 0.15, "sigma_azimuth_rad": 0.0087, "sigma_doppler_mps": 0.03},
    {"id": 10, "type": "lidar",  "x": 1.2, "y": 0.0, "yaw": 0.0, "max_range_m": 60.0},
    {"id": 20, "type": "camera", "x": 1.8, "y": 0.0, "yaw": 0.0},
    {"id": 30, "type": "gnss",   "x": 1.0, "y": 0.0, "yaw": 0.0},
    {"id": 40, "type": "wheel"}, {"id": 41, "type": "imu"}
  ]
}
)");
  WriteFileOrDie(dir + "/radar.csv", SmallRadarCsv());
  WriteFileOrDie(dir + "/wheel.csv", SmallWheelCsv());
  WriteFileOrDie(dir + "/imu.csv", SmallImuCsv());
  WriteFileOrDie(dir + "/gnss.csv", SmallGnssCsv());
  WriteFileOrDie(dir + "/landmarks.csv", SmallLandmarksCsv());
  WriteFileOrDie(dir + "/truth.csv", SmallTruthCsv());
  WriteFileOrDie(dir + "/poses.csv", SmallPosesCsv());
  WriteFileOrDie(dir + "/odometry.csv", SmallOdometryCsv());
  WriteFileOrDie(dir + "/features.csv", SmallFeaturesCsv());
  return dir;
}

std::vector<std::string> RealDriveDirs() {
  std::vector<std::string> dirs;
  const std::string data = SharedDataDir();
  if (data.empty()) return dirs;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(data + "/drives", ec)) {
    if (entry.is_directory() && std::filesystem::exists(entry.path() / "drive.json")) {
      dirs.push_back(entry.path().string());
    }
  }
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

}  // namespace rl::testing
