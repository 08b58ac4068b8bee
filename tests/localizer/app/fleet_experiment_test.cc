// The fleet experiment on simulated drives (issue 7), short: deploy/experiments/fleet.sh runs
// five 25 s drives with different routes and seeds through one simulated world (drivesim
// --world-seed) against its prior map with errors, with real mapserver, mapctl and localizer
// processes on loopback, approves every proposal after each drive and compares the merged map
// with the true world (summary.json of fleet_compare.py). The full run (5 x 180 s) and its
// table: mapdb/README.md, "Fleet experiment".

#include <cstdlib>

#include <gtest/gtest.h>

#include "tests/helpers/experiment_runner.h"
#include "tests/helpers/test_paths.h"

namespace rl {
namespace {

using testing::SummaryNumber;

TEST(FleetExperimentTest, FiveShortDrivesRepairThePriorMap) {
  if (std::system("/usr/bin/python3 -c 'import numpy, scipy' 2> /dev/null && command -v curl > /dev/null") != 0) {
    GTEST_SKIP() << "needs /usr/bin/python3 with numpy and scipy, and curl";
  }
  const testing::ExperimentRun run = testing::RunExperiment(
      // The first design (routes from one junction, not the 300 m area of the full run): 25 s
      // random walks from random places in the area would share few streets.
      "fleet.sh --bin " + testing::BinaryDir() + "/bin --duration 25 --route-area-m 0",
      testing::MakeTempDir("rl_fleet_experiment"));
  ASSERT_EQ(run.exit_status, 0) << run.log;
  ASSERT_TRUE(run.has_summary) << run.summary_error << "\n" << run.log;
  const json::Value& s = run.summary;
  ASSERT_NE(s.Find("drives"), nullptr);
  EXPECT_EQ(s.Find("drives")->size(), 5u);

  // What five 25 s drives achieve (world 5, seeds 34,67,83,101,113; measured 7 of 7 added
  // (0.064 m), 6 of 7 moved within 0.3 m, error 0.184 -> 0.095 m (x0.52), 0 of 251 occluded
  // retired, 1 landmark wrongly added), asserted with margins: the run's timing (uploads, tile
  // refreshes) varies, and the localizer's estimates with the radar features (x0.31 before the
  // radar corner features came in).
  // Additions: most missing landmarks that three drives saw are in the map, within 0.1 m.
  EXPECT_GE(SummaryNumber(s, "missing_in_view"), 3.0) << run.log;
  EXPECT_GE(SummaryNumber(s, "added_share"), 0.6) << run.log;
  EXPECT_LT(SummaryNumber(s, "added_error_mean_m"), 0.1) << run.log;
  EXPECT_LE(SummaryNumber(s, "false_additions"), 2.0) << run.log;
  // Moves: some moved landmarks are moved to within 0.3 m, and on the whole they come closer.
  EXPECT_GE(SummaryNumber(s, "moved_within_0_3m"), 2.0) << run.log;
  EXPECT_LT(SummaryNumber(s, "moved_error_mean_m"), SummaryNumber(s, "moved_prior_error_mean_m")) << run.log;
  // Refinement: the landmarks two drives saw, their mean error cut by more than a third (the
  // issue's halving is the full experiment's figure, mapdb/README.md).
  EXPECT_GE(SummaryNumber(s, "matched"), 50.0) << run.log;
  EXPECT_LE(SummaryNumber(s, "error_ratio"), 0.65) << run.log;
  // Retirements: landmarks that are still there (occluded ones included) are not retired.
  EXPECT_GE(SummaryNumber(s, "occluded"), 50.0) << run.log;
  EXPECT_LT(SummaryNumber(s, "occluded_retired_share"), 0.02) << run.log;
  EXPECT_LT(SummaryNumber(s, "present_retired_share"), 0.02) << run.log;
}

}  // namespace
}  // namespace rl
