// `localizer odometry --drive DIR --out DIR [--calibration FILE] [--calibrate online|offline]
//  [--method kellner|naive]`: radar odometry after Kellner (paper Sec. III-B) of a drive log.
// Writes OUT/odometry.csv (t, vx, vy, yaw_rate, status as the drive-log spec says),
// OUT/odometry_raw.csv (the estimate before Step 4a and its diagnostics, for eval-odometry's
// plot), OUT/calibration_<mode>.json with --calibrate, and prints a summary.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "common/flags.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/eval/odometry_eval.h"
#include "localizer/io/drive_log.h"
#include "localizer/radar/calibration.h"
#include "localizer/radar/calibration_json.h"
#include "localizer/radar/ego_motion_tracker.h"

namespace rl::app {

namespace {

struct RunOutput {
  std::vector<OdometrySample> samples;
  std::vector<std::string> raw_rows;
  std::vector<radar::CalibrationObservation> observations;  // Motion set afterwards.
  int issues = 0;
  double seconds = 0.0;
  int ok = 0, predicted = 0, failed = 0, rejected = 0, reselected = 0, raw_ok = 0;
  double inliers = 0.0, detections = 0.0, noise_scale = 0.0;
};

RunOutput Run(const std::vector<RadarScan>& scans, const std::vector<radar::RadarSensor>& sensors,
              const radar::RadarOdometryOptions& options, radar::OnlineCalibration* online,
              bool quiet) {
  RunOutput out;
  radar::RadarOdometry odometry(sensors, options);
  int since_update = 0;
  const auto start = std::chrono::steady_clock::now();
  radar::RunOverScans(
      &odometry, scans, options,
      [&](const radar::OdometryCycle& c) {
        out.samples.push_back(radar::ToOdometrySample(c));
        (c.status == OdometryStatus::kOk ? out.ok
         : c.status == OdometryStatus::kPredicted ? out.predicted : out.failed)++;
        out.rejected += c.raw_rejected ? 1 : 0;
        out.reselected += c.reselected ? 1 : 0;
        if (c.raw.ok()) {
          ++out.raw_ok;
          out.inliers += c.raw.num_inliers;
          out.detections += c.raw.num_detections;
          out.noise_scale += c.raw.noise_scale;
        }
        char row[512];
        std::snprintf(row, sizeof(row), "%.6f,%.6f,%.6f,%.7f,%s,%d,%d,%d,%d,%.3f,%.6f,%.7f,%d,%d",
                      c.t.seconds, c.raw.motion[1], c.raw.motion[2], c.raw.motion[0],
                      radar::TerminationName(c.raw.termination), c.num_scans,
                      c.raw.num_detections, c.raw.num_gated, c.raw.num_inliers, c.raw.noise_scale,
                      std::sqrt(std::max(0.0, c.raw.covariance(1, 1))),
                      std::sqrt(std::max(0.0, c.raw.covariance(0, 0))), c.raw_rejected ? 1 : 0,
                      c.reselected ? 1 : 0);
        out.raw_rows.push_back(row);
        const size_t before = out.observations.size();
        radar::AppendCalibrationObservations(c, &out.observations);
        if (online != nullptr) {
          // Step 3b online: the radar odometry itself is the reference.
          for (size_t k = before; k < out.observations.size(); ++k) {
            radar::CalibrationObservation ob = out.observations[k];
            ob.motion = c.motion;
            online->Add(ob);
          }
          if (++since_update >= 20) {  // Refresh the mountings once a second.
            since_update = 0;
            odometry.SetSensors(online->Current().Apply(sensors));
          }
        }
      },
      [&](const Status& s) {
        if (!quiet && out.issues < 20) std::cerr << "localizer odometry: " << s.message() << "\n";
        ++out.issues;
      });
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::string CalibrationTable(const radar::Calibration& cal, const std::vector<radar::RadarSensor>& nominal) {
  std::ostringstream os;
  os.precision(4);
  os << std::fixed;
  os << "  sensor  yaw_deg (nominal)      x_m     y_m   alpha_vD  alpha_thetaS  detections  estimated\n";
  for (const auto& c : cal.sensors) {
    double nominal_yaw = 0.0;
    for (const auto& n : nominal) {
      if (n.id == c.sensor.id) nominal_yaw = n.yaw_rad;
    }
    os << "  " << c.sensor.id << "       " << c.sensor.yaw_rad * 180.0 / M_PI << " ("
       << nominal_yaw * 180.0 / M_PI << ")  " << c.sensor.x_m << "  " << c.sensor.y_m << "  "
       << c.sensor.alpha_doppler << "  " << c.sensor.alpha_azimuth << "  " << c.num_detections
       << "  " << (c.position_estimated ? "yaw,position," : "yaw,") << "alpha_vD"
       << (c.alpha_azimuth_estimated ? ",alpha_thetaS" : "") << "\n";
  }
  return os.str();
}

}  // namespace

// Shared with cmd_calibrate.cc.
Status LoadRadarForOdometry(const std::string& drive, io::DriveLog* log,
                            std::vector<RadarScan>* scans);

Status LoadRadarForOdometry(const std::string& drive, io::DriveLog* log,
                            std::vector<RadarScan>* scans) {
  auto opened = io::DriveLog::Open(drive);
  if (!opened.ok()) return opened.status();
  *log = std::move(*opened);
  if (!log->Has(io::Stream::kRadar)) return NotFoundError(drive + ": the drive has no radar.csv");
  auto read = log->ReadAllRadar();
  if (!read.ok()) return read.status();
  *scans = std::move(*read);
  std::stable_sort(scans->begin(), scans->end(),
                   [](const RadarScan& a, const RadarScan& b) { return a.t < b.t; });
  return Status::Ok();
}

int RunOdometryCommand(int argc, const char* const* argv) {
  std::string drive, out, calibration_file, calibrate, method = "kellner";
  double rate_hz = 20.0, window_s = 0.1;
  bool quiet = false, no_time_sync = false, no_gate = false, no_odrc = false, per_radar_noise = false,
       no_reselect = false, stamp_at_detection_mean = false;
  double threshold_sigmas = radar::EgoMotionOptions{}.msac_threshold_sigmas;
  double refine_sigmas = radar::EgoMotionOptions{}.refine_threshold_sigmas;
  FlagParser flags("localizer odometry",
                   "Radar odometry after Kellner (paper Sec. III-B): one system over all radars "
                   "with time sync, gate + MSAC, ODRc, outlier prediction. Writes odometry.csv "
                   "(status ok/predicted/failed) and odometry_raw.csv into --out.");
  flags.AddString("drive", &drive, "drive folder (with drive.json and radar.csv)", true);
  flags.AddString("out", &out, "output folder (created if needed)", true);
  flags.AddString("calibration", &calibration_file, "calibration file (JSON) to use instead of drive.json's mountings");
  flags.AddString("calibrate", &calibrate, "online | offline: calibrate the radars from the radar odometry itself (Step 3b)");
  flags.AddString("method", &method, "kellner | naive (RANSAC + least squares, no sync/calibration)");
  flags.AddDouble("rate", &rate_hz, "output rate (Hz)");
  flags.AddDouble("window", &window_s, "window length (s); must exceed the radars' scan period");
  flags.AddBool("quiet", &quiet, "do not print skipped-input messages");
  // Ablations of the steps (kellner only).
  flags.AddDouble("threshold-sigmas", &threshold_sigmas, "Step 2 inlier band in measured sigmas (1.04: 70 % of static detections)");
  flags.AddDouble("refine-sigmas", &refine_sigmas, "Step 2 band of the re-selection around the solution in measured sigmas (0: the MSAC band)");
  flags.AddBool("stamp-at-detection-mean", &stamp_at_detection_mean, "T_odo at the mean scan time of the window's detections (default: the window's middle)");
  flags.AddBool("no-time-sync", &no_time_sync, "Step 1 without the time sync of the scans to T_odo");
  flags.AddBool("no-gate", &no_gate, "Step 2 without the vehicle-model gate");
  flags.AddBool("no-odrc", &no_odrc, "Step 3a: plain ODR, no bias compensation");
  flags.AddBool("no-reselect", &no_reselect, "Step 4a: prediction only, no re-selection around the prediction");
  flags.AddBool("per-radar-noise", &per_radar_noise, "Step 2: noise scale measured per radar (default: per window)");
  if (const auto exit_code = ParseCommandFlags(flags, "localizer odometry", argc, argv)) return *exit_code;
  auto fail = [](const std::string& m, int code) {
    std::cerr << "localizer odometry: " << m << "\n";
    return code;
  };
  if (method != "kellner" && method != "naive") return fail("--method must be kellner or naive, is '" + method + "'", 2);
  if (!calibrate.empty() && calibrate != "online" && calibrate != "offline") {
    return fail("--calibrate must be online or offline, is '" + calibrate + "'", 2);
  }
  radar::RadarOdometryOptions options;
  options.output_rate_hz = rate_hz;
  options.window_s = window_s;
  if (method == "naive") options.method = radar::RadarOdometryOptions::Method::kNaive;
  options.ego_motion.msac_threshold_sigmas = threshold_sigmas;
  options.ego_motion.refine_threshold_sigmas = refine_sigmas;
  options.ego_motion.time_sync = !no_time_sync;
  options.stamp_at_detection_mean = stamp_at_detection_mean;
  options.ego_motion.gating = !no_gate;
  options.ego_motion.odr.bias_compensation = !no_odrc;
  if (per_radar_noise) options.ego_motion.per_sensor_noise_scale = true;
  options.reselect_around_prediction = !no_reselect;
  if (Status s = options.Validate(); !s.ok()) return fail(s.message(), 2);

  io::DriveLog log;
  std::vector<RadarScan> scans;
  if (Status s = LoadRadarForOdometry(drive, &log, &scans); !s.ok()) return fail(s.ToString(), 1);
  const std::vector<radar::RadarSensor> nominal = radar::RadarSensorsFromDrive(log.info());
  if (nominal.empty()) return fail(drive + "/drive.json: no radar sensors", 1);
  std::vector<radar::RadarSensor> sensors = nominal;
  if (!calibration_file.empty()) {
    std::ifstream f(calibration_file);
    if (!f) return fail(calibration_file + ": cannot open", 1);
    std::stringstream text;
    text << f.rdbuf();
    auto cal = radar::CalibrationFromJsonText(text.str());
    if (!cal.ok()) return fail(calibration_file + ": " + cal.status().message(), 1);
    sensors = cal->Apply(nominal);
  }
  if (std::system(("mkdir -p '" + out + "'").c_str()) != 0) return fail(out + ": cannot create", 1);

  radar::CalibrationOptions cal_options;
  std::optional<radar::OnlineCalibration> online;
  if (calibrate == "online") online.emplace(sensors, cal_options);
  RunOutput run = Run(scans, sensors, options, online ? &*online : nullptr, quiet);
  std::optional<radar::Calibration> calibration;
  if (online) calibration = online->Current();
  if (calibrate == "offline") {
    // Step 3b offline: the whole drive's inliers against the odometry's own accepted output,
    // then the odometry again with the result.
    std::vector<radar::CalibrationObservation> obs = run.observations;
    const auto& samples = run.samples;
    radar::SetReferenceMotion([&](Timestamp t) { return eval::InterpolateOdometry(samples, t); }, &obs);
    calibration = radar::CalibrateOffline(obs, sensors, cal_options);
    calibration->reference = "radar";
    run = Run(scans, calibration->Apply(sensors), options, nullptr, true);
  }
  if (calibration) {
    calibration->reference = calibrate == "online" ? "radar-online" : "radar";
    const std::string path = out + "/calibration_" + calibrate + ".json";
    std::ofstream f(path);
    f << radar::CalibrationToJsonText(*calibration);
    if (!f) return fail(path + ": cannot write", 1);
    std::cout << "calibration (" << calibrate << ", radar reference) -> " << path << "\n"
              << CalibrationTable(*calibration, nominal);
  }

  if (Status s = io::WriteAllOdometry(out + "/odometry.csv", run.samples); !s.ok()) return fail(s.ToString(), 1);
  {
    std::ofstream f(out + "/odometry_raw.csv");
    f << "t,raw_vx,raw_vy,raw_yaw_rate,termination,scans,detections,gated,inliers,noise_scale,"
         "sd_vx,sd_yaw_rate,rejected,reselected\n";
    for (const auto& r : run.raw_rows) f << r << "\n";
    if (!f) return fail(out + "/odometry_raw.csv: cannot write", 1);
  }
  const double duration = run.samples.empty() ? 0.0 : run.samples.back().t - run.samples.front().t;
  const int converged = run.raw_ok;
  std::printf("odometry (%s) of %s: %zu scans, %zu cycles at %.0f Hz: ok %d, predicted %d, failed %d"
              " (Step 4a rejected %d, re-selected around the prediction %d)\n",
              method.c_str(), log.info().name.c_str(), scans.size(), run.samples.size(), rate_hz,
              run.ok, run.predicted, run.failed, run.rejected, run.reselected);
  if (converged > 0) {
    std::printf("  inliers per cycle %.1f of %.1f detections (%.0f %%), noise scale %.2f x drive.json sigmas\n",
                run.inliers / converged, run.detections / converged,
                100.0 * run.inliers / std::max(1.0, run.detections), run.noise_scale / converged);
  }
  std::printf("  skipped input: %d; processing %.3f s for %.1f s of drive: real-time factor %.0f\n",
              run.issues, run.seconds, duration, run.seconds > 0 ? duration / run.seconds : 0.0);
  std::printf("  -> %s/odometry.csv, %s/odometry_raw.csv\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace rl::app
