// `localizer eval --drive DIR --run DIR --report DIR`: the accuracy of a localization run
// against the drive's truth.csv: the paper's Tab. I (lateral and absolute 1 sigma / 2 sigma =
// 68.2nd / 95.4th percentiles, plus longitudinal and yaw), Fig. 5 (CDF, cdf.svg), Fig. 4 (path
// coloured by the absolute error, with the radar odometry's path, path.svg), the odometry
// residuals (Eq. 5), and eval.json with every figure.
// Drift (trajectory_drift.h): the run and the dead reckoning of its odometry.csv, both aligned to
// the reference at the run's first pose: end / maximum error, error per distance travelled and
// the relative pose error over fixed distances, drift.svg with both paths against the reference.
// A run that started at the identity (no map, no GNSS: mapping in the frame of its first pose)
// is evaluated aligned at its first pose throughout. A drive without truth.csv but with gnss.csv
// gets the distance to the GNSS fixes instead (gnss_distance.h) and gnss_path.svg.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "common/flags.h"
#include "common/geodesy.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/app/gnss_distance.h"
#include "localizer/app/run_outputs.h"
#include "localizer/app/trajectory_drift.h"
#include "localizer/eval/localization_eval.h"
#include "localizer/eval/localization_eval_plot.h"
#include "localizer/io/drive_info_io.h"
#include "localizer/io/drive_log.h"

namespace rl::app {
namespace {

json::Value StatsJson(const eval::ErrorStats& s, double scale = 1.0) {
  json::Value v = json::Value::MakeObject();
  v["count"] = s.count;
  v["sigma1"] = s.sigma1 * scale;
  v["sigma2"] = s.sigma2 * scale;
  v["median"] = s.p50 * scale;
  v["mean_abs"] = s.mean * scale;
  v["rms"] = s.rms * scale;
  v["max"] = s.max * scale;
  return v;
}

std::string Row(const char* name, const eval::ErrorStats& s, const char* unit, double scale = 1.0) {
  char b[160];
  std::snprintf(b, sizeof(b), "%-14s %8.3f %8.3f %8.3f %8.3f  %s\n", name, s.sigma1 * scale, s.sigma2 * scale,
                s.p50 * scale, s.max * scale, unit);
  return b;
}

json::Value DriftJson(const TrajectoryDrift& d) {
  json::Value v = json::Value::MakeObject();
  v["count"] = d.count;
  v["start_s"] = d.start_s;
  v["end_s"] = d.end_s;
  v["length_m"] = d.length_m;
  v["end_error_m"] = d.end_error_m;
  v["end_error_pct"] = d.end_error_pct;
  v["end_yaw_error_deg"] = d.end_yaw_error_deg;
  v["max_error_m"] = d.max_error_m;
  v["max_error_at_s"] = d.max_error_at_s;
  v["rms_error_m"] = d.rms_error_m;
  json::Value segments = json::Value::MakeArray();
  for (const SegmentDrift& s : d.segments) {
    json::Value g = json::Value::MakeObject();
    g["length_m"] = s.length_m;
    g["count"] = s.count;
    g["mean_translation_pct"] = s.mean_translation_pct;
    g["max_translation_pct"] = s.max_translation_pct;
    g["mean_yaw_degpm"] = s.mean_yaw_degpm;
    segments.push_back(g);
  }
  v["relative_pose_error"] = segments;
  return v;
}

std::string DriftRow(const char* name, const TrajectoryDrift& d) {
  std::string out;
  char b[200];
  std::snprintf(b, sizeof(b), "%-10s %8.1f %8.2f %8.2f %8.2f %8.2f", name, d.length_m, d.end_error_m, d.end_error_pct,
                d.max_error_m, d.end_yaw_error_deg);
  out = b;
  for (const SegmentDrift& s : d.segments) {
    if (s.count == 0) continue;
    std::snprintf(b, sizeof(b), "  RPE %.0f m: %.2f %% %.3f deg/m", s.length_m, s.mean_translation_pct, s.mean_yaw_degpm);
    out += b;
  }
  return out + "\n";
}

std::vector<TimedPose> ToTimed(const std::vector<PoseEstimate>& poses) {
  std::vector<TimedPose> out;
  for (const PoseEstimate& p : poses) out.push_back({p.t, p.T_map_vehicle});
  return out;
}

std::vector<Eigen::Vector2d> Positions(const std::vector<TimedPose>& path) {
  std::vector<Eigen::Vector2d> out;
  for (const TimedPose& p : path) out.push_back(p.T_map_vehicle.translation());
  return out;
}

// run_summary.json's initialised_by ("" when there is none): "identity" = in the first pose's frame.
std::string InitialisedBy(const std::string& run) {
  const StatusOr<std::string> text = io::ReadTextFile(run + "/run_summary.json");
  if (!text.ok()) return "";
  auto v = json::Parse(*text);
  if (!v.ok() || !v->is_object()) return "";
  const json::Value* loc = v->Find("localizer");
  const json::Value* by = loc && loc->is_object() ? loc->Find("initialised_by") : nullptr;
  return by && by->is_string() ? by->as_string() : "";
}

json::Value GnssStatsJson(const GnssDistanceStats& s) {
  json::Value v = json::Value::MakeObject();
  v["count"] = s.count;
  v["median_m"] = s.median_m;
  v["p68_m"] = s.p68_m;
  v["p95_m"] = s.p95_m;
  v["max_m"] = s.max_m;
  v["max_at_s"] = s.max_at_s;
  return v;
}

// A drive without truth: the run's distance to the GNSS fixes (gnss_distance.h).
int EvalAgainstGnss(const io::DriveLog& log, const std::vector<PoseEstimate>& poses, const std::string& run,
                    const std::string& report) {
  auto fail = [](const Status& s) {
    std::cerr << "localizer eval: " << s.message() << "\n";
    return 1;
  };
  auto fixes = log.ReadAllGnss();
  if (!fixes.ok()) return fail(fixes.status());
  auto projection = Projection::LocalTransverseMercator(log.info().origin);
  if (!projection.ok()) return fail(projection.status());
  GnssDistanceOptions options;
  for (const SensorInfo& s : log.info().sensors) {
    if (s.type == SensorType::kGnss) options.antenna_in_vehicle_m = s.T_vehicle_sensor.translation();
  }
  std::vector<GnssFixInMap> in_map;
  for (const GnssFix& g : *fixes) {
    auto p = (*projection)->Forward(g.position);
    if (!p.ok()) return fail(p.status());
    in_map.push_back({g.t, *p});
  }
  const GnssDistance d = EvaluateGnssDistance(ToTimed(poses), in_map, options);
  json::Value j = json::Value::MakeObject();
  j["drive"] = log.info().name;
  j["run"] = run;
  j["reference"] = "gnss";
  j["gnss_fixes"] = static_cast<int64_t>(in_map.size());
  j["gnss_distance_m"] = GnssStatsJson(d.all);
  j["gnss_distance_without_spikes_m"] = GnssStatsJson(d.without_spikes);
  json::Value spikes = json::Value::MakeArray();
  for (const Timestamp& t : d.spikes) spikes.push_back(t.seconds);
  j["gnss_spike_times"] = spikes;
  if (Status s = WriteTextFile(report + "/eval.json", json::Serialize(j, 2) + "\n"); !s.ok()) return fail(s);
  std::vector<Eigen::Vector2d> gnss_points;
  for (const GnssFixInMap& g : in_map) gnss_points.push_back(g.position_m);
  const std::string svg = PathsSvg({{"run (poses.csv)", "#d62728", Positions(ToTimed(poses)), false},
                                    {"GNSS fixes", "#1f77b4", gnss_points, true}},
                                   log.info().name + ": run and GNSS");
  if (Status s = WriteTextFile(report + "/gnss_path.svg", svg); !s.ok()) return fail(s);
  char b[320];
  for (const auto& [name, s] : {std::pair<const char*, const GnssDistanceStats&>{"all fixes", d.all},
                                {"without spikes", d.without_spikes}}) {
    std::snprintf(b, sizeof(b), "distance to GNSS, %-14s (%d): median %.2f m, 68.2 %% %.2f m, 95.4 %% %.2f m, max %.2f m at %.1f s\n",
                  name, s.count, s.median_m, s.p68_m, s.p95_m, s.max_m, s.max_at_s);
    std::cout << b;
  }
  std::cout << d.spikes.size() << " GNSS spike fixes (far off the chord of their neighbours)\n";
  std::cout << "report: " << report << "/eval.json, gnss_path.svg\n";
  return 0;
}

}  // namespace

int RunEvalCommand(int argc, const char* const* argv) {
  std::string drive, run, report;
  FlagParser flags("localizer eval",
                   "Accuracy of a localization run (poses.csv) against the drive's truth.csv: Tab. I of the "
                   "paper (1 sigma / 2 sigma = 68.2nd / 95.4th percentiles of lateral, longitudinal, absolute "
                   "and yaw errors), cdf.svg (Fig. 5), path.svg (Fig. 4), odometry residuals, eval.json.");
  flags.AddString("drive", &drive, "drive folder with truth.csv", true);
  flags.AddString("run", &run, "run folder with poses.csv (and odometry.csv)", true);
  flags.AddString("report", &report, "report folder (created)", true);
  if (const auto exit_code = ParseCommandFlags(flags, "localizer eval", argc, argv)) return *exit_code;
  auto fail = [](const Status& s) {
    std::cerr << "localizer eval: " << s.message() << "\n";
    return 1;
  };
  auto log = io::DriveLog::Open(drive);
  if (!log.ok()) return fail(log.status());
  if (!log->Has(io::Stream::kTruth) && !log->Has(io::Stream::kGnss)) {
    return fail(NotFoundError(drive + ": no truth.csv (or gnss.csv) to evaluate against"));
  }
  auto poses = io::ReadAllPoses(run + "/poses.csv");
  if (!poses.ok()) return fail(poses.status());
  if (poses->empty()) return fail(InvalidArgumentError(run + "/poses.csv: no poses"));
  if (!log->Has(io::Stream::kTruth)) {
    std::error_code ec;
    std::filesystem::create_directories(report, ec);
    if (ec) return fail(UnavailableError(report + ": cannot create: " + ec.message()));
    return EvalAgainstGnss(*log, *poses, run, report);
  }
  auto truth = log->ReadAllTruth();
  if (!truth.ok()) return fail(truth.status());
  // A run in the frame of its first pose (no map, no GNSS, no initial pose) is compared with
  // the reference after aligning that pose; the others in the map frame as they are.
  const bool align_start = InitialisedBy(run) == "identity";
  const std::vector<TimedPose> run_aligned = AlignAtStart(ToTimed(*poses), *truth);
  if (align_start) {
    if (run_aligned.empty()) return fail(InvalidArgumentError(run + "/poses.csv: no pose within the reference's span"));
    std::vector<PoseEstimate> moved;
    for (size_t i = 0, k = 0; i < poses->size() && k < run_aligned.size(); ++i) {
      if ((*poses)[i].t.seconds != run_aligned[k].t.seconds) continue;
      PoseEstimate p = (*poses)[i];
      p.T_map_vehicle = run_aligned[k++].T_map_vehicle;
      p.covariance.reset();  // The covariance is of the unaligned frame's; not needed here.
      moved.push_back(p);
    }
    *poses = std::move(moved);
  }
  std::vector<OdometrySample> odometry;
  if (std::filesystem::exists(run + "/odometry.csv")) {
    auto o = io::ReadAllOdometry(run + "/odometry.csv");
    if (!o.ok()) return fail(o.status());
    odometry = std::move(*o);
  }
  std::error_code ec;
  std::filesystem::create_directories(report, ec);
  if (ec) return fail(UnavailableError(report + ": cannot create: " + ec.message()));

  const eval::LocalizationEval e = eval::EvaluateLocalization(*truth, *poses);
  const std::string name = log->info().name;
  std::vector<Eigen::Vector2d> estimate;
  for (const PoseEstimate& p : *poses) estimate.push_back(p.T_map_vehicle.translation());
  std::vector<Eigen::Vector2d> odo_path;
  if (!odometry.empty() && !truth->empty()) {
    // Dead reckoning from the first reference pose covered by the odometry.
    for (const TruthSample& t : *truth) {
      if (t.t >= odometry.front().t) {
        odo_path = eval::DeadReckon(odometry, t.T_map_vehicle, t.t);
        break;
      }
    }
  }
  // Drift: the run and its odometry dead-reckoned from the same reference pose (the run's first).
  const TrajectoryDrift run_drift = EvaluateDrift(*truth, run_aligned);
  std::vector<TimedPose> odo_aligned;
  if (!odometry.empty() && !run_aligned.empty()) {
    SE2 start;
    ReferencePoseAt(*truth, run_aligned.front().t, &start);
    odo_aligned = DeadReckonPoses(odometry, start, run_aligned.front().t);
  }
  const TrajectoryDrift odo_drift = EvaluateDrift(*truth, odo_aligned);
  {
    std::vector<Eigen::Vector2d> reference;
    for (const TruthSample& t : *truth) reference.push_back(t.T_map_vehicle.translation());
    const std::string svg = PathsSvg({{"reference (truth.csv)", "black", reference, false},
                                      {"run (poses.csv), aligned at its first pose", "#d62728", Positions(run_aligned), false},
                                      {"odometry.csv dead-reckoned from there", "#1f77b4", Positions(odo_aligned), false}},
                                     name + ": drift");
    if (Status s = WriteTextFile(report + "/drift.svg", svg); !s.ok()) return fail(s);
  }
  if (Status s = WriteTextFile(report + "/cdf.svg", eval::ErrorCdfSvg(e, name + ": error CDF")); !s.ok()) return fail(s);
  if (Status s = WriteTextFile(report + "/path.svg", eval::ErrorPathSvg(e, estimate, odo_path, name + ": absolute error"));
      !s.ok()) {
    return fail(s);
  }

  json::Value j = json::Value::MakeObject();
  j["drive"] = name;
  j["run"] = run;
  j["reference_times"] = e.reference_count;
  j["covered"] = static_cast<int64_t>(e.errors.size());
  j["missing"] = static_cast<int64_t>(e.missing.size());
  json::Value missing = json::Value::MakeArray();
  for (size_t i = 0; i < e.missing.size() && i < 1000; ++i) missing.push_back(e.missing[i].seconds);
  j["missing_times"] = missing;
  j["over_5m"] = e.over_5m;
  j["lateral_m"] = StatsJson(e.lateral);
  j["longitudinal_m"] = StatsJson(e.longitudinal);
  j["absolute_m"] = StatsJson(e.absolute);
  j["yaw_deg"] = StatsJson(e.yaw, 180.0 / M_PI);
  const auto residuals = eval::EvaluateOdometry(*truth, odometry);
  if (residuals) {
    json::Value r = json::Value::MakeObject();
    r["count"] = residuals->count;
    r["vx_mean_mps"] = residuals->vx_mean_mps;
    r["vx_std_mps"] = residuals->vx_std_mps;
    r["vy_mean_mps"] = residuals->vy_mean_mps;
    r["vy_std_mps"] = residuals->vy_std_mps;
    r["yaw_rate_mean_degps"] = residuals->yaw_rate_mean_radps * 180.0 / M_PI;
    r["yaw_rate_std_degps"] = residuals->yaw_rate_std_radps * 180.0 / M_PI;
    j["odometry_residuals"] = r;
  } else {
    j["odometry_residuals"] = nullptr;
  }
  j["aligned_at_first_pose"] = align_start;
  j["drift_run"] = DriftJson(run_drift);
  j["drift_odometry"] = odometry.empty() ? json::Value() : DriftJson(odo_drift);
  if (Status s = WriteTextFile(report + "/eval.json", json::Serialize(j, 2) + "\n"); !s.ok()) return fail(s);

  if (align_start) std::cout << "run in the frame of its first pose: aligned to the reference there\n";
  std::cout << name << ": " << e.errors.size() << " of " << e.reference_count << " reference times covered, "
            << e.missing.size() << " missing, " << e.over_5m << " above 5 m\n";
  std::cout << "error            1 sigma  2 sigma   median      max\n";
  std::cout << Row("lateral", e.lateral, "m") << Row("longitudinal", e.longitudinal, "m")
            << Row("absolute", e.absolute, "m") << Row("yaw", e.yaw, "deg", 180.0 / M_PI);
  if (residuals) {
    char b[200];
    std::snprintf(b, sizeof(b), "odometry residuals: vx %+.4f +- %.3f m/s, vy %+.4f +- %.3f m/s, yaw rate %+.4f +- %.3f deg/s\n",
                  residuals->vx_mean_mps, residuals->vx_std_mps, residuals->vy_mean_mps, residuals->vy_std_mps,
                  residuals->yaw_rate_mean_radps * 180 / M_PI, residuals->yaw_rate_std_radps * 180 / M_PI);
    std::cout << b;
  }
  std::cout << "drift from the run's first pose: length (m), end error (m, % of length), max (m), end yaw (deg)\n";
  std::cout << DriftRow("run", run_drift);
  if (!odometry.empty()) std::cout << DriftRow("odometry", odo_drift);
  std::cout << "report: " << report << "/eval.json, cdf.svg, path.svg, drift.svg\n";
  return 0;
}

}  // namespace rl::app
