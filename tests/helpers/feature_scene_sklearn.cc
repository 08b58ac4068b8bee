#include "tests/helpers/feature_scene_sklearn.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "localizer/radar/optics.h"
#include "tests/helpers/feature_scene.h"
#include "tests/helpers/test_paths.h"

namespace rl::radar {

namespace {

bool SameDistance(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return std::isinf(a) && std::isinf(b);
  return std::abs(a - b) <= 1e-9;
}

}  // namespace

void ExpectOpticsMatchesScikitLearn(const std::vector<Eigen::Vector2d>& points, int min_samples,
                                    double max_eps_m, double xi) {
  const std::string dir = rl::testing::MakeTempDir("optics_ref");
  const std::string in = dir + "/points.csv", out = dir + "/sklearn.csv";
  rl::testing::WritePointsCsv(in, points);
  std::string log;
  const int rc = rl::testing::RunPythonReference(
      "optics_reference.py", {in, out, std::to_string(min_samples), std::to_string(max_eps_m),
                              std::to_string(xi)}, &log);
  ASSERT_EQ(rc, 0) << "scikit-learn reference failed (is python3-sklearn installed?):\n" << log;
  const auto rows = rl::testing::ReadCsvRows(out, nullptr);
  ASSERT_EQ(rows.size(), points.size());

  OpticsOptions options;
  options.min_samples = min_samples;
  options.max_eps_m = max_eps_m;
  const OpticsResult mine = ComputeOptics(points, options);
  XiOptions xi_options;
  xi_options.xi = xi;
  xi_options.min_samples = min_samples;
  xi_options.min_cluster_size = min_samples;
  xi_options.predecessor_correction = false;  // See XiOptions::predecessor_correction.
  const XiClustering clusters = ExtractXiClusters(mine, xi_options);

  int order_mismatches = 0, reach_mismatches = 0, core_mismatches = 0, pred_mismatches = 0,
      label_mismatches = 0, ties_broken_otherwise = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const int ref_order = std::stoi(rows[i][0]);
    const double ref_reach = std::strtod(rows[i][1].c_str(), nullptr);
    const double ref_core = std::strtod(rows[i][2].c_str(), nullptr);
    const int ref_pred = std::stoi(rows[i][3]);
    const int ref_label = std::stoi(rows[i][4]);
    if (mine.ordering[i] != ref_order) {
      ++order_mismatches;
      // A different order is acceptable only where the two candidates tie in reachability.
      if (SameDistance(mine.reachability_m[mine.ordering[i]], mine.reachability_m[ref_order])) {
        ++ties_broken_otherwise;
      }
    }
    if (!SameDistance(mine.reachability_m[i], ref_reach)) ++reach_mismatches;
    if (!SameDistance(mine.core_distance_m[i], ref_core)) ++core_mismatches;
    if (mine.predecessor[i] != ref_pred) ++pred_mismatches;
    if (clusters.labels[i] != ref_label) ++label_mismatches;
  }
  EXPECT_EQ(core_mismatches, 0);
  EXPECT_EQ(reach_mismatches, 0);
  EXPECT_EQ(order_mismatches, ties_broken_otherwise) << "orderings differ beyond ties";
  if (order_mismatches == 0) {
    EXPECT_EQ(pred_mismatches, 0);
    EXPECT_EQ(label_mismatches, 0);
  }
  ::testing::Test::RecordProperty("points", static_cast<int>(points.size()));
  ::testing::Test::RecordProperty("order_mismatches", order_mismatches);
}

}  // namespace rl::radar
