// LoadRunInputs (localizer/app/run_inputs.h) on short simulated city drives: the radar features
// are the same, in the same order, whatever the number of extraction threads; the phases are
// timed; with radar alone the registration reference removes most of the yaw-rate error k v_x
// that self-calibration leaves.

#include "localizer/app/run_inputs.h"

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

TEST(RunInputsRegistration, RadarAloneSeesTheYawRateErrorThatSelfCalibrationLeaves) {
  const std::string dir = rl::testing::MakeTempDir("rl_run_inputs_registration");
  const std::string cmd = rl::testing::BinaryDir() + "/bin/drivesim --scenario city --seed 21 --duration 40 --out " +
                          dir + "/drive --quiet > " + dir + "/drivesim.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto log = io::DriveLog::Open(dir + "/drive");
  ASSERT_TRUE(log.ok()) << log.status().message();
  auto projection = Projection::LocalTransverseMercator(log->info().origin);
  ASSERT_TRUE(projection.ok());
  auto truth = log->ReadAllTruth();
  ASSERT_TRUE(truth.ok());
  auto sensors = SensorSelection::Parse("radar");
  ASSERT_TRUE(sensors.ok());
  auto load = [&](bool registration) {
    RunInputOptions options;
    options.radar_calibration_reference_registration = registration;
    std::ostringstream progress;
    auto in = LoadRunInputs(*log, *sensors, **projection, options, progress);
    EXPECT_TRUE(in.ok()) << in.status().message();
    return std::move(*in);
  };
  const RunInputs self = load(false);
  const RunInputs registered = load(true);
  EXPECT_TRUE(self.radar_drift.empty());
  ASSERT_FALSE(registered.radar_drift.empty());
  const double k_self = YawRateErrorPerSpeed(self.radar_odometry, *truth);
  const double k_registered = YawRateErrorPerSpeed(registered.radar_odometry, *truth);
  // Measured: -0.0027 rad/m self-calibrated (1.3 deg/s at 8 m/s), +0.0008 registered; the
  // first round's estimate -0.0029 +- 0.0001.
  ASSERT_GT(std::abs(k_self), 0.0015);
  EXPECT_LT(std::abs(k_registered), 0.4 * std::abs(k_self));
  EXPECT_NEAR(registered.radar_drift[0].yaw_rate_per_speed_rad_per_m, k_self, 0.0007);
  bool noted = false;
  for (const std::string& note : registered.notes) noted |= note.find("registered windows") != std::string::npos;
  EXPECT_TRUE(noted);
}

}  // namespace
}  // namespace rl::app
