// `localizer features --drive DIR --out DIR [--odometry FILE]`: radar landmark features of a
// drive (paper Sec. III-C) -> features.csv (drive-log spec), features.geojson (map frame, WGS84)
// and SVG plots of the features over the aggregated detections.

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "common/flags.h"
#include "common/geodesy.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/eval/feature_eval.h"
#include "localizer/eval/feature_eval_plot.h"
#include "localizer/io/drive_log.h"
#include "localizer/radar/aggregation.h"
#include "localizer/radar/features.h"

namespace rl::app {

namespace {

struct FeaturesArgs {
  std::string drive;
  std::string out;
  std::string odometry;
  std::string calibration;
  bool truth_motion = false;
  double window_s = 0.4;
  double stride_s = 0.4;
  double plot_t = -1.0;
  std::string config;
  std::string candidates;
  int64_t candidates_every = 10;
};

// The ego-motion for compensation and the Doppler test: --odometry, else the drive's
// odometry.csv, else truth.csv.
StatusOr<radar::MotionStream> LoadMotion(const io::DriveLog& log, const FeaturesArgs& args,
                                         const std::vector<TruthSample>& truth, std::string* source) {
  std::string path = args.odometry;
  if (path.empty() && !args.truth_motion && log.Has(io::Stream::kOdometry)) {
    path = log.PathOf(io::Stream::kOdometry);
  }
  if (!path.empty()) {
    RL_ASSIGN_OR_RETURN(std::vector<OdometrySample> odo, io::ReadAllOdometry(path));
    *source = path;
    radar::MotionStream motion(std::move(odo));
    if (motion.empty()) return InvalidArgumentError(path + ": no usable odometry rows");
    return motion;
  }
  if (truth.empty()) {
    return NotFoundError(log.dir() + ": no ego-motion: give --odometry FILE (the drive has neither "
                         "odometry.csv nor truth.csv)");
  }
  *source = log.PathOf(io::Stream::kTruth) + " (reference motion)";
  return radar::MotionStream::FromTruth(truth);
}

// Applies a calibration file (rl-radar-calibration/1: sensors[] with id, x, y, yaw and
// optional alpha_doppler, alpha_azimuth) to the drive's radars and the aggregation options.
Status ApplyCalibration(const std::string& path, DriveInfo* info, radar::AggregationOptions* options) {
  RL_ASSIGN_OR_RETURN(const std::string text, io::ReadTextFile(path));
  RL_ASSIGN_OR_RETURN(const json::Value doc, json::Parse(text));
  const json::Value* sensors = doc.Find("sensors");
  if (sensors == nullptr || !sensors->is_array()) return InvalidArgumentError(path + ": no sensors array");
  for (size_t i = 0; i < sensors->as_array().size(); ++i) {
    const json::Value& s = sensors->as_array()[i];
    const std::string where = path + ": sensors[" + std::to_string(i) + "]";
    auto number = [&](const char* key, double fallback, bool required) -> StatusOr<double> {
      const json::Value* v = s.Find(key);
      if (v == nullptr) {
        if (required) return InvalidArgumentError(where + "." + key + ": missing");
        return fallback;
      }
      if (!v->is_number()) return InvalidArgumentError(where + "." + key + ": not a number");
      return v->as_number();
    };
    RL_ASSIGN_OR_RETURN(const double id, number("id", 0, true));
    RL_ASSIGN_OR_RETURN(const double x, number("x", 0, true));
    RL_ASSIGN_OR_RETURN(const double y, number("y", 0, true));
    RL_ASSIGN_OR_RETURN(const double yaw, number("yaw", 0, true));
    RL_ASSIGN_OR_RETURN(const double alpha_doppler, number("alpha_doppler", 1.0, false));
    RL_ASSIGN_OR_RETURN(const double alpha_azimuth, number("alpha_azimuth", 1.0, false));
    RL_ASSIGN_OR_RETURN(const double time_offset, number("time_offset_s", 0.0, false));
    if (!(std::abs(time_offset) <= 10.0)) return InvalidArgumentError(where + ".time_offset_s must be within +-10 s");
    const SensorId sensor(static_cast<int32_t>(id));
    bool found = false;
    for (SensorInfo& info_sensor : info->sensors) {
      if (info_sensor.id != sensor) continue;
      info_sensor.T_vehicle_sensor = SE2(x, y, yaw);
      found = true;
    }
    if (!found) return InvalidArgumentError(where + ".id: sensor " + std::to_string(sensor.value()) + " not in drive.json");
    options->corrections.push_back({sensor, alpha_doppler, alpha_azimuth, time_offset});
  }
  return Status::Ok();
}

// Reads feature options from a JSON file: {"optics": {...}, "xi": {...}, "points": {...},
// "lines": {...}, "corners": {...}, "line_inlier_k_sigma": ..., "min_line_threshold_m": ...}; the keys are the
// field names of the options structs (localizer/radar/features.h). Unknown keys are errors.
Status ApplyFeatureConfig(const std::string& path, radar::FeatureOptions* o) {
  RL_ASSIGN_OR_RETURN(const std::string text, io::ReadTextFile(path));
  StatusOr<json::Value> parsed = json::Parse(text);
  if (!parsed.ok()) return parsed.status().WithContext(path);
  const json::Value& doc = *parsed;
  if (!doc.is_object()) return InvalidArgumentError(path + ": not a JSON object");
  struct Field {
    const char* section;
    const char* key;
    double* d = nullptr;
    int* i = nullptr;
    bool* b = nullptr;
  };
  radar::PointFeatureOptions& p = o->points;
  radar::LineMsacOptions& l = o->lines;
  const std::vector<Field> fields = {
      {"optics", "min_samples", nullptr, &o->optics.min_samples},
      {"optics", "max_eps_m", &o->optics.max_eps_m},
      {"xi", "xi", &o->xi.xi},
      {"xi", "min_samples", nullptr, &o->xi.min_samples},
      {"xi", "min_cluster_size", nullptr, &o->xi.min_cluster_size},
      {"xi", "predecessor_correction", nullptr, nullptr, &o->xi.predecessor_correction},
      {"points", "max_object_radius_m", &p.max_object_radius_m},
      {"points", "max_extent_k_sigma", &p.max_extent_k_sigma},
      {"points", "max_elongation", &p.max_elongation},
      {"points", "reachability_trim_factor", &p.reachability_trim_factor},
      {"points", "isolation_radius_m", &p.isolation_radius_m},
      {"points", "max_isolation_share", &p.max_isolation_share},
      {"points", "min_rcs_db", &p.min_rcs_db},
      {"points", "max_rcs_db", &p.max_rcs_db},
      {"points", "max_range_m", &p.max_range_m},
      {"points", "min_points", nullptr, &p.min_points},
      {"points", "min_scans", nullptr, &p.min_scans},
      {"points", "min_sigma_m", &p.min_sigma_m},
      {"points", "occlusion_test", nullptr, nullptr, &p.occlusion_test},
      {"points", "occlusion_radius_m", &p.occlusion_radius_m},
      {"points", "occlusion_flank_inner_m", &p.occlusion_flank_inner_m},
      {"points", "occlusion_flank_outer_m", &p.occlusion_flank_outer_m},
      {"points", "occlusion_min_depth_m", &p.occlusion_min_depth_m},
      {"points", "occlusion_max_depth_m", &p.occlusion_max_depth_m},
      {"points", "occlusion_min_expected", &p.occlusion_min_expected},
      {"points", "occlusion_max_ratio", &p.occlusion_max_ratio},
      {"lines", "inlier_threshold_m", &l.inlier_threshold_m},
      {"lines", "sample_radius_m", &l.sample_radius_m},
      {"lines", "max_hypotheses", nullptr, &l.max_hypotheses},
      {"lines", "preemptive_subset", nullptr, &l.preemptive_subset},
      {"lines", "preemptive_keep", nullptr, &l.preemptive_keep},
      {"lines", "refinement_rounds", nullptr, &l.refinement_rounds},
      {"lines", "max_gap_m", &l.max_gap_m},
      {"lines", "min_points", nullptr, &l.min_points},
      {"lines", "min_length_m", &l.min_length_m},
      {"lines", "max_thickness_ratio", &l.max_thickness_ratio},
      {"lines", "max_side_band_share", &l.max_side_band_share},
      {"lines", "max_lines", nullptr, &l.max_lines},
      {"lines", "min_point_sigma_m", &l.min_point_sigma_m},
      {"lines", "merge_collinear", nullptr, nullptr, &l.merge_collinear},
      {"lines", "merge_angle_rad", &l.merge_angle_rad},
      {"corners", "enabled", nullptr, nullptr, &o->corners.enabled},
      {"corners", "min_angle_rad", &o->corners.min_angle_rad},
      {"corners", "max_angle_rad", &o->corners.max_angle_rad},
      {"corners", "max_end_gap_m", &o->corners.max_end_gap_m},
      {"corners", "min_separation_m", &o->corners.min_separation_m},
      {"corners", "points_radius_m", &o->corners.points_radius_m},
      {"corners", "from_clusters", nullptr, nullptr, &o->corners.from_clusters},
      {"corners", "max_line_offset_m", &o->corners.max_line_offset_m},
      {"corners", "continuation_length_m", &o->corners.continuation_length_m},
      {"corners", "max_continuation_share", &o->corners.max_continuation_share},
      {"corners", "min_density_ratio", &o->corners.min_density_ratio},
      {"", "derive_line_threshold", nullptr, nullptr, &o->derive_line_threshold},
      {"", "line_inlier_k_sigma", &o->line_inlier_k_sigma},
      {"", "min_line_threshold_m", &o->min_line_threshold_m},
      {"", "max_line_range_m", &o->max_line_range_m},
      {"", "min_line_rcs_db", &o->min_line_rcs_db},
      {"", "max_line_rcs_db", &o->max_line_rcs_db},
  };
  auto apply = [&](const std::string& section, const std::string& key, const json::Value& v) -> Status {
    const std::string where = path + ": " + (section.empty() ? key : section + "." + key);
    for (const Field& f : fields) {
      if (section != f.section || key != f.key) continue;
      if (f.b != nullptr) {
        if (!v.is_bool()) return InvalidArgumentError(where + ": not a boolean");
        *f.b = v.as_bool();
      } else {
        if (!v.is_number()) return InvalidArgumentError(where + ": not a number");
        if (f.d != nullptr) *f.d = v.as_number();
        if (f.i != nullptr) *f.i = static_cast<int>(v.as_number());
      }
      return Status::Ok();
    }
    return InvalidArgumentError(where + ": unknown option");
  };
  for (const auto& [key, value] : doc.as_object()) {
    if (value.is_object()) {
      for (const auto& [inner, v] : value.as_object()) RL_RETURN_IF_ERROR(apply(key, inner, v));
    } else {
      RL_RETURN_IF_ERROR(apply("", key, value));
    }
  }
  return o->Validate().WithContext(path);
}

json::Value Position(const LatLon& p) {
  json::Value a = json::Value::MakeArray();
  a.push_back(p.lon_deg);
  a.push_back(p.lat_deg);
  return a;
}

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

}  // namespace

int RunFeaturesCommand(int argc, const char* const* argv) {
  FeaturesArgs args;
  FlagParser flags("localizer features",
                   "Radar landmark features of a drive (paper Sec. III-C): detections aggregated over "
                   "400 ms windows, moving ones removed by the Doppler test, OPTICS point features, MSAC "
                   "line features. Writes features.csv (vehicle frame at each window end), "
                   "features.geojson (map frame, WGS84; placed with truth.csv, else with the odometry) "
                   "and features_map.svg / features_window.svg.");
  flags.AddString("drive", &args.drive, "drive folder (rl-drive/1)", true);
  flags.AddString("out", &args.out, "output folder (created)", true);
  flags.AddString("odometry", &args.odometry,
                  "ego-motion file (odometry.csv format); default: the drive's odometry.csv, else truth.csv");
  flags.AddString("calibration", &args.calibration,
                  "radar calibration file (rl-radar-calibration/1, from `localizer calibrate`): mountings "
                  "and scale factors replacing drive.json's nominal ones");
  flags.AddBool("truth-motion", &args.truth_motion, "use truth.csv as ego-motion even if odometry.csv exists");
  flags.AddDouble("window", &args.window_s, "aggregation window (s)");
  flags.AddDouble("stride", &args.stride_s, "time between window ends (s)");
  flags.AddDouble("plot-t", &args.plot_t, "window end time for features_window.svg (default: most features)");
  flags.AddString("config", &args.config,
                  "feature options as JSON ({\"points\": {\"min_scans\": 3}, \"lines\": {...}}; field names of "
                  "localizer/radar/features.h); default: the built-in defaults");
  flags.AddString("candidates", &args.candidates,
                  "CSV of the static points and the examined OPTICS clusters with their outcome, for "
                  "inspection (every --candidates-every-th window)");
  flags.AddInt("candidates-every", &args.candidates_every, "window step of --candidates");
  if (const auto exit_code = ParseCommandFlags(flags, "localizer features", argc, argv)) return *exit_code;
  auto fail = [](const Status& s) {
    std::cerr << "localizer features: " << s.message() << "\n";
    return 1;
  };

  radar::AggregationOptions agg;
  agg.window_s = args.window_s;
  agg.stride_s = args.stride_s;
  if (Status s = agg.Validate(); !s.ok()) return fail(s);
  radar::FeatureOptions feature_options;
  if (!args.config.empty()) {
    if (Status s = ApplyFeatureConfig(args.config, &feature_options); !s.ok()) return fail(s);
  }
  if (args.candidates_every < 1) return fail(InvalidArgumentError("--candidates-every must be >= 1"));

  auto log = io::DriveLog::Open(args.drive);
  if (!log.ok()) return fail(log.status());
  DriveInfo info = log->info();
  if (!args.calibration.empty()) {
    if (Status s = ApplyCalibration(args.calibration, &info, &agg); !s.ok()) return fail(s);
    std::cerr << "features: radar mountings from " << args.calibration << "\n";
  }
  if (!log->Has(io::Stream::kRadar)) return fail(NotFoundError(args.drive + ": no radar.csv"));
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (ec) return fail(UnavailableError(args.out + ": cannot create: " + ec.message()));
  FILE* candidates_file = nullptr;
  if (!args.candidates.empty()) {
    candidates_file = std::fopen(args.candidates.c_str(), "w");
    if (candidates_file == nullptr) return fail(UnavailableError(args.candidates + ": cannot write"));
    std::fprintf(candidates_file, "t,record,index,x,y,sensor,scan_t,rcs,sigma,member,outcome\n");
    feature_options.keep_candidates = true;
  }

  std::cerr << "features: reading " << log->PathOf(io::Stream::kRadar) << "\n";
  auto scans = log->ReadAllRadar();
  if (!scans.ok()) return fail(scans.status());
  auto truth = log->ReadAllTruth();
  if (!truth.ok()) return fail(truth.status());
  std::string motion_source;
  auto motion = LoadMotion(*log, args, *truth, &motion_source);
  if (!motion.ok()) return fail(motion.status());
  std::stable_sort(scans->begin(), scans->end(),
                   [](const RadarScan& a, const RadarScan& b) { return a.t < b.t; });
  if (scans->empty()) return fail(InvalidArgumentError(args.drive + ": radar.csv has no detections"));
  std::cerr << "features: " << scans->size() << " scans, motion from " << motion_source << "\n";

  // Placement in the map frame: truth where present, else dead reckoning of the motion stream.
  const bool placed_with_truth = !truth->empty();
  const Timestamp t0 = motion->begin_time();
  auto place = [&](Timestamp t) -> SE2 {
    if (placed_with_truth) {
      if (auto p = eval::InterpolateTruth(*truth, t)) return *p;
    }
    return motion->Motion(t0, t);
  };

  const std::vector<Timestamp> ends = radar::WindowEnds(scans->front().t, scans->back().t, agg);
  auto writer = io::FeatureWriter::Open(args.out + "/features.csv");
  if (!writer.ok()) return fail(writer.status());
  auto projection = Projection::LocalTransverseMercator(log->info().origin);
  if (!projection.ok()) return fail(projection.status());

  json::Value geo_features = json::Value::MakeArray();
  eval::FeaturePlotData map_plot;
  eval::FeaturePlotData window_plot;
  int best_window_features = -1;
  int total_points = 0, total_corners = 0, total_lines = 0, total_static = 0, total_moving = 0, windows_used = 0;
  double extract_ms_sum = 0.0, extract_ms_max = 0.0;
  for (size_t w = 0; w < ends.size(); ++w) {
    const Timestamp t_end = ends[w];
    const std::vector<RadarScan> in_window = radar::ScansOfWindow(*scans, t_end, agg);
    const radar::AggregatedWindow window = radar::AggregateWindow(in_window, info, *motion, t_end, agg);
    if (window.num_static == 0) continue;
    // Process CPU time: meaningful on a loaded machine, and the command is single-threaded.
    const std::clock_t start = std::clock();
    const radar::FeatureExtraction x = radar::ExtractFeatures(window, feature_options);
    const double ms = 1000.0 * static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    if (candidates_file != nullptr && static_cast<int64_t>(w) % args.candidates_every == 0) {
      // `point` rows: the window's points (index into window.points, vehicle frame at t_end);
      // `cluster` rows: one per examined cluster member (index = the cluster's number).
      for (size_t i = 0; i < window.points.size(); ++i) {
        const radar::AggregatedPoint& p = window.points[i];
        if (!p.is_static) continue;
        std::fprintf(candidates_file, "%.3f,point,%zu,%.3f,%.3f,%d,%.4f,%.2f,%.3f,,\n", t_end.seconds, i,
                     p.p_in_vehicle.x(), p.p_in_vehicle.y(), p.sensor.value(), p.t.seconds, p.rcs_dbsm,
                     p.position_sigma_m);
      }
      for (size_t c = 0; c < x.candidates.size(); ++c) {
        for (int i : x.candidates[c].members) {
          std::fprintf(candidates_file, "%.3f,cluster,%zu,,,,,,,%d,%s\n", t_end.seconds, c, i,
                       radar::OutcomeName(x.candidates[c].outcome));
        }
      }
    }
    extract_ms_sum += ms;
    extract_ms_max = std::max(extract_ms_max, ms);
    ++windows_used;
    total_static += window.num_static;
    total_moving += window.num_moving;
    total_points += x.num_point_features;
    total_corners += x.num_corner_features;
    total_lines += x.num_line_features;

    const SE2 T_map_vehicle = place(t_end);
    for (const radar::RadarFeature& f : x.features) {
      if (Status s = writer->Write(radar::ToFeatureRecord(f, t_end)); !s.ok()) return fail(s);
      json::Value g = json::Value::MakeObject();
      json::Value coords = json::Value::MakeArray();
      if (f.kind == ObservationKind::kPoint) {
        const Eigen::Vector2d p = T_map_vehicle * f.position_in_vehicle;
        map_plot.point_features.push_back(p);
        auto ll = projection.value()->Inverse(p);
        if (!ll.ok()) return fail(ll.status());
        g["type"] = "Point";
        coords = Position(*ll);
      } else {
        const Segment2 s{T_map_vehicle * f.segment_in_vehicle.a, T_map_vehicle * f.segment_in_vehicle.b};
        map_plot.line_features.push_back(s);
        for (const Eigen::Vector2d& p : {s.a, s.b}) {
          auto ll = projection.value()->Inverse(p);
          if (!ll.ok()) return fail(ll.status());
          coords.push_back(Position(*ll));
        }
        g["type"] = "LineString";
      }
      g["coordinates"] = coords;
      json::Value props = json::Value::MakeObject();
      props["t"] = t_end.seconds;
      props["kind"] = f.kind == ObservationKind::kPoint ? "point" : "line";
      props["sigma"] = f.sigma_m;
      props["n_points"] = f.num_points();
      json::Value classes = json::Value::MakeArray();
      for (LandmarkClass c : f.compatible_classes) classes.push_back(std::string(LandmarkClassName(c)));
      props["may_be"] = classes;
      props["placed_with"] = placed_with_truth ? "truth" : "odometry";
      json::Value feature = json::Value::MakeObject();
      feature["type"] = "Feature";
      feature["properties"] = props;
      feature["geometry"] = g;
      geo_features.push_back(feature);
    }
    for (const radar::AggregatedPoint& p : window.points) {
      if (p.is_static) map_plot.static_points.push_back(T_map_vehicle * p.p_in_vehicle);
    }
    map_plot.path.push_back(T_map_vehicle.translation());

    const bool chosen = args.plot_t >= 0.0 ? std::abs(t_end.seconds - args.plot_t) < 0.5 * agg.stride_s
                                           : static_cast<int>(x.features.size()) > best_window_features;
    if (chosen) {
      best_window_features = static_cast<int>(x.features.size());
      window_plot = eval::FeaturePlotData{};
      window_plot.title = log->info().name + ": window ending t = " + Fmt("%.2f", t_end.seconds) +
                          " s (vehicle frame, " + Fmt("%.0f", agg.window_s * 1000) + " ms)";
      window_plot.notes.push_back(std::to_string(window.num_static) + " static, " +
                                  std::to_string(window.num_moving) + " moving detections; " +
                                  std::to_string(x.num_point_features) + " point, " +
                                  std::to_string(x.num_line_features) + " line features; OPTICS+MSAC CPU " +
                                  Fmt("%.2f", ms) + " ms");
      for (const radar::AggregatedPoint& p : window.points) {
        (p.is_static ? window_plot.static_points : window_plot.moving_points).push_back(p.p_in_vehicle);
      }
      for (const radar::RadarFeature& f : x.features) {
        if (f.kind == ObservationKind::kPoint) window_plot.point_features.push_back(f.position_in_vehicle);
        else window_plot.line_features.push_back(f.segment_in_vehicle);
      }
      window_plot.path.push_back(Eigen::Vector2d::Zero());
      window_plot.frame_label = "vehicle frame x forward, y left (m)";
    }
    if (w % std::max<size_t>(1, ends.size() / 10) == 0 || w + 1 == ends.size()) {
      std::cerr << "features: window " << (w + 1) << "/" << ends.size() << " t=" << Fmt("%.2f", t_end.seconds)
                << "  static " << window.num_static << ", moving " << window.num_moving << "  -> "
                << x.num_point_features << " points, " << x.num_line_features << " lines ("
                << Fmt("%.2f", ms) << " ms)\n";
    }
  }
  if (Status s = writer->Close(); !s.ok()) return fail(s);
  if (candidates_file != nullptr && std::fclose(candidates_file) != 0) {
    return fail(UnavailableError(args.candidates + ": write failed"));
  }

  json::Value doc = json::Value::MakeObject();
  doc["type"] = "FeatureCollection";
  doc["description"] = std::string("Radar landmark features of ") + log->info().name +
                       " in the map frame, placed with " + (placed_with_truth ? "truth.csv" : "the odometry");
  doc["features"] = geo_features;
  if (Status s = io::WriteTextFile(args.out + "/features.geojson", json::Serialize(doc) + "\n"); !s.ok()) {
    return fail(s);
  }
  map_plot.title = log->info().name + ": radar features over the aggregated static detections (map frame)";
  map_plot.frame_label = "east / north (m), placed with " + std::string(placed_with_truth ? "truth.csv" : "odometry");
  map_plot.notes.push_back(std::to_string(windows_used) + " windows of " + Fmt("%.0f", agg.window_s * 1000) +
                           " ms; " + std::to_string(total_points) + " point and " + std::to_string(total_lines) +
                           " line features");
  // Thin the detections of long drives so that the file stays viewable.
  if (map_plot.static_points.size() > 80000) {
    const size_t keep_every = map_plot.static_points.size() / 80000 + 1;
    std::vector<Eigen::Vector2d> thinned;
    for (size_t i = 0; i < map_plot.static_points.size(); i += keep_every) thinned.push_back(map_plot.static_points[i]);
    map_plot.static_points = std::move(thinned);
    map_plot.notes.push_back("detections thinned: every " + std::to_string(keep_every) + "th shown");
  }
  if (Status s = io::WriteTextFile(args.out + "/features_map.svg", eval::RenderFeaturePlotSvg(map_plot)); !s.ok()) {
    return fail(s);
  }
  if (Status s = io::WriteTextFile(args.out + "/features_window.svg", eval::RenderFeaturePlotSvg(window_plot, 1000));
      !s.ok()) {
    return fail(s);
  }
  std::cout << "features: " << windows_used << " windows, " << total_points << " point features ("
            << Fmt("%.2f", windows_used ? double(total_points) / windows_used : 0.0) << "/window; "
            << total_corners << " of them corners at line ends), "
            << total_lines << " line features ("
            << Fmt("%.2f", windows_used ? double(total_lines) / windows_used : 0.0) << "/window); detections "
            << total_static << " static, " << total_moving << " moving; OPTICS+MSAC CPU mean "
            << Fmt("%.2f", windows_used ? extract_ms_sum / windows_used : 0.0) << " ms, max "
            << Fmt("%.2f", extract_ms_max) << " ms per window\n"
            << "features: wrote " << args.out << "/features.csv, features.geojson, features_map.svg, "
            << "features_window.svg\n";
  return 0;
}

}  // namespace rl::app
