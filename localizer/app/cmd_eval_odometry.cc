// `localizer eval-odometry --drive DIR --odometry FILE --report DIR`: residuals of a radar
// odometry against the drive's truth.csv as the paper's Eq. (4) reports them (mean and standard
// deviation of v_x, v_y and yaw rate), truth interpolated linearly in time at each odometry
// time. Writes REPORT/odometry_eval.json and REPORT/odometry.svg (Fig. 6: reference, raw and
// filtered signal, predicted cycles marked; the raw signal comes from odometry_raw.csv beside
// the odometry file when it exists).

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/eval/odometry_eval.h"
#include "localizer/io/drive_log.h"

namespace rl::app {

namespace {

// odometry_raw.csv as cmd_odometry writes it (t, raw_vx, raw_vy, raw_yaw_rate, termination, ...).
std::vector<eval::RawOdometrySample> ReadRaw(const std::string& path) {
  std::vector<eval::RawOdometrySample> out;
  std::ifstream f(path);
  std::string line;
  if (!std::getline(f, line)) return out;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string field[5];
    for (auto& x : field) std::getline(ss, x, ',');
    eval::RawOdometrySample r;
    try {
      r.t = Timestamp(std::stod(field[0]));
      r.motion = Eigen::Vector3d(std::stod(field[3]), std::stod(field[1]), std::stod(field[2]));
    } catch (...) {
      continue;
    }
    r.valid = field[4] == "converged";
    out.push_back(r);
  }
  return out;
}

}  // namespace

int RunEvalOdometryCommand(int argc, const char* const* argv) {
  std::string drive, odometry_file, report;
  FlagParser flags("localizer eval-odometry",
                   "Residual mean and std of v_x, v_y and yaw rate of odometry.csv against "
                   "truth.csv (paper Eq. 4; truth interpolated linearly at each cycle), as JSON, "
                   "and an SVG plot like the paper's Fig. 6.");
  flags.AddString("drive", &drive, "drive folder with truth.csv", true);
  flags.AddString("odometry", &odometry_file, "odometry.csv to evaluate", true);
  flags.AddString("report", &report, "report folder (created if needed)", true);
  if (const auto exit_code = ParseCommandFlags(flags, "localizer eval-odometry", argc, argv)) return *exit_code;
  auto fail = [](const std::string& m, int code) {
    std::cerr << "localizer eval-odometry: " << m << "\n";
    return code;
  };
  auto log = io::DriveLog::Open(drive);
  if (!log.ok()) return fail(log.status().ToString(), 1);
  auto truth = log->ReadAllTruth();
  if (!truth.ok()) return fail(truth.status().ToString(), 1);
  if (truth->empty()) return fail(drive + ": no truth.csv", 1);
  if (!truth->front().vx_mps || !truth->front().yaw_rate_radps) {
    return fail(drive + "/truth.csv: no vx/yaw_rate columns to compare with", 1);
  }
  auto odometry = io::ReadAllOdometry(odometry_file);
  if (!odometry.ok()) return fail(odometry.status().ToString(), 1);
  const eval::OdometryEvaluation e = eval::EvaluateOdometry(*odometry, *truth);
  if (std::system(("mkdir -p '" + report + "'").c_str()) != 0) return fail(report + ": cannot create", 1);
  json::Value j = eval::OdometryEvaluationToJson(e);
  j["drive"] = log->info().name;
  j["odometry"] = odometry_file;
  {
    std::ofstream f(report + "/odometry_eval.json");
    f << json::Serialize(j, 2) << "\n";
    if (!f) return fail(report + "/odometry_eval.json: cannot write", 1);
  }
  const std::string dir = odometry_file.substr(0, odometry_file.find_last_of('/') + 1);
  const auto raw = ReadRaw((dir.empty() ? std::string("./") : dir) + "odometry_raw.csv");
  {
    std::ofstream f(report + "/odometry.svg");
    f << eval::OdometryPlotSvg(*odometry, raw, *truth, "Radar odometry of " + log->info().name);
    if (!f) return fail(report + "/odometry.svg: cannot write", 1);
  }
  std::printf("eval-odometry of %s: %d cycles (ok %d, predicted %d, failed %d, outside truth %d)\n",
              log->info().name.c_str(), e.cycles, e.ok, e.predicted, e.failed, e.outside_truth);
  std::printf("  r_vx       = %+.4f +- %.4f m/s\n", e.vx_mps.mean, e.vx_mps.std);
  std::printf("  r_vy       = %+.4f +- %.4f m/s\n", e.vy_mps.mean, e.vy_mps.std);
  std::printf("  r_yaw_rate = %+.4f +- %.4f deg/s\n", e.yaw_rate_degps.mean, e.yaw_rate_degps.std);
  std::printf("  -> %s/odometry_eval.json, %s/odometry.svg\n", report.c_str(), report.c_str());
  return 0;
}

}  // namespace rl::app
