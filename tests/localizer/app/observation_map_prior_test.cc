#include <gtest/gtest.h>

#include "localizer/app/run_observations.h"

namespace rl::app {
namespace {

// An associated pole whose estimate fused the observations x_obs (information lambda_obs I)
// with the map prior at x_map (sigma hypot(0.3, 0.1) m): the report carries x_obs.
class ObservationMapPriorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto p = Projection::LocalTransverseMercator({43.782, -79.466});
    ASSERT_TRUE(p.ok());
    projection_ = std::move(*p);
    options_.vehicle_id = "robot1";
    options_.drive_id = "mrclam1_robot1";
    LocalMapLandmark pole;
    pole.id = "6";
    pole.landmark_class = LandmarkClass::kPole;
    pole.points_m = {x_map_};
    pole.sigma_m = 0.3;
    map_ = {pole};
  }

  slam::LandmarkState Fused(double lambda_obs) const {
    const double lambda_map = 1.0 / (0.3 * 0.3 + 0.1 * 0.1);
    slam::LandmarkState s;
    s.id = 1;
    s.landmark_class = LandmarkClass::kPole;
    s.value = (lambda_obs * x_obs_ + lambda_map * x_map_) / (lambda_obs + lambda_map);
    s.covariance = Eigen::Matrix2d::Identity() / lambda_obs;
    s.num_observations = 12;
    s.first_seen = Timestamp(1.0);
    s.last_seen = Timestamp(2.0);
    s.map_id = "6";
    return s;
  }

  Eigen::Vector2d Reported(const ObservationReportOptions& options, const slam::LandmarkState& s,
                           int64_t* removed) const {
    ObservationReporter r(options, *projection_, {}, nullptr);
    r.SetMap(map_);
    r.AddPose(0.0, SE2(0.0, 0.0, 0.0), Eigen::Matrix3d::Identity() * 0.01);
    const auto batches = r.Collect(10.0, {s}, 1, /*final=*/true);
    EXPECT_EQ(batches.size(), 1u);
    if (batches.size() != 1u || batches[0].associated_size() != 1) return Eigen::Vector2d::Constant(NAN);
    const auto& g = batches[0].associated(0).estimated_geometry_wgs84(0);
    auto back = projection_->Forward({g.lat_deg(), g.lon_deg()});
    EXPECT_TRUE(back.ok());
    *removed = r.counts().map_prior_removed;
    return back.ok() ? *back : Eigen::Vector2d::Constant(NAN);
  }

  const Eigen::Vector2d x_map_{5.3, 4.6};   // The map's (wrong) position, frame m.
  const Eigen::Vector2d x_obs_{5.0, 5.0};   // What the observations say.
  std::unique_ptr<Projection> projection_;
  ObservationReportOptions options_;
  std::vector<LocalMapLandmark> map_;
};

TEST_F(ObservationMapPriorTest, ReportsTheObservationsEstimateWithoutTheMapPrior) {
  int64_t removed = 0;
  // Few observations: the prior pulled the estimate half way (lambda_obs = lambda_map = 10).
  const slam::LandmarkState weak = Fused(10.0);
  ASSERT_GT((weak.value - x_obs_).norm(), 0.2);
  EXPECT_NEAR((Reported(options_, weak, &removed) - x_obs_).norm(), 0.0, 1e-6);
  EXPECT_EQ(removed, 1);
  // Many observations: the prior barely moved it, and nothing more is taken off.
  EXPECT_NEAR((Reported(options_, Fused(1e4), &removed) - x_obs_).norm(), 0.0, 1e-6);
}

TEST_F(ObservationMapPriorTest, KeepsTheEstimateWhenAskedOrWhenTheMapLandmarkIsUnknown) {
  int64_t removed = 0;
  const slam::LandmarkState s = Fused(10.0);
  ObservationReportOptions keep = options_;
  keep.remove_map_prior = false;
  EXPECT_NEAR((Reported(keep, s, &removed) - s.value).norm(), 0.0, 1e-6);
  EXPECT_EQ(removed, 0);
  slam::LandmarkState other = s;
  other.map_id = "7";  // Not in the vehicle's map: no prior to take off.
  EXPECT_NEAR((Reported(options_, other, &removed) - s.value).norm(), 0.0, 1e-6);
  EXPECT_EQ(removed, 0);
}

TEST_F(ObservationMapPriorTest, LongLivedStateIsReportedOncePerVisitWithItsNewDetections) {
  for (const bool each_visit : {true, false}) {
    ObservationReportOptions options = options_;
    options.report_each_visit = each_visit;
    options.remove_map_prior = false;
    ObservationReporter r(options, *projection_, {}, nullptr);
    r.SetMap(map_);
    r.AddPose(0.0, SE2(0.0, 0.0, 0.0), Eigen::Matrix3d::Identity() * 0.01);
    slam::LandmarkState s = Fused(1e4);
    s.num_observations = 10;
    s.last_seen = Timestamp(2.0);
    const auto first = r.Collect(10.0, {s}, 1, /*final=*/false);
    ASSERT_EQ(first.size(), 1u);
    ASSERT_EQ(first[0].associated_size(), 1);
    EXPECT_EQ(first[0].associated(0).num_detections(), 10);
    // Seen again from t = 12 to 14 s: 15 more detections, a new estimate.
    s.num_observations = 25;
    s.last_seen = Timestamp(14.0);
    s.value += Eigen::Vector2d(0.1, 0.0);
    EXPECT_TRUE(r.Collect(16.0, {s}, 1, /*final=*/false).empty());  // Not settled yet.
    const auto second = r.Collect(26.0, {s}, 1, /*final=*/false);
    if (!each_visit) {
      EXPECT_TRUE(second.empty());
      continue;
    }
    ASSERT_EQ(second.size(), 1u);
    ASSERT_EQ(second[0].associated_size(), 1);
    EXPECT_EQ(second[0].associated(0).num_detections(), 15);
    const auto& g = second[0].associated(0).estimated_geometry_wgs84(0);
    auto back = projection_->Forward({g.lat_deg(), g.lon_deg()});
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR((*back - s.value).norm(), 0.0, 1e-6);
    EXPECT_TRUE(r.Collect(36.0, {s}, 1, /*final=*/true).empty());  // Nothing new.
  }
}

TEST_F(ObservationMapPriorTest, RejectsNegativeModelSigma) {
  ObservationReportOptions bad = options_;
  bad.map_model_sigma_m = -0.1;
  EXPECT_FALSE(bad.Validate().ok());
  bad = options_;
  bad.map_default_sigma_m = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace rl::app
