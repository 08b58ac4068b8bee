// LoadRunInputs (localizer/app/run_inputs.h) on short simulated city drives: the radar features
// are the same, in the same order, whatever the number of extraction threads; the phases are
// timed; with radar alone the registration reference removes most of the yaw-rate error k v_x
// that self-calibration leaves, and `localizer calibrate --reference registration` writes it.

#include "localizer/app/run_inputs.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "common/geodesy.h"
#include "localizer/eval/odometry_eval.h"
#include "localizer/io/drive_log.h"
#include "tests/helpers/test_paths.h"

namespace rl::app {
namespace {

class RunInputsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(rl::testing::MakeTempDir("rl_run_inputs"));
    const std::string cmd = rl::testing::BinaryDir() + "/bin/drivesim --scenario city --seed 5 --duration 8 --out " +
                            *dir_ + "/drive --quiet > " + *dir_ + "/drivesim.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { delete dir_; }

  static RunInputs Load(int feature_threads) {
    auto log = io::DriveLog::Open(*dir_ + "/drive");
    EXPECT_TRUE(log.ok()) << log.status().message();
    auto projection = Projection::LocalTransverseMercator(log->info().origin);
    EXPECT_TRUE(projection.ok());
    RunInputOptions options;
    options.feature_threads = feature_threads;
    std::ostringstream progress;
    auto in = LoadRunInputs(*log, SensorSelection{}, **projection, options, progress);
    EXPECT_TRUE(in.ok()) << in.status().message();
    return std::move(*in);
  }

  static std::string* dir_;
};

std::string* RunInputsTest::dir_ = nullptr;

TEST_F(RunInputsTest, FeaturesDoNotDependOnTheThreadCount) {
  const RunInputs one = Load(1);
  ASSERT_GT(one.radar_features, 0);
  for (int threads : {2, 3}) {
    const RunInputs more = Load(threads);
    EXPECT_EQ(more.radar_features, one.radar_features);
    ASSERT_EQ(more.batches.size(), one.batches.size());
    for (size_t b = 0; b < one.batches.size(); ++b) {
      const slam::ObservationBatch& x = one.batches[b];
      const slam::ObservationBatch& y = more.batches[b];
      ASSERT_EQ(x.t.seconds, y.t.seconds) << "batch " << b;
      ASSERT_EQ(x.source, y.source) << "batch " << b;
      ASSERT_EQ(x.observations.size(), y.observations.size()) << "batch " << b;
      for (size_t k = 0; k < x.observations.size(); ++k) {
        const slam::Observation& p = x.observations[k];
        const slam::Observation& q = y.observations[k];
        EXPECT_EQ(p.kind, q.kind);
        EXPECT_EQ(p.p0_in_vehicle.x(), q.p0_in_vehicle.x());  // Bit for bit, not within a tolerance.
        EXPECT_EQ(p.p0_in_vehicle.y(), q.p0_in_vehicle.y());
        EXPECT_EQ(p.p1_in_vehicle.x(), q.p1_in_vehicle.x());
        EXPECT_EQ(p.p1_in_vehicle.y(), q.p1_in_vehicle.y());
        EXPECT_EQ(p.sigma_m, q.sigma_m);
      }
    }
    ASSERT_EQ(more.twists.size(), one.twists.size());
  }
}

TEST_F(RunInputsTest, PhasesAreTimed) {
  const RunInputs in = Load(2);
  bool features = false, odometry = false;
  for (const PhaseTime& p : in.phases) {
    EXPECT_GE(p.wall_s, 0.0) << p.name;
    EXPECT_GE(p.cpu_s, 0.0) << p.name;
    features |= p.name == "radar features";
    odometry |= p.name == "radar odometry";
  }
  EXPECT_TRUE(features);
  EXPECT_TRUE(odometry);
}

// The yaw-rate error per m/s of an odometry against the truth: the least-squares fit of
// omega - omega_true = k v_x + s omega_true + c over the cycles faster than 2 m/s; returns k.
double YawRateErrorPerSpeed(const std::vector<OdometrySample>& odometry, const std::vector<TruthSample>& truth) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  int n = 0;
  size_t j = 0;
  for (const OdometrySample& o : odometry) {
    while (j + 1 < truth.size() && truth[j + 1].t.seconds <= o.t.seconds) ++j;
    if (j + 1 >= truth.size() || !truth[j].yaw_rate_radps || !truth[j].vx_mps || o.vx_mps < 2.0) continue;
    const Eigen::Vector3d a(*truth[j].vx_mps, *truth[j].yaw_rate_radps, 1.0);
    normal += a * a.transpose();
    rhs += a * (o.yaw_rate_radps - *truth[j].yaw_rate_radps);
    ++n;
  }
  return n > 10 ? normal.ldlt().solve(rhs)[0] : std::nan("");
}

// A 40 s city drive (seed 21) whose self-calibrated radar odometry turns at -0.0027 rad/m.
class RunInputsRegistration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(rl::testing::MakeTempDir("rl_run_inputs_registration"));
    const std::string cmd = rl::testing::BinaryDir() + "/bin/drivesim --scenario city --seed 21 --duration 40 --out " +
                            *dir_ + "/drive --quiet > " + *dir_ + "/drivesim.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { delete dir_; }

  // Radar alone; `registration`: the registration reference; `calibration_file`: mountings read.
  static RunInputs Load(bool registration, const std::string& calibration_file = "") {
    auto log = io::DriveLog::Open(*dir_ + "/drive");
    EXPECT_TRUE(log.ok()) << log.status().message();
    auto projection = Projection::LocalTransverseMercator(log->info().origin);
    EXPECT_TRUE(projection.ok());
    auto sensors = SensorSelection::Parse("radar");
    EXPECT_TRUE(sensors.ok());
    RunInputOptions options;
    options.radar_calibration_reference_registration = registration;
    options.radar_calibration_file = calibration_file;
    std::ostringstream progress;
    auto in = LoadRunInputs(*log, *sensors, **projection, options, progress);
    EXPECT_TRUE(in.ok()) << in.status().message();
    return std::move(*in);
  }

  static std::vector<TruthSample> Truth() {
    auto truth = io::ReadAllTruth(*dir_ + "/drive/truth.csv");
    EXPECT_TRUE(truth.ok());
    return *truth;
  }

  static std::string* dir_;
};

std::string* RunInputsRegistration::dir_ = nullptr;

TEST_F(RunInputsRegistration, RadarAloneSeesTheYawRateErrorThatSelfCalibrationLeaves) {
  const RunInputs self = Load(false);
  const RunInputs registered = Load(true);
  EXPECT_TRUE(self.radar_drift.empty());
  ASSERT_FALSE(registered.radar_drift.empty());
  const double k_self = YawRateErrorPerSpeed(self.radar_odometry, Truth());
  const double k_registered = YawRateErrorPerSpeed(registered.radar_odometry, Truth());
  // Measured: -0.0027 rad/m self-calibrated (1.3 deg/s at 8 m/s), +0.0008 registered; the
  // first round's estimate -0.0029 +- 0.0001.
  ASSERT_GT(std::abs(k_self), 0.0015);
  EXPECT_LT(std::abs(k_registered), 0.4 * std::abs(k_self));
  EXPECT_NEAR(registered.radar_drift[0].yaw_rate_per_speed_rad_per_m, k_self, 0.0007);
  bool noted = false;
  for (const std::string& note : registered.notes) noted |= note.find("registered windows") != std::string::npos;
  EXPECT_TRUE(noted);
}

// `localizer calibrate --reference registration` writes a file that gives the same odometry.
TEST_F(RunInputsRegistration, CalibrateCommandWritesTheRegistrationCalibration) {
  const std::string file = *dir_ + "/registration.json";
  const std::string cmd = rl::testing::BinaryDir() + "/bin/localizer calibrate --drive " + *dir_ +
                          "/drive --reference registration --out " + file + " > " + *dir_ + "/calibrate.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const RunInputs self = Load(false);
  const RunInputs from_file = Load(false, file);
  const double k_self = YawRateErrorPerSpeed(self.radar_odometry, Truth());
  const double k_file = YawRateErrorPerSpeed(from_file.radar_odometry, Truth());
  // Measured: +0.0010 against -0.0026 rad/m (the command self-calibrates in the consensus band).
  EXPECT_LT(std::abs(k_file), 0.5 * std::abs(k_self)) << k_file << " vs " << k_self;
  const std::string bad = rl::testing::BinaryDir() + "/bin/localizer calibrate --drive " + *dir_ +
                          "/drive --reference registered --out " + file + " > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
}

// Bad options of the registration reference are refused by name, also by LoadRunInputs.
TEST_F(RunInputsRegistration, BadRegistrationOptionsAreNamed) {
  EXPECT_TRUE(RegistrationCalibrationOptions{}.Validate().ok());
  RegistrationCalibrationOptions options;
  options.rounds = 0;
  EXPECT_NE(options.Validate().message().find("rounds"), std::string::npos);
  options = {};
  options.registration.gates_m.clear();
  EXPECT_NE(options.Validate().message().find("ScanRegistrationOptions"), std::string::npos);
  options = {};
  options.drift.min_pairs = 1;
  EXPECT_NE(options.Validate().message().find("OdometryDriftOptions"), std::string::npos);
  options = {};
  options.side_velocity.min_samples = 0;
  EXPECT_NE(options.Validate().message().find("side velocity"), std::string::npos);

  auto log = io::DriveLog::Open(*dir_ + "/drive");
  ASSERT_TRUE(log.ok());
  auto projection = Projection::LocalTransverseMercator(log->info().origin);
  ASSERT_TRUE(projection.ok());
  auto sensors = SensorSelection::Parse("radar");
  ASSERT_TRUE(sensors.ok());
  RunInputOptions run_options;
  run_options.registration.lag_windows = 0;
  std::ostringstream progress;
  const auto in = LoadRunInputs(*log, *sensors, **projection, run_options, progress);
  ASSERT_FALSE(in.ok());
  EXPECT_NE(in.status().message().find("lag_windows"), std::string::npos);
}

}  // namespace
}  // namespace rl::app
