#include "localizer/app/run_inputs.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include "common/flags.h"
#include "localizer/app/registration_calibration.h"
#include "localizer/eval/odometry_eval.h"
#include "localizer/io/drive_info_io.h"
#include "localizer/radar/aggregation.h"
#include "localizer/radar/calibration.h"
#include "localizer/radar/calibration_json.h"
#include "localizer/radar/ego_motion_tracker.h"
#include "localizer/radar/features.h"
#include "localizer/radar/wheel_reference.h"

namespace rl::app {

StatusOr<SensorSelection> SensorSelection::Parse(const std::string& list) {
  SensorSelection s{false, false, false, false, false, false};
  for (const std::string& name : SplitList(list)) {
    if (name == "all") {
      s = SensorSelection{};
    } else if (name == "radar") {
      s.radar = true;
    } else if (name == "lidar") {
      s.lidar = true;
    } else if (name == "camera") {
      s.camera = true;
    } else if (name == "wheel") {
      s.wheel = true;
    } else if (name == "imu") {
      s.imu = true;
    } else if (name == "gnss") {
      s.gnss = true;
    } else {
      return InvalidArgumentError("--sensors: unknown sensor '" + name +
                                  "' (expected radar, lidar, camera, wheel, imu, gnss or all)");
    }
  }
  return s;
}

std::string SensorSelection::ToString() const {
  std::string out;
  auto add = [&](bool on, const char* n) {
    if (!on) return;
    if (!out.empty()) out += ",";
    out += n;
  };
  add(radar, "radar");
  add(lidar, "lidar");
  add(camera, "camera");
  add(wheel, "wheel");
  add(imu, "imu");
  add(gnss, "gnss");
  return out;
}

namespace {

double ProcessCpuS() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

// Wall and process CPU time since the last Record (or construction), appended to `phases`.
class PhaseClock {
 public:
  explicit PhaseClock(std::vector<PhaseTime>* phases) : phases_(phases) { Restart(); }
  void Record(const std::string& name) {
    PhaseTime p;
    p.name = name;
    p.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    p.cpu_s = ProcessCpuS() - cpu0_;
    phases_->push_back(p);
    Restart();
  }

 private:
  void Restart() {
    wall0_ = std::chrono::steady_clock::now();
    cpu0_ = ProcessCpuS();
  }
  std::vector<PhaseTime>* phases_;
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_ = 0.0;
};

slam::TwistSample FromOdometry(const OdometrySample& o, const Eigen::Matrix3d* cov_omega_vx_vy,
                               const RunInputOptions& options) {
  slam::TwistSample s;
  s.t = o.t;
  s.source = slam::MeasurementSource::kRadar;
  s.vx_mps = o.vx_mps;
  s.vy_mps = o.vy_mps;
  s.yaw_rate_radps = o.yaw_rate_radps;
  s.sigma_vx_mps = options.radar_min_sigma_vx_mps;
  s.sigma_vy_mps = options.radar_min_sigma_vy_mps;
  s.sigma_yaw_rate_radps = options.radar_min_sigma_yaw_rate_radps;
  if (cov_omega_vx_vy != nullptr) {
    s.sigma_yaw_rate_radps = std::max(s.sigma_yaw_rate_radps, std::sqrt(std::max(0.0, (*cov_omega_vx_vy)(0, 0))));
    s.sigma_vx_mps = std::max(s.sigma_vx_mps, std::sqrt(std::max(0.0, (*cov_omega_vx_vy)(1, 1))));
    s.sigma_vy_mps = std::max(s.sigma_vy_mps, std::sqrt(std::max(0.0, (*cov_omega_vx_vy)(2, 2))));
  }
  if (o.status.has_value() && *o.status == OdometryStatus::kPredicted) {
    // A prediction from the regression (paper Step 4a): trusted less.
    s.sigma_vx_mps = std::max(s.sigma_vx_mps, 0.2);
    s.sigma_vy_mps = std::max(s.sigma_vy_mps, 0.2);
    s.sigma_yaw_rate_radps = std::max(s.sigma_yaw_rate_radps, 0.02);
  }
  return s;
}

struct OdometryPass {
  std::vector<OdometrySample> samples;
  std::vector<Eigen::Matrix3d> covariances;
  std::vector<radar::CalibrationObservation> observations;
  int issues = 0;
};

OdometryPass RunOdometry(const std::vector<RadarScan>& scans, const std::vector<radar::RadarSensor>& sensors,
                         bool collect_observations) {
  const radar::RadarOdometryOptions options;
  radar::RadarOdometry odometry(sensors, options);
  OdometryPass pass;
  radar::RunOverScans(
      &odometry, scans, options,
      [&](const radar::OdometryCycle& c) {
        if (collect_observations) radar::AppendCalibrationObservations(c, &pass.observations);
        if (c.status == OdometryStatus::kFailed) return;
        pass.samples.push_back(radar::ToOdometrySample(c));
        pass.covariances.push_back(c.covariance);
      },
      [&](const Status&) { ++pass.issues; });
  return pass;
}

// Radar odometry (paper Sec. III-B) over all scans at its output rate, with the offline
// self-calibration (Step 3b) when asked. `sensors` receives the mountings used.
// The registration reference's options, its windows those of the features.
RegistrationCalibrationOptions RegistrationOptionsOf(const RunInputOptions& options) {
  RegistrationCalibrationOptions out = options.registration;
  out.window_s = options.feature_window_s;
  return out;
}

Status ComputeRadarOdometry(const io::DriveLog& log, const std::vector<RadarScan>& scans,
                            const RunInputOptions& options, const radar::WheelReference* wheel_reference,
                            RunInputs* in, std::vector<radar::RadarSensor>* sensors, std::ostream& progress) {
  *sensors = radar::RadarSensorsFromDrive(log.info());
  PhaseClock clock(&in->phases);
  if (!options.radar_calibration_file.empty()) {
    RL_ASSIGN_OR_RETURN(const std::string text, io::ReadTextFile(options.radar_calibration_file));
    StatusOr<radar::Calibration> calibration = radar::CalibrationFromJsonText(text);
    if (!calibration.ok()) {
      return InvalidArgumentError(options.radar_calibration_file + ": " + calibration.status().message());
    }
    int matched = 0;
    for (const radar::SensorCalibration& c : calibration->sensors) {
      for (const radar::RadarSensor& s : *sensors) matched += s.id == c.sensor.id ? 1 : 0;
    }
    if (matched == 0) {
      return InvalidArgumentError(options.radar_calibration_file + ": calibrates none of the drive's radars");
    }
    *sensors = calibration->Apply(*sensors);
    in->radar_calibrated = true;
    in->notes.push_back("radar: mountings from " + options.radar_calibration_file + " (reference " +
                        calibration->reference + ", " + std::to_string(matched) + " of " +
                        std::to_string(sensors->size()) + " radars)");
  }
  const bool self_calibrate = options.radar_self_calibration && options.radar_calibration_file.empty();
  OdometryPass pass;
  if (self_calibrate && wheel_reference != nullptr) {
    // Against a reference system, as `localizer calibrate --reference wheel`: the inliers of the
    // paper's 70 % MSAC band (no 2 sigma re-selection), two rounds, the radars' time offset
    // searched, the wheel's scale error kept out of the radars' common Doppler scale.
    radar::RadarOdometryOptions selection_options;
    selection_options.ego_motion.refine_threshold_sigmas = 0.0;
    radar::ScanCalibrationOptions scan_options;
    scan_options.keep_common_doppler_scale = true;
    radar::TimeOffsetEstimate offset;
    const radar::Calibration calibration = radar::CalibrateScansAgainstReference(
        scans, *sensors, selection_options, [&](Timestamp t) { return wheel_reference->At(t); },
        radar::CalibrationOptions{}, scan_options, &offset);
    *sensors = calibration.Apply(*sensors);
    clock.Record("radar calibration against the wheel speed and gyro (Step 3b)");
    char note[200];
    std::snprintf(note, sizeof(note),
                  "radar: mountings calibrated against the wheel speed and gyro (Step 3b offline; gyro bias "
                  "%+.5f rad/s %s, radar time offset %+.4f s)",
                  wheel_reference->gyro_bias_radps(), wheel_reference->bias_removed() ? "removed" : "not removed",
                  offset.time_offset_s);
    in->notes.push_back(note);
    in->radar_calibrated = true;
    pass = RunOdometry(scans, *sensors, false);
  } else {
    pass = RunOdometry(scans, *sensors, self_calibrate);
    if (self_calibrate && !pass.observations.empty()) {
      clock.Record("radar odometry, calibration pass (Step 3b reference)");
      const std::vector<OdometrySample>& samples = pass.samples;
      radar::SetReferenceMotion([&](Timestamp t) { return eval::InterpolateOdometry(samples, t); },
                                &pass.observations);
      const radar::Calibration calibration =
          radar::CalibrateOffline(pass.observations, *sensors, radar::CalibrationOptions{});
      *sensors = calibration.Apply(*sensors);
      clock.Record("radar calibration solve (Step 3b)");
      pass = RunOdometry(scans, *sensors, false);
      in->radar_calibrated = true;
      in->notes.push_back("radar: mountings self-calibrated (Step 3b offline, radar odometry as reference)");
      if (options.radar_calibration_reference_registration) {
        // Validated by LoadRunInputs.
        const RegistrationCalibrationOptions registration_options = RegistrationOptionsOf(options);
        const RegistrationCalibration registered = CalibrateAgainstRegistration(
            log.info(), scans, *sensors, pass.samples,
            [&](const std::vector<radar::RadarSensor>& s) {
              pass = RunOdometry(scans, s, false);
              return pass.samples;
            },
            registration_options);
        *sensors = registered.sensors;
        in->radar_drift = registered.applied;
        in->notes.insert(in->notes.end(), registered.notes.begin(), registered.notes.end());
        clock.Record("radar calibration against the registered windows (Step 3b)");
      }
    }
  }
  for (size_t k = 0; k < pass.samples.size(); ++k) {
    in->radar_odometry.push_back(pass.samples[k]);
    in->twists.push_back(FromOdometry(pass.samples[k], &pass.covariances[k], options));
  }
  clock.Record("radar odometry");
  in->radar_odometry_computed = true;
  progress << "run: radar odometry: " << in->radar_odometry.size() << " cycles";
  if (pass.issues > 0) progress << " (" << pass.issues << " scans skipped)";
  progress << "\n";
  return Status::Ok();
}

// Radar features (paper Sec. III-C) on 400 ms windows, compensated with the radar odometry
// (or the wheel odometry when the radar odometry is absent).
void ComputeRadarFeatures(const io::DriveLog& log, const std::vector<RadarScan>& scans,
                          const std::vector<OdometrySample>& motion_samples,
                          const std::vector<radar::RadarSensor>& calibrated, const RunInputOptions& options,
                          RunInputs* in, std::ostream& progress) {
  radar::MotionStream motion(motion_samples);
  if (motion.empty()) {
    in->notes.push_back("radar features: no ego-motion to compensate with; none extracted");
    return;
  }
  radar::AggregationOptions agg;
  agg.window_s = options.feature_window_s;
  agg.stride_s = options.feature_stride_s;
  DriveInfo info = log.info();
  ApplyRadarMountings(calibrated, &info, &agg);
  const radar::FeatureOptions feature_options;
  const std::vector<Timestamp> ends = radar::WindowEnds(scans.front().t, scans.back().t, agg);
  // One batch slot per window: the windows are independent (a window reads the scans, the
  // motion stream and the options, all const), so each thread takes the next window and writes
  // its slot; the result is the same for any thread count and scheduling.
  std::vector<slam::ObservationBatch> slots(ends.size());
  std::atomic<size_t> next_window{0};
  auto work = [&]() {
    for (size_t w = next_window.fetch_add(1); w < ends.size(); w = next_window.fetch_add(1)) {
      const Timestamp t_end = ends[w];
      const std::vector<RadarScan> window_scans = radar::ScansOfWindow(scans, t_end, agg);
      const radar::AggregatedWindow window = radar::AggregateWindow(window_scans, info, motion, t_end, agg);
      if (window.num_static == 0) continue;
      const radar::FeatureExtraction x = radar::ExtractFeatures(window, feature_options);
      slam::ObservationBatch& batch = slots[w];
      batch.t = t_end;
      batch.source = slam::MeasurementSource::kRadar;
      for (const radar::RadarFeature& f : x.features) {
        slam::Observation& o = batch.observations.emplace_back();
        o.kind = f.kind;
        if (f.kind == ObservationKind::kPoint) {
          o.p0_in_vehicle = f.position_in_vehicle;
        } else {
          o.p0_in_vehicle = f.segment_in_vehicle.a;
          o.p1_in_vehicle = f.segment_in_vehicle.b;
        }
        o.sigma_m = f.sigma_m;
      }
    }
  };
  int threads = options.feature_threads;
  if (threads <= 0) threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 2);
  // All windows run on worker threads, also with one thread: the allocations of the extraction
  // then never touch the calling thread's heap arena, whose layout (and with it the address
  // order of the graph's blocks later) stays the same for any thread count.
  std::vector<std::thread> workers;
  for (int k = 0; k < threads; ++k) workers.emplace_back(work);
  for (std::thread& h : workers) h.join();
  for (slam::ObservationBatch& batch : slots) {
    if (batch.observations.empty()) continue;
    in->radar_features += static_cast<int>(batch.observations.size());
    in->batches.push_back(std::move(batch));
  }
  progress << "run: radar features: " << ends.size() << " windows on " << threads << " thread(s)\n";
  in->radar_features_computed = true;
}

slam::MeasurementSource SourceOf(SensorType t) {
  switch (t) {
    case SensorType::kLidar: return slam::MeasurementSource::kLidar;
    case SensorType::kCamera: return slam::MeasurementSource::kCamera;
    case SensorType::kRadar: return slam::MeasurementSource::kRadar;
    default: return slam::MeasurementSource::kOther;
  }
}

}  // namespace

StatusOr<RunInputs> LoadRunInputs(const io::DriveLog& log, const SensorSelection& sensors,
                                  const Projection& projection, const RunInputOptions& options,
                                  std::ostream& progress) {
  if (options.radar_calibration_reference_registration) {
    RL_RETURN_IF_ERROR(RegistrationOptionsOf(options).Validate());
  }
  RunInputs in;
  PhaseClock clock(&in.phases);
  double t_begin = std::numeric_limits<double>::infinity(), t_end = -t_begin;
  auto span = [&](Timestamp t) {
    t_begin = std::min(t_begin, t.seconds);
    t_end = std::max(t_end, t.seconds);
  };

  std::vector<WheelSample> wheel;  // Kept for the radar calibration's reference.
  std::vector<ImuSample> imu;
  if (sensors.wheel && log.Has(io::Stream::kWheel)) {
    RL_ASSIGN_OR_RETURN(wheel, log.ReadAllWheel());
    for (const WheelSample& w : wheel) {
      slam::TwistSample s;
      s.t = w.t;
      s.source = slam::MeasurementSource::kWheel;
      s.vx_mps = w.speed_mps;
      s.yaw_rate_radps = w.yaw_rate_radps;
      in.twists.push_back(s);
      span(w.t);
    }
    in.notes.push_back("wheel: " + std::to_string(wheel.size()) + " samples");
  }
  if (sensors.imu && log.Has(io::Stream::kImu)) {
    RL_ASSIGN_OR_RETURN(imu, log.ReadAllImu());
    for (const ImuSample& m : imu) {
      slam::TwistSample s;
      s.t = m.t;
      s.source = slam::MeasurementSource::kImu;
      s.yaw_rate_radps = m.yaw_rate_radps;
      in.twists.push_back(s);
      span(m.t);
    }
    in.notes.push_back("imu: " + std::to_string(imu.size()) + " samples");
  }
  if (sensors.gnss && log.Has(io::Stream::kGnss)) {
    RL_ASSIGN_OR_RETURN(std::vector<GnssFix> fixes, log.ReadAllGnss());
    Eigen::Vector2d antenna = Eigen::Vector2d::Zero();
    for (const SensorInfo& s : log.info().sensors) {
      if (s.type == SensorType::kGnss) antenna = s.T_vehicle_sensor.translation();
    }
    for (const GnssFix& f : fixes) {
      RL_ASSIGN_OR_RETURN(Eigen::Vector2d p, projection.Forward(f.position));
      slam::GnssMeasurement g;
      g.t = f.t;
      g.position_in_map = p;
      g.sigma_m = f.sigma_h_m.value_or(0.0);
      g.antenna_in_vehicle = antenna;
      in.gnss.push_back(g);
      span(f.t);
    }
    in.notes.push_back("gnss: " + std::to_string(fixes.size()) + " fixes");
  }
  if ((sensors.lidar || sensors.camera) && log.Has(io::Stream::kLandmarks)) {
    RL_ASSIGN_OR_RETURN(std::vector<LandmarkObservation> obs, log.ReadAllLandmarks());
    std::map<std::pair<double, int>, slam::ObservationBatch> grouped;
    for (const LandmarkObservation& o : obs) {
      const SensorInfo* info = log.info().FindSensor(o.sensor);
      const SensorType type = info ? info->type : SensorType::kOther;
      if ((type == SensorType::kLidar && !sensors.lidar) || (type == SensorType::kCamera && !sensors.camera)) continue;
      if (type != SensorType::kLidar && type != SensorType::kCamera) continue;
      slam::ObservationBatch& b = grouped[{o.t.seconds, o.sensor.value()}];
      b.t = o.t;
      b.source = SourceOf(type);
      slam::Observation& x = b.observations.emplace_back();
      x.kind = o.kind;
      x.p0_in_vehicle = o.p0_in_vehicle;
      x.p1_in_vehicle = o.p1_in_vehicle;
      x.sigma_m = o.sigma_m.value_or(0.0);
      x.landmark_class = o.landmark_class;
      x.id = o.id;
      ++in.landmark_observations;
      span(o.t);
    }
    for (auto& [key, b] : grouped) in.batches.push_back(std::move(b));
    in.notes.push_back("landmarks.csv: " + std::to_string(in.landmark_observations) + " observations used");
  }
  clock.Record("read wheel, imu, gnss, landmarks.csv");
  if (sensors.radar && log.Has(io::Stream::kRadar)) {
    std::vector<RadarScan> scans;
    std::vector<radar::RadarSensor> sensors_used;  // Empty: drive.json's mountings.
    const bool need_scans = options.odometry_file.empty() || options.features_file.empty();
    if (need_scans) {
      progress << "run: reading " << log.PathOf(io::Stream::kRadar) << "\n";
      RL_ASSIGN_OR_RETURN(scans, log.ReadAllRadar());
      std::stable_sort(scans.begin(), scans.end(), [](const RadarScan& a, const RadarScan& b) { return a.t < b.t; });
      clock.Record("read radar.csv");
    }
    if (!options.odometry_file.empty()) {
      RL_ASSIGN_OR_RETURN(in.radar_odometry, io::ReadAllOdometry(options.odometry_file));
      for (const OdometrySample& o : in.radar_odometry) {
        if (!o.status.has_value() || *o.status != OdometryStatus::kFailed) {
          in.twists.push_back(FromOdometry(o, nullptr, options));
        }
      }
      if (!need_scans && !in.radar_odometry.empty()) {  // No radar.csv read: the files give the span.
        span(in.radar_odometry.front().t);
        span(in.radar_odometry.back().t);
      }
      in.notes.push_back("radar odometry read from " + options.odometry_file);
    } else if (!scans.empty()) {
      // Step 3b's reference: the wheel speed and gyro where both are in use, else the radar
      // odometry itself (which cannot see a yaw-rate error k vx or a common rotation).
      std::optional<radar::WheelReference> wheel_reference;
      if (options.radar_calibration_reference_wheel && !wheel.empty() && !imu.empty()) {
        StatusOr<radar::WheelReference> ref = radar::WheelReference::Make(wheel, imu);
        if (ref.ok()) {
          wheel_reference = std::move(*ref);
        } else {
          in.notes.push_back("radar calibration: no wheel/gyro reference (" + ref.status().message() + ")");
        }
      }
      RL_RETURN_IF_ERROR(ComputeRadarOdometry(log, scans, options, wheel_reference ? &*wheel_reference : nullptr,
                                              &in, &sensors_used, progress));
    }
    if (!options.features_file.empty()) {
      RL_ASSIGN_OR_RETURN(std::vector<FeatureRecord> features, io::ReadAllFeatures(options.features_file));
      std::map<double, slam::ObservationBatch> grouped;
      for (const FeatureRecord& f : features) {
        slam::ObservationBatch& b = grouped[f.t.seconds];
        b.t = f.t;
        b.source = slam::MeasurementSource::kRadar;
        slam::Observation& o = b.observations.emplace_back();
        o.kind = f.kind;
        o.p0_in_vehicle = f.p0_in_vehicle;
        o.p1_in_vehicle = f.p1_in_vehicle;
        o.sigma_m = f.sigma_m.value_or(0.0);
        ++in.radar_features;
        if (!need_scans) span(f.t);
      }
      for (auto& [t, b] : grouped) in.batches.push_back(std::move(b));
      in.notes.push_back("radar features read from " + options.features_file);
    } else if (!scans.empty()) {
      // Compensate with the radar odometry; without it, with the wheel odometry.
      std::vector<OdometrySample> motion = in.radar_odometry;
      if (motion.empty()) {
        for (const slam::TwistSample& s : in.twists) {
          if (s.source != slam::MeasurementSource::kWheel || !s.vx_mps) continue;
          OdometrySample o;
          o.t = s.t;
          o.vx_mps = *s.vx_mps;
          o.yaw_rate_radps = s.yaw_rate_radps.value_or(0.0);
          motion.push_back(o);
        }
      }
      PhaseClock feature_clock(&in.phases);
      ComputeRadarFeatures(log, scans, motion, sensors_used, options, &in, progress);
      feature_clock.Record("radar features");
    }
    if (!scans.empty()) {
      span(scans.front().t);
      span(scans.back().t);
    }
    in.notes.push_back("radar: " + std::to_string(in.radar_odometry.size()) + " odometry cycles, " +
                       std::to_string(in.radar_features) + " features");
  }
  clock = PhaseClock(&in.phases);
  std::stable_sort(in.twists.begin(), in.twists.end(),
                   [](const slam::TwistSample& a, const slam::TwistSample& b) { return a.t < b.t; });
  std::stable_sort(in.batches.begin(), in.batches.end(),
                   [](const slam::ObservationBatch& a, const slam::ObservationBatch& b) { return a.t < b.t; });
  clock.Record("sort inputs");
  if (!std::isfinite(t_begin)) return InvalidArgumentError(log.dir() + ": none of the selected sensors has data");
  in.t_begin_s = t_begin;
  in.t_end_s = t_end;
  return in;
}

}  // namespace rl::app
