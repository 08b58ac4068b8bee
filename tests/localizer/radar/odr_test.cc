// ODR / ODRc (Step 3a): Jacobians against numeric differentiation, agreement with scipy.odr,
// and the bias that ODR removes compared with least squares.

#include "localizer/radar/odr.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/json.h"
#include "tests/helpers/radar_scene.h"
#include "tests/helpers/test_paths.h"

namespace rl::radar {
namespace {

// Observations of a static world seen by `num_radars` radars of the standard car.
std::vector<OdrObservation> MakeObservations(const Eigen::Vector3d& x, int num_radars, int per_radar,
                                             double sigma_az, double sigma_v, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.3, 1.3);
  std::vector<OdrObservation> obs;
  for (const auto& s : testing::StandardCarRadars(num_radars)) {
    for (int i = 0; i < per_radar; ++i) {
      OdrObservation o;
      o.sensor_x_m = s.x_m;
      o.sensor_y_m = s.y_m;
      o.sigma_azimuth_rad = sigma_az;
      o.sigma_velocity_mps = sigma_v;
      const double theta = s.yaw_rad + unit(rng);
      o.velocity_mps = DopplerModel(o, theta, x) + sigma_v * normal(rng);
      o.azimuth_rad = theta + sigma_az * normal(rng);
      obs.push_back(o);
    }
  }
  return obs;
}

TEST(Odr, ModelDerivativesMatchNumericDifferentiation) {
  OdrObservation o;
  o.sensor_x_m = 3.2;
  o.sensor_y_m = -0.7;
  const Eigen::Vector3d x(0.3, 11.0, -0.4);
  for (double theta : {-2.5, -1.0, 0.0, 0.4, 1.7, 3.0}) {
    const double h = 1e-6;
    const double numeric_theta =
        (DopplerModel(o, theta + h, x) - DopplerModel(o, theta - h, x)) / (2 * h);
    EXPECT_NEAR(DopplerModelAzimuthDerivative(o, theta, x), numeric_theta, 1e-6);
    const Eigen::Vector3d g = DopplerModelGradient(o, theta);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      EXPECT_NEAR(g[k], (DopplerModel(o, theta, xp) - DopplerModel(o, theta, xm)) / (2 * h), 1e-6);
    }
  }
}

TEST(Odr, NoiseFreeDataGiveTheExactMotion) {
  const Eigen::Vector3d x(-0.25, 9.0, 0.3);
  auto obs = MakeObservations(x, 4, 40, 1e-9, 1e-9, 3);
  for (auto& o : obs) { o.sigma_azimuth_rad = 0.0087; o.sigma_velocity_mps = 0.03; }
  OdrOptions plain;
  plain.bias_compensation = false;
  const OdrResult r = SolveOdr(obs, Eigen::Vector3d(0.0, 8.0, 0.0), plain);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR((r.motion - x).norm(), 0.0, 1e-7);
  // The compensation assumes the stated noise, so it moves noise-free data by O(sigma^2) only.
  const OdrResult rc = SolveOdr(obs, Eigen::Vector3d(0.0, 8.0, 0.0), OdrOptions{});
  ASSERT_TRUE(rc.converged);
  EXPECT_NEAR((rc.motion - x).norm(), 0.0, 1e-3);
}

TEST(Odr, FixedVyWithOneRadar) {
  const Eigen::Vector3d x(0.2, 10.0, 0.0);
  const auto obs = MakeObservations(x, 1, 80, 0.0087, 0.03, 5);
  OdrOptions options;
  options.fix_vy = true;
  const OdrResult r = SolveOdr(obs, Eigen::Vector3d(0.0, 9.0, 0.0), options);
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.motion[2], 0.0);
  EXPECT_NEAR(r.motion[1], 10.0, 0.05);
  EXPECT_NEAR(r.motion[0], 0.2, 0.02);
  EXPECT_EQ(r.covariance(2, 2), 0.0);
}

TEST(Odr, AgreesWithScipyOdr) {
  const std::string python = "/usr/bin/python3";
  const std::string script = testing::SourceDir() + "/tests/localizer/radar/odr_scipy_reference.py";
  ASSERT_EQ(std::system((python + " -c 'import scipy.odr' 2>/dev/null").c_str()), 0)
      << "scipy is missing: apt-get install python3-scipy (deploy/install-deps.sh)";
  const std::string dir = testing::MakeTempDir("odr_scipy");
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Vector3d x(0.1 * (trial - 1.5), 6.0 + 3.0 * trial, 0.1 * trial);
    // Wide noise so that ODR, least squares and the start differ clearly.
    const auto obs = MakeObservations(x, 2 + trial, 30, 0.03, 0.1, 100 + trial);
    Eigen::Vector3d start;
    ASSERT_TRUE(SolveLeastSquares(obs, &start, nullptr));
    const std::string in = dir + "/in" + std::to_string(trial) + ".csv";
    const std::string out = dir + "/out" + std::to_string(trial) + ".json";
    {
      std::ofstream f(in);
      f.precision(17);
      f << "start," << start[0] << "," << start[1] << "," << start[2] << "\n";
      for (const auto& o : obs) {
        f << o.azimuth_rad << "," << o.velocity_mps << "," << o.sensor_x_m << "," << o.sensor_y_m
          << "," << o.sigma_azimuth_rad << "," << o.sigma_velocity_mps << "\n";
      }
    }
    ASSERT_EQ(std::system((python + " " + script + " " + in + " " + out).c_str()), 0);
    std::ifstream f(out);
    std::stringstream text;
    text << f.rdbuf();
    auto ref = json::Parse(text.str());
    ASSERT_TRUE(ref.ok()) << ref.status().ToString();
    OdrOptions plain;
    plain.bias_compensation = false;  // scipy.odr computes plain ODR.
    const OdrResult r = SolveOdr(obs, start, plain);
    ASSERT_TRUE(r.converged);
    const auto& beta = (*ref->Find("beta")).as_array();
    const auto& cov = (*ref->Find("cov_beta")).as_array();
    for (int k = 0; k < 3; ++k) {
      const double b = beta[k].as_number();
      EXPECT_NEAR(r.motion[k], b, 1e-6 * std::max(1.0, std::abs(b))) << "trial " << trial << " k " << k;
      for (int l = 0; l < 3; ++l) {
        const double c = cov[k].as_array()[l].as_number();
        EXPECT_NEAR(r.covariance_unscaled(k, l), c, 1e-4 * std::sqrt(std::abs(
            r.covariance_unscaled(k, k) * r.covariance_unscaled(l, l))) + 1e-15)
            << "cov " << k << l << " trial " << trial;
      }
    }
    EXPECT_NEAR(r.residual_variance, ref->Find("res_var")->as_number(),
                1e-6 * ref->Find("res_var")->as_number());
  }
}

TEST(Odr, ReducesTheLeastSquaresBiasOfAzimuthNoise) {
  // Wide azimuth noise biases least squares (errors in the regressors); ODR has a smaller
  // bias of the other sign (incidental azimuths of a curved model), which the compensation
  // reduces further. Monte Carlo over fixed seeds.
  const Eigen::Vector3d x(0.3, 15.0, 0.2);
  double bias_ls = 0.0, bias_odr = 0.0, bias_odrc = 0.0;
  const int trials = 40;
  OdrOptions plain;
  plain.bias_compensation = false;
  for (int t = 0; t < trials; ++t) {
    const auto obs = MakeObservations(x, 4, 100, 0.08, 0.05, 1000 + t);
    Eigen::Vector3d ls;
    ASSERT_TRUE(SolveLeastSquares(obs, &ls, nullptr));
    const OdrResult r = SolveOdr(obs, ls, plain);
    const OdrResult rc = SolveOdr(obs, ls, OdrOptions{});
    ASSERT_TRUE(r.converged) << r.iterations;
    ASSERT_TRUE(rc.converged) << rc.iterations;
    bias_ls += (ls[1] - x[1]) / trials;
    bias_odr += (r.motion[1] - x[1]) / trials;
    bias_odrc += (rc.motion[1] - x[1]) / trials;
  }
  // Measured here: LS -0.043, ODR +0.032, ODRc +0.009 m/s (4.6 deg azimuth noise, 15 m/s).
  std::printf("vx bias: LS %.4f  ODR %.4f  ODRc %.4f m/s\n", bias_ls, bias_odr, bias_odrc);
  EXPECT_LT(std::abs(bias_odr), std::abs(bias_ls));
  EXPECT_LT(std::abs(bias_odrc), std::abs(bias_odr));
}

TEST(Odr, CovarianceMatchesTheSpreadOfEstimates) {
  const Eigen::Vector3d x(0.1, 10.0, 0.0);
  std::vector<Eigen::Vector3d> estimates;
  Eigen::Matrix3d mean_cov = Eigen::Matrix3d::Zero();
  const int trials = 60;
  for (int t = 0; t < trials; ++t) {
    const auto obs = MakeObservations(x, 4, 60, 0.0087, 0.03, 500 + t);
    const OdrResult r = SolveOdr(obs, Eigen::Vector3d(0, 9, 0), OdrOptions{});
    ASSERT_TRUE(r.converged);
    estimates.push_back(r.motion);
    mean_cov += r.covariance / trials;
  }
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (const auto& e : estimates) var += (e - x).cwiseAbs2() / trials;
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(var[k], 0.5 * mean_cov(k, k)) << k;
    EXPECT_LT(var[k], 2.0 * mean_cov(k, k)) << k;
  }
}

TEST(Odr, GivenCosSinGiveTheSameFit) {
  // Wide azimuth noise (the compensation refits) and datasheet noise (the refit is skipped).
  for (const double sigma_az : {0.08, 0.0087}) {
    const auto obs = MakeObservations(Eigen::Vector3d(0.3, 15.0, 0.2), 4, 80, sigma_az, 0.05, 7);
    std::vector<Eigen::Vector2d> cos_sin;
    for (const auto& o : obs) {
      cos_sin.emplace_back(std::cos(o.azimuth_rad), std::sin(o.azimuth_rad));
    }
    const Eigen::Vector3d start(0.0, 14.0, 0.0);
    OdrWorkspace workspace;
    const OdrResult a = SolveOdr(obs, start, OdrOptions{});
    const OdrResult b = SolveOdr(obs, cos_sin, start, OdrOptions{}, &workspace);
    ASSERT_TRUE(a.converged);
    ASSERT_TRUE(b.converged);
    EXPECT_EQ(a.iterations, b.iterations) << sigma_az;
    EXPECT_LT((a.motion - b.motion).cwiseAbs().maxCoeff(), 1e-12) << sigma_az;
    EXPECT_LT((a.covariance - b.covariance).cwiseAbs().maxCoeff(), 1e-12) << sigma_az;
    // cos/sin of other azimuths give another fit; a size mismatch is refused.
    std::vector<Eigen::Vector2d> rotated;
    for (const auto& o : obs) {
      rotated.emplace_back(std::cos(o.azimuth_rad + 0.05), std::sin(o.azimuth_rad + 0.05));
    }
    const OdrResult c = SolveOdr(obs, rotated, start, OdrOptions{}, &workspace);
    EXPECT_GT((a.motion - c.motion).norm(), 1e-3) << sigma_az;
    cos_sin.pop_back();
    EXPECT_FALSE(SolveOdr(obs, cos_sin, start, OdrOptions{}, &workspace).converged);
  }
}

TEST(Odr, TooFewObservationsDoNotConverge) {
  const auto obs = MakeObservations(Eigen::Vector3d(0, 5, 0), 1, 3, 0.01, 0.03, 1);
  EXPECT_FALSE(SolveOdr(obs, Eigen::Vector3d::Zero(), OdrOptions{}).converged);
}

}  // namespace
}  // namespace rl::radar
