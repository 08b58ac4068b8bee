// The fleet experiment on simulated drives (issue 7), short: deploy/experiments/fleet.sh runs
// five 25 s drives with different routes and seeds through one simulated world (drivesim
// --world-seed) against its prior map with errors, with real mapserver, mapctl and localizer
// processes on loopback, approves every proposal after each drive and compares the merged map
// with the true world (summary.json of fleet_compare.py). The full run (5 x 180 s) and its
// table: mapdb/README.md, "Fleet experiment".

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/json.h"
#include "tests/helpers/test_paths.h"

namespace rl {
namespace {

double Number(const json::Value& v, const char* key) {
  const json::Value* x = v.Find(key);
  return x != nullptr && x->is_number() ? x->as_number() : NAN;
}

TEST(FleetExperimentTest, FiveShortDrivesRepairThePriorMap) {
  if (std::system("/usr/bin/python3 -c 'import numpy, scipy' 2> /dev/null && command -v curl > /dev/null") != 0) {
    GTEST_SKIP() << "needs /usr/bin/python3 with numpy and scipy, and curl";
  }
  const std::string work = testing::MakeTempDir("rl_fleet_experiment");
  const std::string command = testing::SourceDir() + "/deploy/experiments/fleet.sh --bin " + testing::BinaryDir() +
                              "/bin --duration 25 --work " + work + " > " + work + "/experiment.log 2>&1";
  const int rc = std::system(command.c_str());
  std::ifstream log_in(work + "/experiment.log");
  std::stringstream log;
  log << log_in.rdbuf();
  ASSERT_EQ(rc, 0) << log.str();
  std::ifstream in(work + "/summary.json");
  ASSERT_TRUE(in.good()) << log.str();
  std::stringstream text;
  text << in.rdbuf();
  auto summary = json::Parse(text.str());
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  const json::Value& s = *summary;
  ASSERT_NE(s.Find("drives"), nullptr);
  EXPECT_EQ(s.Find("drives")->size(), 5u);

  // What five 25 s drives achieve (world 5, seeds 34,67,83,101,113; measured 7 of 7 added
  // (0.064 m), 6 of 7 moved within 0.3 m, error 0.184 -> 0.095 m (x0.52), 0 of 251 occluded
  // retired, 1 landmark wrongly added), asserted with margins: the run's timing (uploads, tile
  // refreshes) varies, and the localizer's estimates with the radar features (x0.31 before the
  // radar corner features came in).
  // Additions: most missing landmarks that three drives saw are in the map, within 0.1 m.
  EXPECT_GE(Number(s, "missing_in_view"), 3.0) << log.str();
  EXPECT_GE(Number(s, "added_share"), 0.6) << log.str();
  EXPECT_LT(Number(s, "added_error_mean_m"), 0.1) << log.str();
  EXPECT_LE(Number(s, "false_additions"), 2.0) << log.str();
  // Moves: some moved landmarks are moved to within 0.3 m, and on the whole they come closer.
  EXPECT_GE(Number(s, "moved_within_0_3m"), 2.0) << log.str();
  EXPECT_LT(Number(s, "moved_error_mean_m"), Number(s, "moved_prior_error_mean_m")) << log.str();
  // Refinement: the landmarks two drives saw, their mean error cut by more than a third (the
  // issue's halving is the full experiment's figure, mapdb/README.md).
  EXPECT_GE(Number(s, "matched"), 50.0) << log.str();
  EXPECT_LE(Number(s, "error_ratio"), 0.65) << log.str();
  // Retirements: landmarks that are still there (occluded ones included) are not retired.
  EXPECT_GE(Number(s, "occluded"), 50.0) << log.str();
  EXPECT_LT(Number(s, "occluded_retired_share"), 0.02) << log.str();
  EXPECT_LT(Number(s, "present_retired_share"), 0.02) << log.str();
}

}  // namespace
}  // namespace rl
