// LoadRunInputs (localizer/app/run_inputs.h) on a short simulated city drive: the radar features
// are the same, in the same order, whatever the number of extraction threads; the phases are
// timed.

#include "localizer/app/run_inputs.h"

#include <cstdlib>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/geodesy.h"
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

}  // namespace
}  // namespace rl::app
