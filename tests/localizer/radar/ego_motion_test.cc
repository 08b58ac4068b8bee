// Radar odometry (Sec. III-B, Steps 1-4a) on synthetic scenes with known ego-motion.

#include "localizer/radar/ego_motion.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <gtest/gtest.h>

#include "localizer/radar/ego_motion_tracker.h"
#include "tests/helpers/radar_scene.h"

namespace rl::radar {
namespace {

using testing::CycleOutcome;
using testing::MakeSyntheticDrive;
using testing::RadarSceneOptions;
using testing::SceneMotion;
using testing::StandardCarRadars;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Errors {
  double vx = 0, vy = 0, yaw = 0;  // Median absolute errors over the cycles.
  int failed = 0, predicted = 0, cycles = 0;
};

Errors Evaluate(const std::vector<CycleOutcome>& cycles, int skip_first = 2) {
  Errors e;
  std::vector<double> ex, ey, ew;
  for (size_t i = skip_first; i < cycles.size(); ++i) {
    const auto& c = cycles[i];
    ++e.cycles;
    if (c.status == OdometryStatus::kFailed) { ++e.failed; continue; }
    if (c.status == OdometryStatus::kPredicted) ++e.predicted;
    ex.push_back(std::abs(c.motion[1] - c.truth[1]));
    ey.push_back(std::abs(c.motion[2] - c.truth[2]));
    ew.push_back(std::abs(c.motion[0] - c.truth[0]));
  }
  e.vx = Median(ex);
  e.vy = Median(ey);
  e.yaw = Median(ew);
  return e;
}

// Every combination of noise level, outlier ratio and number of radars (1..6).
class EgoMotionScenes : public ::testing::TestWithParam<std::tuple<double, double, int>> {};

TEST_P(EgoMotionScenes, RecoversKnownMotion) {
  const auto [noise_scale, outlier_ratio, num_radars] = GetParam();
  const auto sensors = StandardCarRadars(num_radars);
  SceneMotion motion;
  // One radar sees only its own 2D velocity: the no-slip rear axle (vy = 0) closes the system.
  motion.motion0 = Eigen::Vector3d(0.15, 12.0, num_radars == 1 ? 0.0 : 0.2);
  RadarSceneOptions scene;
  scene.doppler_noise_mps = 0.03 * noise_scale;
  scene.azimuth_noise_rad = 0.0087 * noise_scale;
  scene.outlier_ratio = outlier_ratio;
  scene.seed = 7 + num_radars;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 1.5);
  RadarOdometryOptions options;
  const Errors e = Evaluate(RunOdometry(drive, options, sensors));
  SCOPED_TRACE(::testing::Message() << "noise x" << noise_scale << " outliers " << outlier_ratio
                                    << " radars " << num_radars);
  EXPECT_EQ(e.failed, 0);
  EXPECT_GT(e.cycles, 20);
  // Tolerances: 1-sigma level of a cycle's estimate, with room for the noise scale.
  const double scale = std::max(0.05, noise_scale);
  EXPECT_LT(e.vx, 0.03 * scale + 1e-6);
  EXPECT_LT(e.yaw, 0.008 * scale + 1e-6);
  if (num_radars > 1) {
    EXPECT_LT(e.vy, 0.05 * scale + 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(NoiseOutliersSensors, EgoMotionScenes,
                         ::testing::Combine(::testing::Values(0.0, 1.0, 3.0),
                                            ::testing::Values(0.0, 0.2, 0.4),
                                            ::testing::Values(1, 2, 3, 4, 5, 6)));

TEST(EgoMotion, DroppedSensorKeepsCyclesValid) {
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(-0.1, 8.0, 0.1);
  RadarSceneOptions scene;
  scene.outlier_ratio = 0.1;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 2.0);
  // Radar 2 dies at t = 1 s.
  drive.scans.erase(std::remove_if(drive.scans.begin(), drive.scans.end(),
                                   [](const RadarScan& s) {
                                     return s.sensor == SensorId(2) && s.t.seconds > 1.0;
                                   }),
                    drive.scans.end());
  const auto cycles = RunOdometry(drive, RadarOdometryOptions{}, sensors);
  const Errors e = Evaluate(cycles);
  EXPECT_EQ(e.failed, 0);
  EXPECT_LT(e.vx, 0.03);
  EXPECT_LT(e.yaw, 0.005);
  EXPECT_EQ(cycles.back().num_scans, 3);
}

TEST(EgoMotion, TimeSyncImprovesUnsynchronisedRadarsUnderYawAcceleration) {
  const auto sensors = StandardCarRadars(6);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(-0.3, 8.0, 0.0);
  motion.rate = Eigen::Vector3d(0.6, 3.0, 0.0);  // Turning in, accelerating.
  RadarSceneOptions scene;
  scene.doppler_noise_mps = 0.005;
  scene.azimuth_noise_rad = 0.001;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 1.5);
  RadarOdometryOptions with_sync, without_sync;
  without_sync.ego_motion.time_sync = false;
  const Errors a = Evaluate(RunOdometry(drive, with_sync, sensors), 4);
  const Errors b = Evaluate(RunOdometry(drive, without_sync, sensors), 4);
  EXPECT_EQ(a.failed, 0);
  EXPECT_LT(a.yaw, 0.5 * b.yaw);
  EXPECT_LT(a.vx, 0.5 * b.vx);
  EXPECT_LT(a.vx, 0.02);
}

// Share of the window's detections in the fit's sample over the converged cycles.
double KeptFraction(const std::vector<CycleOutcome>& cycles) {
  double kept = 0.0, total = 0.0;
  for (const auto& c : cycles) {
    if (!c.raw.ok()) continue;
    kept += c.raw.num_inliers;
    total += c.raw.num_detections;
  }
  return total > 0.0 ? kept / total : 0.0;
}

TEST(EgoMotion, ThresholdKeepsSeventyPercentOfStaticDetections) {
  // With the scene's noise equal to the sigmas of the sensor model, the MSAC threshold
  // (1.04 sigma) keeps erf(1.04 / sqrt 2) = 70 % of the static detections (paper: 60-80 %);
  // with the re-selection in the same band, that is the fit's sample.
  const auto sensors = StandardCarRadars(6);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.2, 10.0, 0.1);
  RadarSceneOptions scene;
  scene.detections_per_scan = 200;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 1.0);
  RadarOdometryOptions consensus_band;
  consensus_band.ego_motion.refine_threshold_sigmas = 0.0;
  const double fraction = KeptFraction(RunOdometry(drive, consensus_band, sensors));
  EXPECT_GT(fraction, 0.6);
  EXPECT_LT(fraction, 0.8);
  // The default re-selection band (2 sigma) keeps erf(2 / sqrt 2) = 95 %.
  const double wide = KeptFraction(RunOdometry(drive, RadarOdometryOptions{}, sensors));
  EXPECT_GT(wide, 0.92);
  EXPECT_LT(wide, 0.98);
}

TEST(EgoMotion, WideReselectionBandLowersTheYawRateScatter) {
  // A band of +-k sigma re-centred on its own solution is a skipped mean with the variance
  // factor 1 / (P - 2 k phi(k)): 4.6 at 1.04 sigma, 1.36 at 2 sigma, so the error of the fit in
  // the wide band is about sqrt(1.36 / 4.6) = 0.54 of that in the consensus band. Same scene
  // (20 % outliers, 2x the sensors' noise), both bands; rms error over the cycles.
  const auto sensors = StandardCarRadars(6);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.15, 12.0, 0.05);
  motion.rate = Eigen::Vector3d(0.1, 1.0, 0.0);
  RadarSceneOptions scene;
  scene.outlier_ratio = 0.2;
  scene.doppler_noise_mps = 0.06;
  scene.azimuth_noise_rad = 0.0174;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 4.0);
  const auto rms = [&](const RadarOdometryOptions& o, double* rms_vx) {
    const auto cycles = RunOdometry(drive, o, sensors);
    double sum_w = 0.0, sum_vx = 0.0;
    int n = 0;
    for (size_t i = 2; i < cycles.size(); ++i) {
      EXPECT_NE(cycles[i].status, OdometryStatus::kFailed);
      sum_w += std::pow(cycles[i].motion[0] - cycles[i].truth[0], 2);
      sum_vx += std::pow(cycles[i].motion[1] - cycles[i].truth[1], 2);
      ++n;
    }
    *rms_vx = std::sqrt(sum_vx / std::max(1, n));
    return std::sqrt(sum_w / std::max(1, n));
  };
  RadarOdometryOptions consensus_band;
  consensus_band.ego_motion.refine_threshold_sigmas = 0.0;
  double vx_narrow = 0.0, vx_wide = 0.0;
  const double yaw_narrow = rms(consensus_band, &vx_narrow);
  const double yaw_wide = rms(RadarOdometryOptions{}, &vx_wide);
  EXPECT_LT(yaw_wide, 0.8 * yaw_narrow);
  EXPECT_LT(vx_wide, 0.8 * vx_narrow);
}

TEST(EgoMotion, PredictsThroughWindowsDominatedByAMover) {
  // A tractor-trailer crossing in front: for 0.4 s most detections share one velocity.
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.05, 6.0, 0.0);
  RadarSceneOptions scene;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 3.0);
  for (auto& s : drive.scans) {
    if (s.t.seconds < 1.5 || s.t.seconds > 1.9) continue;
    for (size_t i = 0; i < s.detections.size(); ++i) {
      if (i % 10 == 0) continue;  // 90 % on the mover: -u . (v_s - v_mover), v_mover = (1.2, 0)
      const auto* sensor = &sensors[0];  // in the vehicle frame: close to the ego-motion, so
      for (const auto& r : sensors) {    // it passes the gate and wins the consensus.
        if (r.id == s.sensor) sensor = &r;
      }
      const double theta = sensor->yaw_rad + s.detections[i].azimuth_rad;
      s.detections[i].doppler_mps += 1.2 * std::cos(theta);
    }
  }
  const auto cycles = RunOdometry(drive, RadarOdometryOptions{}, sensors);
  int replaced = 0;  // Predicted, or re-selected around the prediction (the raw result is off).
  for (const auto& c : cycles) {
    EXPECT_NE(c.status, OdometryStatus::kFailed) << "t=" << c.t_s;
    EXPECT_NEAR(c.motion[1], c.truth[1], 0.3) << "t=" << c.t_s;
    EXPECT_NEAR(c.motion[0], c.truth[0], 0.05) << "t=" << c.t_s;
    const bool raw_off = c.raw.ok() && std::abs(c.raw.motion[1] - c.truth[1]) > 0.3;
    if (c.status == OdometryStatus::kPredicted || raw_off) ++replaced;
  }
  EXPECT_GT(replaced, 0);
}

// A stopped truck with a trailer crossing in front for 6 s (longer than max_prediction_s) with
// 85 % of all detections: the output stays at standstill (no re-initialisation on the trailer).
TEST(EgoMotion, LongCrossingAtStandstillDoesNotDiverge) {
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0.setZero();  // Standing still.
  motion.rate.setZero();
  RadarSceneOptions scene;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 10.0);
  for (auto& s : drive.scans) {
    if (s.t.seconds < 2.0 || s.t.seconds > 8.0) continue;
    const auto* sensor = &sensors[0];
    for (const auto& r : sensors) {
      if (r.id == s.sensor) sensor = &r;
    }
    for (size_t i = 0; i < s.detections.size(); ++i) {
      if (i % 20 < 3) continue;  // 85 % on the trailer, moving with (0, 3) m/s.
      s.detections[i].doppler_mps += 3.0 * std::sin(sensor->yaw_rad + s.detections[i].azimuth_rad);
      s.detections[i].label = RadarDetection::Label::kMoving;
    }
  }
  RadarOdometryOptions options;
  RadarOdometry odometry(sensors, options);
  int cycles = 0;
  RunOverScans(&odometry, drive.scans, options, [&](const OdometryCycle& c) {
    ++cycles;
    EXPECT_NE(c.status, OdometryStatus::kFailed) << "t=" << c.t.seconds;
    EXPECT_LT(std::abs(c.motion[1]), 0.05) << "t=" << c.t.seconds;
    EXPECT_LT(std::abs(c.motion[2]), 0.05) << "t=" << c.t.seconds;
    EXPECT_LT(std::abs(c.motion[0]), 0.02) << "t=" << c.t.seconds;
  }, nullptr);
  EXPECT_GT(cycles, 180);
}

// Step 4a's re-selection: on a window whose majority is a trailer, the band around the
// prediction (standstill) keeps the static minority and measures the standstill.
TEST(EgoMotion, ReselectionAroundThePredictionKeepsTheStaticMinority) {
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0.setZero();
  motion.rate.setZero();
  RadarSceneOptions scene;
  std::vector<RadarScan> scans;
  for (size_t j = 0; j < sensors.size(); ++j) {
    RadarScan scan = testing::MakeScan(sensors[j], 5.0 - 0.01 * j, motion, scene, 7 + j);
    for (size_t i = 0; i < scan.detections.size(); ++i) {
      if (i % 20 < 3) continue;  // 85 % on a trailer moving with (0.5, 3) m/s.
      const double theta = sensors[j].yaw_rad + scan.detections[i].azimuth_rad;
      scan.detections[i].doppler_mps += 0.5 * std::cos(theta) + 3.0 * std::sin(theta);
      scan.detections[i].label = RadarDetection::Label::kMoving;
    }
    scans.push_back(std::move(scan));
  }
  std::vector<ScanInput> window;
  for (size_t j = 0; j < sensors.size(); ++j) window.push_back({&sensors[j], &scans[j]});
  MotionPrior prior;
  prior.t_ref = Timestamp(4.95);
  prior.noise_scale = 1.0;
  std::vector<InlierRef> inliers;
  const EgoMotion around = EstimateEgoMotionAround(window, Timestamp(4.95), prior,
                                                   Eigen::Vector3d::Zero(), EgoMotionOptions{},
                                                   &inliers);
  ASSERT_TRUE(around.ok()) << TerminationName(around.termination);
  EXPECT_GE(around.num_inliers, 15);
  EXPECT_GE(around.num_sensors, 2);
  EXPECT_LT(std::abs(around.motion[1]), 0.03);
  EXPECT_LT(std::abs(around.motion[2]), 0.03);
  EXPECT_LT(std::abs(around.motion[0]), 0.01);
  int static_inliers = 0;
  for (const auto& ref : inliers) {
    const auto& d = scans[ref.scan_index].detections[ref.detection_index];
    static_inliers += d.label == RadarDetection::Label::kStatic ? 1 : 0;
  }
  EXPECT_GT(static_inliers, 0.8 * inliers.size());
}

TEST(EgoMotion, ResultIsStampedAtTheMeanScanTimeOfItsDetections) {
  // T_odo is the detection-weighted mean of the window's scan times (increasing, inside the
  // window); with stamp_at_detection_mean off, the middle of the window.
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.1, 8.0, 0.0);
  RadarSceneOptions scene;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 1.5);
  for (const bool at_mean : {true, false}) {
    RadarOdometryOptions o;
    o.stamp_at_detection_mean = at_mean;
    RadarOdometry odometry(sensors, o);
    size_t next = 0;
    double last_t = -1.0;
    int cycles = 0;
    for (double t_end = 0.1; t_end <= 1.5; t_end += 0.05) {
      while (next < drive.scans.size() && drive.scans[next].t.seconds <= t_end) {
        ASSERT_TRUE(odometry.AddScan(drive.scans[next]).ok());
        ++next;
      }
      const auto c = odometry.ComputeCycle(Timestamp(t_end));
      double sum = 0.0, n = 0.0;
      for (const auto& in : c.window) {
        sum += in.scan->t.seconds * in.scan->detections.size();
        n += in.scan->detections.size();
      }
      ASSERT_GT(n, 0.0);
      const double expected = at_mean ? sum / n : t_end - 0.5 * o.window_s;
      EXPECT_NEAR(c.t.seconds, expected, 1e-9) << "t_end=" << t_end;
      EXPECT_GT(c.t.seconds, last_t);
      EXPECT_GT(c.t.seconds, t_end - o.window_s);
      EXPECT_LE(c.t.seconds, t_end);
      last_t = c.t.seconds;
      ++cycles;
    }
    EXPECT_GT(cycles, 20);
  }
}

TEST(EgoMotion, BadInputIsReportedAndSkipped) {
  const auto sensors = StandardCarRadars(2);
  RadarOdometry odometry(sensors, RadarOdometryOptions{});
  SceneMotion motion;
  RadarSceneOptions scene;
  RadarScan good = testing::MakeScan(sensors[0], 1.0, motion, scene, 1);
  EXPECT_TRUE(odometry.AddScan(good).ok());
  RadarScan unknown = good;
  unknown.sensor = SensorId(99);
  unknown.t = Timestamp(1.01);
  EXPECT_EQ(odometry.AddScan(unknown).code(), Status::Code::kNotFound);
  RadarScan backwards = good;
  backwards.t = Timestamp(0.5);
  EXPECT_FALSE(odometry.AddScan(backwards).ok());
  RadarScan empty{Timestamp(1.02), sensors[1].id, {}};
  EXPECT_FALSE(odometry.AddScan(empty).ok());
  RadarScan with_nan = testing::MakeScan(sensors[1], 1.03, motion, scene, 2);
  with_nan.detections[0].doppler_mps = std::nan("");
  with_nan.detections[1].azimuth_rad = INFINITY;
  const Status s = odometry.AddScan(with_nan);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("2 detections"), std::string::npos) << s.message();
  RadarScan nan_time = good;
  nan_time.t = Timestamp(std::nan(""));
  EXPECT_FALSE(odometry.AddScan(nan_time).ok());
  EXPECT_EQ(odometry.check_counts().unknown_sensor, 1);
  EXPECT_EQ(odometry.check_counts().empty, 1);
  EXPECT_EQ(odometry.check_counts().non_finite_detections, 2);
  // The remaining input still gives a result.
  const OdometryCycle c = odometry.ComputeCycle(Timestamp(1.05));
  EXPECT_EQ(c.num_scans, 2);
  EXPECT_EQ(c.status, OdometryStatus::kOk);
  EXPECT_NEAR(c.motion[1], motion.motion0[1], 0.1);
  // No scans at all: a failed cycle, no crash.
  const OdometryCycle none = odometry.ComputeCycle(Timestamp(10.0));
  EXPECT_EQ(none.num_scans, 0);
}

// A radar time offset (Step 3b) moves the scans onto the vehicle clock: stamps 60 ms late with
// the offset -0.06 s give the motion of the true times, without it the lag shows under
// acceleration.
TEST(EgoMotion, SensorTimeOffsetPutsScansOnTheVehicleClock) {
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.1, 10.0, 0.1);
  motion.rate = Eigen::Vector3d(0.0, 3.0, 0.0);
  RadarSceneOptions scene;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 3.0);
  for (auto& scan : drive.scans) scan.t = scan.t + 0.06;  // Late stamps.
  auto corrected = sensors;
  for (auto& s : corrected) s.time_offset_s = -0.06;
  auto vx_error = [&](const std::vector<RadarSensor>& models) {
    RadarOdometryOptions options;
    RadarOdometry odometry(models, options);
    std::vector<double> errors;
    RunOverScans(&odometry, drive.scans, options, [&](const OdometryCycle& c) {
      if (c.status == OdometryStatus::kOk && c.t.seconds > 0.5) {
        errors.push_back(c.motion[1] - motion.MotionAt(c.t.seconds)[1]);
      }
    }, nullptr);
    EXPECT_GT(errors.size(), 30u);
    return Median(errors);
  };
  EXPECT_NEAR(vx_error(corrected), 0.0, 0.02);
  EXPECT_NEAR(vx_error(sensors), -3.0 * 0.06, 0.03);  // The motion 60 ms earlier.
}

TEST(EgoMotion, ReusedWorkspaceGivesTheResultsOfAFreshOneAfterAMountingChange) {
  // The workspace keeps the cos/sin of the scans' azimuths between windows: with the same scans
  // under changed mountings (an online calibration) they must be recomputed.
  auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.1, 10.0, 0.1);
  RadarSceneOptions scene;
  scene.outlier_ratio = 0.2;
  const auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 0.3);
  std::vector<const RadarScan*> scans;  // The first scan of each radar.
  for (const auto& s : drive.scans) {
    if (std::none_of(scans.begin(), scans.end(),
                     [&](const RadarScan* o) { return o->sensor == s.sensor; })) {
      scans.push_back(&s);
    }
  }
  ASSERT_EQ(scans.size(), sensors.size());
  const auto window_for = [&](const std::vector<RadarSensor>& with) {
    std::vector<ScanInput> window;
    for (const RadarScan* s : scans) {
      const auto it = std::find_if(with.begin(), with.end(),
                                   [&](const RadarSensor& r) { return r.id == s->sensor; });
      window.push_back({&*it, s});
    }
    return window;
  };
  const Timestamp t_odo(scans.back()->t.seconds);
  EgoMotionOptions options;
  EgoMotionWorkspace workspace;
  const EgoMotion first =
      EstimateEgoMotion(window_for(sensors), t_odo, nullptr, options, nullptr, &workspace);
  ASSERT_TRUE(first.ok());
  const EgoMotion again =
      EstimateEgoMotion(window_for(sensors), t_odo, nullptr, options, nullptr, &workspace);
  EXPECT_EQ(again.motion, first.motion);
  auto turned = sensors;
  for (auto& r : turned) r.yaw_rad += 0.01;
  const EgoMotion reused =
      EstimateEgoMotion(window_for(turned), t_odo, nullptr, options, nullptr, &workspace);
  const EgoMotion fresh = EstimateEgoMotion(window_for(turned), t_odo, nullptr, options);
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ(reused.motion, fresh.motion);
  EXPECT_GT((fresh.motion - first.motion).norm(), 1e-3);
}

TEST(EgoMotion, EmptyWindowFailsWithoutHistory) {
  RadarOdometry odometry(StandardCarRadars(3), RadarOdometryOptions{});
  const OdometryCycle c = odometry.ComputeCycle(Timestamp(1.0));
  EXPECT_EQ(c.status, OdometryStatus::kFailed);
  EXPECT_EQ(c.raw.termination, EgoMotion::Termination::kTooFewDetections);
}

TEST(EgoMotion, NaiveBaselineWorksOnCleanScenesAndIsWorseWithAzimuthNoise) {
  const auto sensors = StandardCarRadars(4);
  SceneMotion motion;
  motion.motion0 = Eigen::Vector3d(0.1, 12.0, 0.0);
  motion.rate = Eigen::Vector3d(0.3, 2.0, 0.0);
  RadarSceneOptions scene;
  scene.outlier_ratio = 0.2;
  auto drive = MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 1.5);
  RadarOdometryOptions naive;
  naive.method = RadarOdometryOptions::Method::kNaive;
  const Errors n = Evaluate(RunOdometry(drive, naive, sensors));
  const Errors k = Evaluate(RunOdometry(drive, RadarOdometryOptions{}, sensors));
  EXPECT_EQ(n.failed, 0);
  EXPECT_LT(n.vx, 0.15);
  EXPECT_LT(k.vx, n.vx);
  EXPECT_LT(k.yaw, n.yaw);
}

TEST(EgoMotion, OptionsValidateRejectsBadValues) {
  EXPECT_TRUE(EgoMotionOptions{}.Validate().ok());
  EXPECT_TRUE(RadarOdometryOptions{}.Validate().ok());
  EgoMotionOptions o;
  o.msac_threshold_sigmas = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = EgoMotionOptions{};
  o.refine_threshold_sigmas = -1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = EgoMotionOptions{};
  o.min_inliers = 2;
  EXPECT_FALSE(o.Validate().ok());
  RadarOdometryOptions r;
  r.output_rate_hz = -1.0;
  EXPECT_FALSE(r.Validate().ok());
  r = RadarOdometryOptions{};
  r.window_s = std::nan("");
  EXPECT_FALSE(r.Validate().ok());
}

TEST(EgoMotion, SensorsFromDriveTakeMountingAndSigmas) {
  DriveInfo drive;
  SensorInfo radar;
  radar.id = SensorId(3);
  radar.type = SensorType::kRadar;
  radar.T_vehicle_sensor = SE2(3.5, -0.8, -1.2);
  radar.sigma_doppler_mps = 0.05;
  SensorInfo wheel;
  wheel.id = SensorId(40);
  wheel.type = SensorType::kWheel;
  drive.sensors = {radar, wheel};
  const auto sensors = RadarSensorsFromDrive(drive);
  ASSERT_EQ(sensors.size(), 1u);
  EXPECT_EQ(sensors[0].id, SensorId(3));
  EXPECT_DOUBLE_EQ(sensors[0].x_m, 3.5);
  EXPECT_DOUBLE_EQ(sensors[0].yaw_rad, -1.2);
  EXPECT_DOUBLE_EQ(sensors[0].sigma_doppler_mps, 0.05);
  EXPECT_DOUBLE_EQ(sensors[0].sigma_azimuth_rad, 0.0087);
}

}  // namespace
}  // namespace rl::radar
