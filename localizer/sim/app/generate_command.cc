// drivesim [generate]: simulates one drive and writes it as a drive-log folder.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/sim/app/commands.h"
#include "localizer/sim/app/drive_writer.h"
#include "localizer/sim/app/world_sources.h"
#include "localizer/sim/drive_simulator.h"
#include "localizer/sim/vehicle.h"

namespace rl::sim {

int RunGenerateCommand(int argc, const char* const* argv) {
  std::string scenario = "city", vehicle_kind = "car", out, map_source;
  int64_t seed = 1;
  int64_t world_seed = -1;  // -1: the same as --seed.
  double duration_s = 120.0;
  DriveOptions defaults;
  double gnss_rate_hz = defaults.gnss.rate_hz;
  double map_sigma_m = defaults.map_errors.sigma_m, map_missing = defaults.map_errors.missing_rate;
  double map_gone = defaults.map_errors.gone_rate, map_moved = defaults.map_errors.moved_rate;
  bool quiet = false, no_lidar = false, no_camera = false;
  double route_area_m = 0.0;
  std::string route_center;
  FlagParser flags("drivesim",
                   "Simulates a drive (rl-drive/1): radar, lidar and camera landmarks, wheel, IMU, GNSS, 100 Hz "
                   "truth, the prior map (map.geojson, with map errors), the true world (world.geojson) and the "
                   "true radar mountings (truth_calibration.json). Same seed, same bytes.\n"
                   "Other commands: drivesim make-world --help, drivesim compare --help.");
  flags.AddString("scenario", &scenario, "city (Hamburg OSM), terminal (procedural container terminal) or karlsruhe (Lanelet2 example map)");
  flags.AddString("vehicle", &vehicle_kind, "car (6 radars) or truck (4 radars)");
  flags.AddInt("seed", &seed, "random seed: route, traffic, noise, calibration (and the world, unless --world-seed)");
  flags.AddInt("world-seed", &world_seed,
               "random seed of the world (parked cars, scatterers) and of the prior map's errors; default: --seed. "
               "Drives with one --world-seed and different --seed share world.geojson and map.geojson");
  flags.AddDouble("duration", &duration_s, "drive length in seconds");
  flags.AddString("out", &out, "output folder (created; existing files are overwritten)", true);
  flags.AddString("map", &map_source, "world source: OSM GeoJSON (city) or Lanelet2 OSM XML (karlsruhe); default: the bundled excerpt");
  flags.AddDouble("route-area-m", &route_area_m,
                  "keep the route within this radius (m) of --route-center: drives of one --world-seed with different "
                  "--seed then share streets, as a fleet serving one district; 0: the whole road network");
  flags.AddString("route-center", &route_center,
                  "centre of --route-area-m as EAST,NORTH in the world frame (m); default: the middle of the roads");
  flags.AddDouble("gnss-rate", &gnss_rate_hz, "GNSS fix rate, 1-10 Hz");
  flags.AddDouble("map-sigma", &map_sigma_m, "prior map position noise, 1 sigma per axis (m)");
  flags.AddDouble("map-missing", &map_missing, "share of world landmarks missing from the prior map");
  flags.AddDouble("map-gone", &map_gone, "share of map landmarks no longer in the world (poles, trees, fences)");
  flags.AddDouble("map-moved", &map_moved, "share of landmarks moved 1-3 m since the survey (poles, trees, fences)");
  flags.AddBool("no-lidar", &no_lidar, "leave out the lidar landmarks");
  flags.AddBool("no-camera", &no_camera, "leave out the camera lane markings");
  flags.AddBool("quiet", &quiet, "no progress output");
  bool help = false;
  if (Status s = flags.Parse(argc, argv, &help); !s.ok()) {
    std::cerr << "drivesim: " << s.message() << "\n\n" << flags.Usage();
    return 2;
  }
  if (help) {
    std::cout << flags.Usage();
    return 0;
  }
  if (seed < 0) {
    std::cerr << "drivesim: --seed must be non-negative\n";
    return 2;
  }
  if (world_seed < -1) {
    std::cerr << "drivesim: --world-seed must be non-negative\n";
    return 2;
  }
  const auto t_start = std::chrono::steady_clock::now();
  auto vehicle = MakeVehicle(vehicle_kind);
  if (!vehicle.ok()) {
    std::cerr << "drivesim: " << vehicle.status().message() << "\n";
    return 2;
  }
  if (scenario != "city" && scenario != "terminal" && scenario != "karlsruhe") {
    std::cerr << "drivesim: --scenario: unknown scenario '" << scenario << "' (city, terminal, karlsruhe)\n";
    return 2;
  }
  DriveOptions options = DefaultDriveOptions(scenario, vehicle_kind);
  options.name = scenario + "-" + vehicle_kind + "-seed" + std::to_string(seed);
  options.seed = static_cast<uint64_t>(seed);
  if (world_seed >= 0) {
    options.world_seed = static_cast<uint64_t>(world_seed);
    options.name += "-world" + std::to_string(world_seed);
  }
  options.duration_s = duration_s;
  options.route_area_radius_m = route_area_m;
  if (!route_center.empty()) {
    double east_m = 0.0, north_m = 0.0;
    char tail = 0;
    if (std::sscanf(route_center.c_str(), "%lf,%lf%c", &east_m, &north_m, &tail) != 2) {
      std::cerr << "drivesim: --route-center must be EAST,NORTH in metres, got '" << route_center << "'\n";
      return 2;
    }
    options.route_area_center_m = Eigen::Vector2d(east_m, north_m);
  }
  options.gnss.rate_hz = gnss_rate_hz;
  options.map_errors.sigma_m = map_sigma_m;
  options.map_errors.missing_rate = map_missing;
  options.map_errors.gone_rate = map_gone;
  options.map_errors.moved_rate = map_moved;
  options.lidar_enabled = !no_lidar;
  options.camera_enabled = !no_camera;
  if (Status s = options.Validate(); !s.ok()) {
    std::cerr << "drivesim: " << s.message() << "\n";
    return 2;
  }
  std::string used_source;
  auto world = LoadWorld(scenario, map_source, options.WorldSeed(), &used_source);
  if (!world.ok()) {
    std::cerr << "drivesim: " << world.status().message() << "\n";
    return 1;
  }
  if (!quiet) {
    std::cerr << "drivesim: world '" << scenario << "' from " << used_source << ": " << world->points.size()
              << " point landmarks, " << world->lines.size() << " line landmarks, " << world->boxes.size()
              << " parked objects, " << world->roads.size() << " roads\n";
  }
  int last_percent = -1;
  auto progress = [&](double f) {
    const int p = static_cast<int>(f * 100.0);
    if (quiet || p / 10 == last_percent / 10) return;
    last_percent = p;
    std::cerr << "drivesim: simulating " << p << " %\n";
  };
  auto drive = SimulateDrive(std::move(*world), *vehicle, options, progress);
  if (!drive.ok()) {
    std::cerr << "drivesim: " << drive.status().message() << "\n";
    return 1;
  }
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  json::Value provenance = json::Value::MakeObject();
  provenance["generator"] = "drivesim";
  provenance["scenario"] = scenario;
  provenance["vehicle"] = vehicle_kind;
  provenance["seed"] = static_cast<double>(seed);
  if (options.world_seed) provenance["world_seed"] = static_cast<double>(*options.world_seed);
  provenance["duration_s"] = duration_s;
  if (route_area_m > 0.0) provenance["route_area_m"] = route_area_m;
  if (!route_center.empty()) provenance["route_center"] = route_center;
  provenance["world_source"] = used_source.empty() ? "procedural" : used_source.substr(used_source.find_last_of('/') + 1);
  provenance["route_length_m"] = std::round(drive->route_length_m * 10.0) / 10.0;
  provenance["distance_driven_m"] = std::round(drive->distance_driven_m * 10.0) / 10.0;
  provenance["traffic_actors"] = drive->num_traffic_actors;
  json::Value errs = json::Value::MakeObject();
  errs["sigma_m"] = map_sigma_m;
  errs["missing_rate"] = map_missing;
  errs["gone_rate"] = map_gone;
  errs["moved_rate"] = map_moved;
  provenance["map_errors"] = errs;
  size_t detections = 0;
  for (const auto& s : drive->radar) detections += s.detections.size();
  json::Value counts = json::Value::MakeObject();
  counts["radar_scans"] = static_cast<double>(drive->radar.size());
  counts["radar_detections"] = static_cast<double>(detections);
  counts["landmark_observations"] = static_cast<double>(drive->landmarks.size());
  counts["prior_map_landmarks"] = static_cast<double>(drive->prior_map.map.size());
  counts["gone_from_world"] = static_cast<double>(drive->prior_map.gone.size());
  provenance["counts"] = counts;
  if (Status s = WriteSimulatedDrive(out, *drive, provenance); !s.ok()) {
    std::cerr << "drivesim: " << s.message() << "\n";
    return 1;
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (!quiet) {
    std::cerr << "drivesim: wrote " << out << ": " << drive->radar.size() << " radar scans, " << detections
              << " detections, " << drive->landmarks.size() << " landmark observations, "
              << drive->truth.size() << " truth samples; " << std::round(drive->distance_driven_m) << " m driven; "
              << "simulated in " << std::round(sim_s * 10) / 10 << " s, total " << std::round(total_s * 10) / 10
              << " s\n";
  }
  return 0;
}

}  // namespace rl::sim
