// `localizer calibrate --drive DIR --out FILE [--reference truth|wheel|registration|radar]`: offline calibration of
// every radar's mounting (beta_j, x_j, y_j) and scale factors (alpha_vD, alpha_thetaS), Step 3b
// of the paper's Sec. III-B. The radar odometry runs once with drive.json's mountings to select
// the static detections (its inliers, cycles flagged by Step 4a left out); then all of them go
// into one Ceres problem against the reference ego-motion at each scan time: truth.csv (linear
// interpolation), the vehicle's wheel speed and gyro (radar/wheel_reference.h), the radar
// odometry corrected by what the registration of its windows measures (registration_calibration.h,
// after the self-calibration) or the radar odometry itself. Writes the calibration file (JSON) and prints
// the table, with the true mountings beside it when the drive has truth_calibration.json.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/app/registration_calibration.h"
#include "localizer/eval/odometry_eval.h"
#include "localizer/io/drive_log.h"
#include "localizer/radar/calibration.h"
#include "localizer/radar/calibration_json.h"
#include "localizer/radar/ego_motion_tracker.h"
#include "localizer/radar/wheel_reference.h"

namespace rl::app {

Status LoadRadarForOdometry(const std::string& drive, io::DriveLog* log,
                            std::vector<RadarScan>* scans);  // cmd_odometry.cc

namespace {

// truth_calibration.json of a simulated drive: {"sensors": [{"id", "x", "y", "yaw"}, ...]}
// (also accepts the calibration file format). Empty when absent or unreadable.
std::vector<radar::RadarSensor> ReadTrueMountings(const std::string& path) {
  std::ifstream f(path);
  if (!f) return {};
  std::stringstream text;
  text << f.rdbuf();
  auto v = json::Parse(text.str());
  if (!v.ok()) return {};
  const json::Value* sensors = v->Find("sensors");
  if (sensors == nullptr || !sensors->is_array()) return {};
  std::vector<radar::RadarSensor> out;
  for (const auto& s : sensors->as_array()) {
    const json::Value* id = s.Find("id");
    const json::Value* yaw = s.Find("yaw");
    if (id == nullptr || !id->is_number() || yaw == nullptr || !yaw->is_number()) continue;
    radar::RadarSensor r;
    r.id = SensorId(static_cast<int32_t>(id->as_number()));
    r.yaw_rad = yaw->as_number();
    if (const auto* x = s.Find("x"); x && x->is_number()) r.x_m = x->as_number();
    if (const auto* y = s.Find("y"); y && y->is_number()) r.y_m = y->as_number();
    out.push_back(r);
  }
  return out;
}

}  // namespace

int RunCalibrateCommand(int argc, const char* const* argv) {
  std::string drive, out, reference;
  int64_t rounds = 2;
  // The odometry's inliers are selected in the consensus band (not the odometry's wider default):
  // on RadarScenes the calibrations of the two drives agree better with it (radar README).
  double refine_sigmas = 0.0;
  bool hold_positions = false, no_time_offset = false;
  double prior_alpha = radar::CalibrationOptions{}.prior_alpha;
  FlagParser flags("localizer calibrate",
                   "Offline radar calibration (Step 3b): mounting yaw, position (needs yaw rate) "
                   "and the Doppler/azimuth scale factors of every radar from the whole drive, "
                   "against truth.csv, the vehicle's wheel speed and gyro (wheel.csv, imu.csv), the registration of the radar's own "
                   "aggregated windows, or the radar odometry itself. "
                   "Writes a calibration file (localizer odometry --calibration, localizer run --radar-calibration).");
  flags.AddString("drive", &drive, "drive folder", true);
  flags.AddString("out", &out, "calibration file to write (JSON)", true);
  flags.AddString("reference", &reference,
                  "truth | wheel | registration | radar (default: truth when truth.csv has vx and yaw_rate, else "
                  "registration). wheel: wheel.csv speed, vy = 0 and the gyro yaw rate of imu.csv (its standstill "
                  "median removed); registration: the radar odometry corrected by the yaw-rate error k vx and "
                  "scale error that the registration of aggregated windows 0.8 s apart measures and the side "
                  "velocity of the vehicle model (radar alone); radar: the radar odometry itself, which cannot "
                  "see those");
  flags.AddBool("hold-positions", &hold_positions, "keep drive.json's mounting positions (estimate yaw and scale factors only)");
  flags.AddBool("no-time-offset", &no_time_offset, "do not search the radars' time offset against the reference (truth, wheel)");
  flags.AddDouble("prior-alpha", &prior_alpha, "1-sigma prior of the scale factors around 1 (drive.json)");
  flags.AddDouble("refine-sigmas", &refine_sigmas, "band of the odometry's inlier re-selection in measured sigmas (0: the MSAC band)");
  flags.AddInt("rounds", &rounds, "inlier selections with the mountings of the previous round (first: drive.json)");
  if (const auto exit_code = ParseCommandFlags(flags, "localizer calibrate", argc, argv)) return *exit_code;
  auto fail = [](const std::string& m, int code) {
    std::cerr << "localizer calibrate: " << m << "\n";
    return code;
  };
  if (rounds < 1 || rounds > 10) return fail("--rounds must be in 1..10", 2);
  if (!reference.empty() && reference != "truth" && reference != "radar" && reference != "wheel" &&
      reference != "registration") {
    return fail("--reference must be truth, wheel, registration or radar, is '" + reference + "'", 2);
  }
  io::DriveLog log;
  std::vector<RadarScan> scans;
  if (Status s = LoadRadarForOdometry(drive, &log, &scans); !s.ok()) return fail(s.ToString(), 1);
  const std::vector<radar::RadarSensor> nominal = radar::RadarSensorsFromDrive(log.info());
  auto truth = log.ReadAllTruth();
  if (!truth.ok()) return fail(truth.status().ToString(), 1);
  const bool truth_has_motion = !truth->empty() && truth->front().vx_mps && truth->front().yaw_rate_radps;
  if (reference.empty()) reference = truth_has_motion ? "truth" : "registration";
  if (reference == "truth" && !truth_has_motion) {
    return fail(drive + "/truth.csv: no vx/yaw_rate columns (use --reference wheel, registration or radar)", 1);
  }
  std::optional<radar::WheelReference> wheel_reference;
  if (reference == "wheel") {
    if (!log.Has(io::Stream::kWheel)) return fail(drive + ": no wheel.csv (needed by --reference wheel)", 1);
    auto wheel = log.ReadAllWheel();
    if (!wheel.ok()) return fail(wheel.status().ToString(), 1);
    std::vector<ImuSample> imu;
    if (log.Has(io::Stream::kImu)) {
      auto m = log.ReadAllImu();
      if (!m.ok()) return fail(m.status().ToString(), 1);
      imu = std::move(*m);
    }
    auto ref = radar::WheelReference::Make(*wheel, imu);
    if (!ref.ok()) return fail(drive + ": " + ref.status().message(), 1);
    wheel_reference = std::move(*ref);
    std::printf("wheel reference: yaw rate from %s", wheel_reference->yaw_rate_from_gyro() ? "the gyro" : "wheel.csv");
    if (wheel_reference->yaw_rate_from_gyro()) {
      if (wheel_reference->bias_removed()) {
        std::printf(", bias %+.5f rad/s removed (median of %d standstill samples)", wheel_reference->gyro_bias_radps(),
                    wheel_reference->standstill_samples());
      } else {
        std::printf(", bias NOT removed (%d standstill samples)", wheel_reference->standstill_samples());
      }
    }
    std::printf("\n");
  }

  radar::RadarOdometryOptions options;
  options.ego_motion.refine_threshold_sigmas = refine_sigmas;
  if (Status st = options.Validate(); !st.ok()) return fail(st.message(), 2);
  radar::Calibration cal;
  radar::TimeOffsetEstimate offset;
  radar::CalibrationOptions cal_options;
  if (hold_positions) cal_options.min_yaw_rate_for_position_radps = INFINITY;
  if (no_time_offset) cal_options.max_time_offset_s = 0.0;
  cal_options.prior_alpha = prior_alpha;
  if (Status st = cal_options.Validate(); !st.ok()) return fail(st.message(), 2);
  std::vector<radar::CalibrationObservation> obs;
  if (reference == "truth" || reference == "wheel") {
    // Against a reference system the radars' time offset to it is observable (every
    // acceleration shows it): searched together with the mountings. The wheel's scale error is
    // not the radars': their common Doppler scale stays drive.json's.
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)> ref =
        reference == "truth" ? std::function<std::optional<Eigen::Vector3d>(Timestamp)>(
                                   [&](Timestamp t) { return eval::InterpolateTruthMotion(*truth, t); })
                             : [&](Timestamp t) { return wheel_reference->At(t); };
    radar::ScanCalibrationOptions scan_options;
    scan_options.rounds = static_cast<int>(rounds);
    scan_options.keep_common_doppler_scale = reference == "wheel";
    cal = radar::CalibrateScansAgainstReference(scans, nominal, options, ref, cal_options, scan_options, &offset, &obs);
  } else {
    // The static detections are the odometry's inliers; a band around the motion of wrong
    // mountings cuts their residuals asymmetrically, so the selection is repeated with the
    // calibrated mountings.
    std::vector<radar::RadarSensor> selection = nominal;
    for (int64_t round = 0; round < rounds; ++round) {
      radar::RadarOdometry odometry(selection, options);
      std::vector<OdometrySample> samples;
      obs.clear();
      radar::RunOverScans(
          &odometry, scans, options,
          [&](const radar::OdometryCycle& c) {
            radar::AppendCalibrationObservations(c, &obs);
            samples.push_back({c.t, c.motion[1], c.motion[2], c.motion[0], c.status});
          },
          [&](const Status&) {});
      radar::SetReferenceMotion([&](Timestamp t) { return eval::InterpolateOdometry(samples, t); }, &obs);
      cal = radar::CalibrateOffline(obs, nominal, cal_options);
      selection = cal.Apply(nominal);
    }
    if (reference == "registration") {
      // Then against the registered windows, from the self-calibrated mountings.
      const OdometryRunner run_odometry = [&](const std::vector<radar::RadarSensor>& sensors) {
        radar::RadarOdometry odometry(sensors, radar::RadarOdometryOptions{});
        std::vector<OdometrySample> samples;
        radar::RunOverScans(
            &odometry, scans, radar::RadarOdometryOptions{},
            [&](const radar::OdometryCycle& c) {
              if (c.status != OdometryStatus::kFailed) samples.push_back(radar::ToOdometrySample(c));
            },
            [&](const Status&) {});
        return samples;
      };
      const RegistrationCalibration registered = CalibrateAgainstRegistration(
          log.info(), scans, selection, run_odometry(selection), run_odometry, RegistrationCalibrationOptions{});
      for (const std::string& note : registered.notes) std::printf("%s\n", note.c_str());
      if (registered.calibration) cal = *registered.calibration;
    }
  }
  cal.reference = reference;
  {
    std::ofstream f(out);
    f << radar::CalibrationToJsonText(cal);
    if (!f) return fail(out + ": cannot write", 1);
  }
  double rms_w = 0.0;
  for (const auto& o : obs) rms_w += o.motion[0] * o.motion[0];
  rms_w = obs.empty() ? 0.0 : std::sqrt(rms_w / obs.size());
  const auto truth_mountings = ReadTrueMountings(drive + "/truth_calibration.json");
  std::printf("calibration of %s against %s: %zu scans with static detections, rms yaw rate %.3f rad/s"
              " (positions need >= %.2f)\n",
              log.info().name.c_str(), reference.c_str(), obs.size(), rms_w,
              cal_options.min_yaw_rate_for_position_radps);
  if (offset.estimated) {
    std::printf("  radar time offset against the reference %+.4f s (added to the scan stamps; "
                "Doppler residual rms %.4f m/s at 0, %.4f m/s at the offset, %d detections)\n",
                offset.time_offset_s, offset.rms_at_zero_mps, offset.rms_mps, offset.num_detections);
  }
  std::printf("  sensor   yaw deg (nominal%s)     x m      y m   alpha_vD  alpha_thetaS  detections  residual m/s\n",
              truth_mountings.empty() ? "" : ", true");
  for (const auto& c : cal.sensors) {
    double nominal_yaw = 0.0, true_yaw = NAN;
    for (const auto& n : nominal) if (n.id == c.sensor.id) nominal_yaw = n.yaw_rad;
    for (const auto& t : truth_mountings) if (t.id == c.sensor.id) true_yaw = t.yaw_rad;
    std::printf("  %4d   %9.4f (%9.4f", c.sensor.id.value(), c.sensor.yaw_rad * 180 / M_PI,
                nominal_yaw * 180 / M_PI);
    if (!truth_mountings.empty()) std::printf(", %9.4f: error %+.4f", true_yaw * 180 / M_PI, (c.sensor.yaw_rad - true_yaw) * 180 / M_PI);
    std::printf(")  %7.3f%s %7.3f   %7.4f   %7.4f   %8d   %.3f\n", c.sensor.x_m,
                c.position_estimated ? " " : "*", c.sensor.y_m, c.sensor.alpha_doppler,
                c.sensor.alpha_azimuth, c.num_detections, c.residual_rms_mps);
  }
  std::printf("  (* position held at drive.json: not enough yaw rate)\n  -> %s\n", out.c_str());
  return 0;
}

}  // namespace rl::app
