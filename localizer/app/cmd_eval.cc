// `localizer eval --drive DIR --run DIR --report DIR`: the accuracy of a localization run
// against the drive's truth.csv: the paper's Tab. I (lateral and absolute 1 sigma / 2 sigma =
// 68.2nd / 95.4th percentiles, plus longitudinal and yaw), Fig. 5 (CDF, cdf.svg), Fig. 4 (path
// coloured by the absolute error, with the radar odometry's path, path.svg), the odometry
// residuals (Eq. 5), and eval.json with every figure.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/app/run_outputs.h"
#include "localizer/eval/localization_eval.h"
#include "localizer/eval/localization_eval_plot.h"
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
  if (!log->Has(io::Stream::kTruth)) return fail(NotFoundError(drive + ": no truth.csv to evaluate against"));
  auto truth = log->ReadAllTruth();
  if (!truth.ok()) return fail(truth.status());
  auto poses = io::ReadAllPoses(run + "/poses.csv");
  if (!poses.ok()) return fail(poses.status());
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
  if (Status s = WriteTextFile(report + "/eval.json", json::Serialize(j, 2) + "\n"); !s.ok()) return fail(s);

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
  std::cout << "report: " << report << "/eval.json, cdf.svg, path.svg\n";
  return 0;
}

}  // namespace rl::app
