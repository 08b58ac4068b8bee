// `localizer run --drive DIR --out DIR [--map FILE|http://HOST:PORT|none] [--sensors LIST]
// [--initial-pose E,N,YAW]`: graph-based localization (or, without a map, SLAM) of a drive, paper
// Sec. III-A. Writes poses.csv (20 Hz, with covariance), odometry.csv (when the radar odometry
// runs), landmarks.geojson (landmark states with their map association, and the new ones),
// map_associations.csv (every map association decision, for diagnosis) and run_summary.json,
// and prints the summary. With a map server (`--map http://...`) the map comes from its tiles
// around the vehicle and the observations of the drive go back to it (run_fleet.h).

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/app/run_fleet.h"
#include "localizer/app/run_inputs.h"
#include "localizer/app/run_map.h"
#include "localizer/app/run_outputs.h"
#include "localizer/io/drive_log.h"
#include "localizer/slam/graph_localizer.h"

namespace rl::app {
namespace {

struct RunArgs {
  std::string drive, out, map, sensors = "all", initial_pose, odometry, features, radar_line_model, radar_bias, map_line_gate, radar_calibration,
      radar_calibration_reference = "auto";
  int64_t window = 40;
  int64_t feature_threads = 0;
  double rate_hz = 20.0;
  bool quiet = false;
  bool map_consensus = false, no_map_consensus = false;
  // Map service (--map http://...).
  std::string map_cache, queue_dir, vehicle_id = "vehicle", drive_id, token;
  bool push = false, no_push = false;
  double map_wait_s = 10.0, flush_timeout_s = 10.0;
};

bool IsHttpUrl(const std::string& s) { return s.rfind("http://", 0) == 0; }

double UnixNowS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double ProcessCpuS() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace

int RunRunCommand(int argc, const char* const* argv) {
  RunArgs args;
  FlagParser flags("localizer run",
                   "Graph-based localization of a drive against a landmark map (paper Sec. III-A): a "
                   "sliding-window factor graph of odometry (radar, wheel, IMU), GNSS and landmark "
                   "observations (radar features, lidar/camera landmarks.csv) with the map prior. Without a "
                   "map: SLAM. Writes poses.csv, odometry.csv, landmarks.geojson, run_summary.json.");
  flags.AddString("drive", &args.drive, "drive folder (rl-drive/1)", true);
  flags.AddString("out", &args.out, "output folder (created)", true);
  flags.AddString("map", &args.map,
                  "prior map: drive-log GeoJSON, map database (*.sqlite), or a map server http://HOST:PORT "
                  "(tiles around the vehicle, disk cache; observations pushed back); default: the drive's "
                  "map; 'none': mapping mode");
  flags.AddString("sensors", &args.sensors, "sensors to use: any of radar,lidar,camera,wheel,imu,gnss, or all");
  flags.AddString("initial-pose", &args.initial_pose, "E,N,YAW: initial pose in the local frame (m, m, rad)");
  flags.AddInt("window", &args.window, "sliding window length P (poses)");
  flags.AddDouble("rate", &args.rate_hz, "graph update and output rate (Hz, >= 10)");
  flags.AddString("odometry", &args.odometry, "radar odometry file (odometry.csv) to use instead of computing it");
  flags.AddString("features", &args.features, "radar features file (features.csv) to use instead of computing them");
  flags.AddString("radar-calibration-reference", &args.radar_calibration_reference,
                  "auto | registration | radar: reference of the radar self-calibration (Step 3b). auto: the wheel "
                  "speed and gyro when wheel and imu are among --sensors and in the drive, else as registration; "
                  "registration: the radar odometry corrected by the yaw-rate error k vx and yaw-rate scale that "
                  "the registration of aggregated windows a few metres apart measures and the side velocity of "
                  "the vehicle model; radar: the radar odometry "
                  "as it is (which cannot see k vx or a common rotation)");
  flags.AddString("radar-calibration", &args.radar_calibration,
                  "radar calibration file (localizer calibrate, e.g. --reference wheel) for the radar odometry and "
                  "features instead of the self-calibration against the radar odometry");
  flags.AddInt("feature-threads", &args.feature_threads,
               "threads for the radar feature extraction (0: the cores, at most 2; same features for any count)");
  flags.AddString("radar-line-model", &args.radar_line_model,
                  "M,DEG: model error of radar line features across the line (m) and in direction (deg), added "
                  "to the fit's sigma in the line factor; the offset also widens the local association gate (default 2,8; "
                  "0,0: the fit's sigma alone)");
  flags.AddString("map-line-gate", &args.map_line_gate,
                  "M,DEG,F: map association of landmark lines: the map segment must overlap the line's extent within "
                  "M metres; radar lines must also differ in direction by at most DEG degrees and, with the map "
                  "segments that continue it, cover at least the fraction F of their extent (lidar and camera lines: "
                  "5.7 deg, any overlap) (default 2,2.9,0.4; 2,5.7,0: overlap only)");
  flags.AddString("radar-bias", &args.radar_bias,
                  "K,DELTA: 1-sigma priors of the radar odometry's systematic errors, estimated as a state of the graph "
                  "from the landmarks (what self-calibration cannot see): yaw rate k vx (K in deg/s per m/s) and side "
                  "velocity delta vx (DELTA in deg) (default 0,0: not estimated; e.g. 0.573,1)");
  flags.AddBool("quiet", &args.quiet, "no progress output");
  flags.AddBool("map-consensus", &args.map_consensus,
                "radar map associations must agree on one rigid correction of the window (map_consensus.h); default: "
                "on where no lidar is used");
  flags.AddBool("no-map-consensus", &args.no_map_consensus, "radar map associations are decided one by one");
  flags.AddString("map-cache", &args.map_cache, "tile cache folder for --map http:// (default: OUT/map_cache)");
  flags.AddDouble("map-wait", &args.map_wait_s, "seconds to wait for the map server before the first cycle");
  flags.AddBool("push", &args.push, "push observation batches to the map server (default with --map http://)");
  flags.AddBool("no-push", &args.no_push, "do not push observations");
  flags.AddString("queue-dir", &args.queue_dir, "on-disk upload queue (default: OUT/upload_queue)");
  flags.AddString("vehicle-id", &args.vehicle_id, "vehicle id in the observation batches");
  flags.AddString("drive-id", &args.drive_id, "drive id in the observation batches (default: the drive's name)");
  flags.AddString("token", &args.token, "vehicle bearer token (default: $RL_VEHICLE_TOKEN)");
  flags.AddDouble("flush-timeout", &args.flush_timeout_s, "seconds to wait at the end for the upload queue");
  if (const auto exit_code = ParseCommandFlags(flags, "localizer run", argc, argv)) return *exit_code;
  auto fail = [](const Status& s) {
    std::cerr << "localizer run: " << s.message() << "\n";
    return 1;
  };
  if (args.feature_threads < 0 || args.feature_threads > 64) {
    return fail(InvalidArgumentError("--feature-threads must be in [0, 64]"));
  }
  if (!(args.rate_hz >= 10.0 && args.rate_hz <= 1000.0)) {
    return fail(InvalidArgumentError("--rate must be in [10, 1000] Hz (poses.csv needs >= 10 Hz)"));
  }
  const bool http_map = IsHttpUrl(args.map);
  if (args.push && args.no_push) return fail(InvalidArgumentError("--push and --no-push contradict each other"));
  if (args.push && !http_map) return fail(InvalidArgumentError("--push needs --map http://HOST:PORT"));
  if (!(args.map_wait_s >= 0.0 && args.map_wait_s <= 600.0) ||
      !(args.flush_timeout_s >= 0.0 && args.flush_timeout_s <= 3600.0)) {
    return fail(InvalidArgumentError("--map-wait must be in [0, 600] s and --flush-timeout in [0, 3600] s"));
  }
  if (args.token.empty()) {
    if (const char* env = std::getenv("RL_VEHICLE_TOKEN")) args.token = env;
  }
  static std::ostream null_stream(nullptr);
  std::ostream& progress = args.quiet ? null_stream : std::cerr;
  const auto wall_start = std::chrono::steady_clock::now();

  auto sensors = SensorSelection::Parse(args.sensors);
  if (!sensors.ok()) return fail(sensors.status());
  auto log = io::DriveLog::Open(args.drive);
  if (!log.ok()) return fail(log.status());
  auto projection = Projection::LocalTransverseMercator(log->info().origin);
  if (!projection.ok()) return fail(projection.status());

  slam::GraphLocalizerOptions options;
  options.window.max_poses = static_cast<int>(args.window);
  options.record_map_events = true;  // map_associations.csv
  // The consensus of the radar map associations (map_consensus.h): on by default where no
  // lidar takes part (radar alone, radar and camera: the radar's map associations are what
  // holds the pose there, and a single wrong one of a batch turned the heading by 5 deg), off
  // with lidar, whose associations hold the pose and which the consensus gains nothing from.
  bool lidar_used = false;
  for (const SensorInfo& s : log->info().sensors) lidar_used = lidar_used || (s.type == SensorType::kLidar && sensors->lidar);
  if (args.map_consensus && args.no_map_consensus) {
    return fail(InvalidArgumentError("--map-consensus and --no-map-consensus exclude each other"));
  }
  options.map_consensus_enabled = args.map_consensus || (!args.no_map_consensus && !lidar_used);
  if (!args.radar_line_model.empty()) {
    auto v = ParseNumberList(args.radar_line_model, "--radar-line-model", 2);
    if (!v.ok()) return fail(v.status());
    if (!((*v)[0] >= 0.0 && (*v)[0] < 10.0 && (*v)[1] >= 0.0 && (*v)[1] < 28.0)) {
      return fail(InvalidArgumentError("--radar-line-model: M must be in [0, 10) m and DEG in [0, 28) deg"));
    }
    options.radar_line_model_sigma_m = (*v)[0];
    options.radar_line_model_sigma_rad = (*v)[1] * M_PI / 180.0;
  }
  if (!args.map_line_gate.empty()) {
    auto v = ParseNumberList(args.map_line_gate, "--map-line-gate", 3);
    if (!v.ok()) return fail(v.status());
    if (!((*v)[0] >= 0.0 && (*v)[0] <= 50.0 && (*v)[1] > 0.0 && (*v)[1] < 90.0 && (*v)[2] >= 0.0 && (*v)[2] <= 1.0)) {
      return fail(InvalidArgumentError("--map-line-gate: M must be in [0, 50] m, DEG in (0, 90) deg, F in [0, 1]"));
    }
    options.map_line_extent_margin_m = (*v)[0];
    options.radar_map_line_max_angle_rad = (*v)[1] * M_PI / 180.0;
    options.radar_map_line_min_coverage = (*v)[2];
  }
  if (!args.radar_bias.empty()) {
    auto v = ParseNumberList(args.radar_bias, "--radar-bias", 2);
    if (!v.ok()) return fail(v.status());
    if (!((*v)[0] >= 0.0 && (*v)[0] <= 5.0 && (*v)[1] >= 0.0 && (*v)[1] <= 10.0) || (((*v)[0] == 0.0) != ((*v)[1] == 0.0))) {
      return fail(InvalidArgumentError(
          "--radar-bias: K must be in [0, 5] deg/s per m/s and DELTA in [0, 10] deg, both 0 or both positive"));
    }
    options.radar_yaw_rate_bias_sigma_rad_per_m = (*v)[0] * M_PI / 180.0;
    options.radar_side_bias_sigma_rad = (*v)[1] * M_PI / 180.0;
  }
  if (!args.initial_pose.empty()) {
    auto v = ParseNumberList(args.initial_pose, "--initial-pose", 3);
    if (!v.ok()) return fail(v.status());
    options.initial_pose = SE2((*v)[0], (*v)[1], (*v)[2]);
  }

  // Where the time goes (run_summary.json "phases"): wall and process CPU per phase.
  std::vector<PhaseTime> phases;
  auto phase_wall0 = std::chrono::steady_clock::now();
  double phase_cpu0 = ProcessCpuS();
  auto end_phase = [&](const std::string& name) {
    phases.push_back(PhaseTime{name, SecondsSince(phase_wall0), ProcessCpuS() - phase_cpu0});
    phase_wall0 = std::chrono::steady_clock::now();
    phase_cpu0 = ProcessCpuS();
  };

  // The map.
  std::string map_path = args.map;
  if (map_path.empty() && log->MapPath()) map_path = *log->MapPath();
  RunMap map;
  if (http_map) {
    // Connected below, once the inputs tell where the drive starts.
  } else if (!map_path.empty() && map_path != "none") {
    auto m = LoadRunMap(map_path, **projection);
    if (!m.ok()) return fail(m.status());
    map = std::move(*m);
    progress << "run: map " << map.source << ": " << map.landmarks.size() << " landmarks";
    if (map.skipped > 0) progress << " (" << map.skipped << " features skipped)";
    progress << "\n";
  } else {
    progress << "run: no map: mapping mode\n";
  }

  RunInputOptions input_options;
  input_options.odometry_file = args.odometry;
  input_options.features_file = args.features;
  input_options.radar_calibration_file = args.radar_calibration;
  const std::string& reference = args.radar_calibration_reference;
  if (reference != "auto" && reference != "registration" && reference != "radar") {
    return fail(InvalidArgumentError("--radar-calibration-reference must be auto, registration or radar, is '" +
                                     reference + "'"));
  }
  input_options.radar_calibration_reference_wheel = reference == "auto";
  input_options.radar_calibration_reference_registration = reference != "radar";
  input_options.feature_threads = static_cast<int>(args.feature_threads);
  end_phase("open drive, load map");
  auto inputs = LoadRunInputs(*log, *sensors, **projection, input_options, progress);
  if (!inputs.ok()) return fail(inputs.status());
  phases.insert(phases.end(), inputs->phases.begin(), inputs->phases.end());
  phase_wall0 = std::chrono::steady_clock::now();
  phase_cpu0 = ProcessCpuS();
  for (const std::string& n : inputs->notes) progress << "run: " << n << "\n";
  options.expect_gnss = !inputs->gnss.empty();
  std::unique_ptr<FleetLink> fleet;
  if (http_map) {
    FleetLinkOptions fo;
    fo.map_url = args.map;
    fo.map_cache_dir = args.map_cache.empty() ? args.out + "/map_cache" : args.map_cache;
    fo.push = !args.no_push;
    fo.queue_dir = args.queue_dir.empty() ? args.out + "/upload_queue" : args.queue_dir;
    fo.vehicle_id = args.vehicle_id;
    fo.drive_id = args.drive_id;
    fo.vehicle_token = args.token;
    fo.startup_wait_s = args.map_wait_s;
    fo.flush_timeout_s = args.flush_timeout_s;
    // Drive times are on an arbitrary clock (drive-log spec): unix times as they are, others are
    // placed so that the drive ends now.
    fo.unix_offset_s = inputs->t_begin_s > 1e9 ? 0.0 : UnixNowS() - inputs->t_end_s;
    // Where to fetch tiles first: the initial pose, else the first GNSS fix, else the origin.
    SE2 start;
    if (options.initial_pose) {
      start = *options.initial_pose;
    } else if (!inputs->gnss.empty()) {
      start = SE2(inputs->gnss.front().position_in_map, 0.0);
    }
    auto link = FleetLink::Start(fo, *log, **projection, *sensors, start, progress);
    if (!link.ok()) return fail(link.status());
    fleet = std::move(*link);
    map.source = args.map;
    map.landmarks = fleet->map();
  }
  auto localizer = slam::GraphLocalizer::Create(options);
  if (!localizer.ok()) return fail(localizer.status());
  (*localizer)->SetMap(map.landmarks);

  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (ec) return fail(UnavailableError(args.out + ": cannot create: " + ec.message()));

  end_phase("map service, localizer set-up");
  // Feed the streams in time order; update the graph on a fixed tick.
  std::vector<PoseEstimate> poses;
  std::vector<double> update_wall_ms, update_cpu_ms, fleet_wall_ms;
  size_t it = 0, ig = 0, ib = 0;
  const double period = 1.0 / args.rate_hz;
  const double duration = inputs->t_end_s - inputs->t_begin_s;
  int next_report = 1;
  for (double t = inputs->t_begin_s; t <= inputs->t_end_s + 1e-9; t += period) {
    while (it < inputs->twists.size() && inputs->twists[it].t.seconds <= t) (*localizer)->AddTwist(inputs->twists[it++]);
    while (ig < inputs->gnss.size() && inputs->gnss[ig].t.seconds <= t) (*localizer)->AddGnss(inputs->gnss[ig++]);
    while (ib < inputs->batches.size() && inputs->batches[ib].t.seconds <= t) {
      if (fleet) fleet->AddObservations(inputs->batches[ib]);
      (*localizer)->AddObservations(inputs->batches[ib++]);
    }
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = ThreadCpuMs();
    const auto out = (*localizer)->Update(Timestamp(t));
    const double cpu = ThreadCpuMs() - c0;
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count();
    if (fleet) {
      const auto f0 = std::chrono::steady_clock::now();
      fleet->OnCycle(t, out, **localizer, progress);
      fleet_wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f0).count());
    }
    if (!out) continue;
    if (out->from_graph) {
      update_wall_ms.push_back(wall);
      update_cpu_ms.push_back(cpu);
    }
    PoseEstimate p;
    p.t = out->pose.t;
    p.T_map_vehicle = out->pose.T_map_vehicle;
    p.covariance = out->pose.covariance;
    p.source = out->from_graph ? "graph" : "predicted";
    poses.push_back(p);
    if (duration > 0 && (t - inputs->t_begin_s) >= 0.1 * next_report * duration) {
      progress << "run: " << 10 * next_report << " % (t = " << t << " s, " << (*localizer)->summary().map_associations
               << " map associations)\n";
      ++next_report;
    }
  }

  end_phase("graph updates (paper Sec. III-A), 'rate' Hz ticks");
  if (fleet) fleet->Finish(inputs->t_end_s, **localizer, progress);

  // Outputs.
  if (Status s = io::WriteAllPoses(args.out + "/poses.csv", poses); !s.ok()) return fail(s);
  if (!inputs->radar_odometry.empty()) {
    if (Status s = io::WriteAllOdometry(args.out + "/odometry.csv", inputs->radar_odometry); !s.ok()) return fail(s);
  }
  const std::vector<slam::LandmarkState> landmarks = (*localizer)->Landmarks();
  auto geojson = LandmarksToGeoJson(landmarks, **projection);
  if (!geojson.ok()) return fail(geojson.status());
  if (Status s = WriteTextFile(args.out + "/landmarks.geojson", *geojson); !s.ok()) return fail(s);
  if (Status s = WriteTextFile(args.out + "/map_associations.csv", MapEventsToCsv((*localizer)->map_events()));
      !s.ok()) {
    return fail(s);
  }

  end_phase("outputs (poses, odometry, landmarks, map associations)");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  int associated = 0;
  for (const auto& l : landmarks) associated += l.map_id.has_value() ? 1 : 0;
  json::Value summary = json::Value::MakeObject();
  summary["drive"] = log->info().name;
  summary["sensors"] = sensors->ToString();
  summary["map"] = map_path.empty() || map_path == "none" ? json::Value(nullptr) : json::Value(map_path);
  summary["map_landmarks"] = static_cast<int64_t>(fleet ? fleet->map().size() : map.landmarks.size());
  if (fleet) {
    const json::Value f = fleet->SummaryJson();
    summary["map_service"] = *f.Find("map_service");
    summary["observation_upload"] = *f.Find("observation_upload");
  }
  summary["window_poses"] = args.window;
  summary["rate_hz"] = args.rate_hz;
  summary["drive_duration_s"] = duration;
  summary["run_wall_s"] = wall_s;
  summary["realtime_factor"] = wall_s > 0 ? duration / wall_s : 0.0;
  summary["poses"] = static_cast<int64_t>(poses.size());
  summary["radar_odometry_cycles"] = static_cast<int64_t>(inputs->radar_odometry.size());
  summary["radar_features"] = inputs->radar_features;
  summary["landmark_observations"] = inputs->landmark_observations;
  summary["landmarks"] = static_cast<int64_t>(landmarks.size());
  summary["landmarks_map_associated"] = associated;
  summary["landmarks_new"] = static_cast<int64_t>(landmarks.size()) - associated;
  json::Value phase_list = json::Value::MakeArray();
  for (const PhaseTime& p : phases) {
    json::Value v = json::Value::MakeObject();
    v["name"] = p.name;
    v["wall_s"] = p.wall_s;
    v["cpu_s"] = p.cpu_s;
    phase_list.push_back(v);
  }
  summary["phases"] = phase_list;
  summary["graph_update_wall"] = TimeDistribution(update_wall_ms);
  summary["graph_update_cpu"] = TimeDistribution(update_cpu_ms);
  if (fleet) summary["map_service_cycle_wall"] = TimeDistribution(fleet_wall_ms);
  summary["localizer"] = SummaryToJson((*localizer)->summary());
  json::Value notes = json::Value::MakeArray();
  for (const std::string& n : inputs->notes) notes.push_back(n);
  summary["inputs"] = notes;
  const std::string text = json::Serialize(summary, 2);
  if (Status s = WriteTextFile(args.out + "/run_summary.json", text + "\n"); !s.ok()) return fail(s);
  std::cout << text << "\n";
  if (poses.empty()) {
    std::cerr << "localizer run: the localizer never initialised (no GNSS, no --initial-pose, no identified "
                 "landmarks); poses.csv is empty\n";
    return 1;
  }
  return 0;
}

}  // namespace rl::app
