#include "localizer/radar/odr.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace rl::radar {

double DopplerModel(const OdrObservation& o, double azimuth_rad, const Eigen::Vector3d& x) {
  return DopplerModelGradient(o, azimuth_rad).dot(x);
}

Eigen::Vector3d DopplerModelGradient(const OdrObservation& o, double azimuth_rad) {
  const double c = std::cos(azimuth_rad), s = std::sin(azimuth_rad);
  // One row of M_j S_j, Eq. (s_j_m_j): [cos sin] * [[-y_j, 1, 0], [x_j, 0, 1]].
  return {o.sensor_x_m * s - o.sensor_y_m * c, c, s};
}

double DopplerModelAzimuthDerivative(const OdrObservation& o, double azimuth_rad,
                                     const Eigen::Vector3d& x) {
  const double c = std::cos(azimuth_rad), s = std::sin(azimuth_rad);
  const double vsx = x[1] - x[0] * o.sensor_y_m;  // Sensor velocity in the vehicle frame.
  const double vsy = x[2] + x[0] * o.sensor_x_m;
  return -s * vsx + c * vsy;
}

bool SolveLeastSquares(const std::vector<OdrObservation>& observations, Eigen::Vector3d* motion,
                       Eigen::Matrix3d* covariance) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& o : observations) {
    const Eigen::Vector3d g = DopplerModelGradient(o, o.azimuth_rad);
    const double w = 1.0 / (o.sigma_velocity_mps * o.sigma_velocity_mps);
    normal.noalias() += w * g * g.transpose();
    rhs += w * g * o.velocity_mps;
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
  if (observations.size() < 3 || lu.rank() < 3) return false;
  *motion = lu.solve(rhs);
  if (covariance != nullptr) {
    double cost = 0.0;
    for (const auto& o : observations) {
      const double r = (o.velocity_mps - DopplerModel(o, o.azimuth_rad, *motion)) /
                       o.sigma_velocity_mps;
      cost += r * r;
    }
    const double dof = std::max<double>(1.0, static_cast<double>(observations.size()) - 3.0);
    *covariance = lu.inverse() * (cost / dof);
  }
  return true;
}

namespace {

struct Problem {
  const std::vector<OdrObservation>* observations;
  std::vector<double> theta;  // Observed azimuths (possibly bias-compensated).
  std::vector<double> y;      // Observed velocities (possibly bias-compensated).
  std::vector<double> cos0, sin0;  // cos/sin of theta: the iterations rotate them by delta.
  void UpdateTrig() {
    cos0.resize(theta.size());
    sin0.resize(theta.size());
    for (size_t i = 0; i < theta.size(); ++i) {
      cos0[i] = std::cos(theta[i]);
      sin0[i] = std::sin(theta[i]);
    }
  }
};

// cos and sin of theta_i + delta without trigonometric calls for the small deltas that azimuth
// noise gives (series to the 6th order: error < 1e-13 for |delta| < 0.05).
inline void CosSin(const Problem& p, size_t i, double delta, double* c, double* s) {
  double cd, sd;
  if (std::abs(delta) < 0.05) {
    const double d2 = delta * delta;
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0));
    sd = delta * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 / 5040.0)));
  } else {
    cd = std::cos(delta);
    sd = std::sin(delta);
  }
  *c = p.cos0[i] * cd - p.sin0[i] * sd;
  *s = p.sin0[i] * cd + p.cos0[i] * sd;
}

// Model value f, azimuth derivative h and gradient g (optional) at (cos, sin).
inline void Eval(const OdrObservation& o, double c, double s, const Eigen::Vector3d& x, double* f,
                 double* h, Eigen::Vector3d* g) {
  const double vsx = x[1] - x[0] * o.sensor_y_m;
  const double vsy = x[2] + x[0] * o.sensor_x_m;
  *f = c * vsx + s * vsy;
  *h = -s * vsx + c * vsy;
  if (g != nullptr) *g = Eigen::Vector3d(o.sensor_x_m * s - o.sensor_y_m * c, c, s);
}

double Cost(const Problem& p, const Eigen::Vector3d& x, const std::vector<double>& delta) {
  double cost = 0.0;
  const auto& obs = *p.observations;
  for (size_t i = 0; i < obs.size(); ++i) {
    double c, s, f, h;
    CosSin(p, i, delta[i], &c, &s);
    Eval(obs[i], c, s, x, &f, &h, nullptr);
    const double e = (p.y[i] - f) / obs[i].sigma_velocity_mps;
    const double d = delta[i] / obs[i].sigma_azimuth_rad;
    cost += e * e + d * d;
  }
  return cost;
}

// For fixed x, each delta_i minimises its own 1D cost: a few safeguarded Newton steps. This
// makes the outer iteration a variable projection (the joint Gauss-Newton step alone converges
// only linearly when the azimuth noise is wide).
void RefineDeltas(const Problem& p, const Eigen::Vector3d& x, std::vector<double>* delta) {
  const auto& obs = *p.observations;
  for (size_t i = 0; i < obs.size(); ++i) {
    const double inv_sy2 = 1.0 / (obs[i].sigma_velocity_mps * obs[i].sigma_velocity_mps);
    const double inv_st2 = 1.0 / (obs[i].sigma_azimuth_rad * obs[i].sigma_azimuth_rad);
    double d = (*delta)[i];
    for (int k = 0; k < 3; ++k) {
      double c, s, f, h;
      CosSin(p, i, d, &c, &s);
      Eval(obs[i], c, s, x, &f, &h, nullptr);
      const double e = p.y[i] - f;
      const double grad = -e * h * inv_sy2 + d * inv_st2;      // Half the derivative.
      const double hess = std::max(h * h * inv_sy2 + e * f * inv_sy2 + inv_st2, 0.1 * inv_st2);
      const double step = grad / hess;
      d -= step;
      // Newton converges quadratically: after a step below 1e-7 rad the remaining error is of
      // order 1e-14 rad.
      if (std::abs(step) < 1e-7) break;
    }
    (*delta)[i] = d;
  }
}

// Levenberg-Marquardt on (x, delta) with the arrowhead normal matrix reduced to 3x3.
// Returns the Schur complement at the solution (the information of x, delta marginalised).
Eigen::Matrix3d Fit(const Problem& p, const OdrOptions& options, Eigen::Vector3d* x,
                    std::vector<double>* delta, int* iterations, bool* converged,
                    double* final_cost) {
  const auto& obs = *p.observations;
  const size_t n = obs.size();
  std::vector<double> d_diag(n), b(n), new_delta(n);
  std::vector<Eigen::Vector3d> cross(n);
  double lambda = 1e-6;
  double cost = Cost(p, *x, *delta);
  *converged = false;
  int it = 0;
  for (; it < options.max_iterations; ++it) {
    // Normal equations J^T J and gradient J^T r at the current point.
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d grad_x = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      const double inv_sy = 1.0 / obs[i].sigma_velocity_mps;
      const double inv_st = 1.0 / obs[i].sigma_azimuth_rad;
      double c, s, f, hi;
      Eigen::Vector3d g;
      CosSin(p, i, (*delta)[i], &c, &s);
      Eval(obs[i], c, s, *x, &f, &hi, &g);
      g *= inv_sy;                                   // -de/dx
      hi *= inv_sy;                                  // -de/ddelta
      const double e = (p.y[i] - f) * inv_sy;
      a.noalias() += g * g.transpose();
      cross[i] = g * hi;
      d_diag[i] = hi * hi + inv_st * inv_st;
      grad_x -= g * e;                                             // J_x^T r
      b[i] = -hi * e + (*delta)[i] * inv_st * inv_st;              // J_delta^T r
    }
    // Try steps with increasing damping until the cost decreases.
    bool improved = false;
    for (int attempt = 0; attempt < 20; ++attempt) {
      Eigen::Matrix3d sm = a + lambda * Eigen::Matrix3d(a.diagonal().asDiagonal());
      Eigen::Vector3d rhs = -grad_x;
      for (size_t i = 0; i < n; ++i) {
        const double dd = d_diag[i] * (1.0 + lambda);
        sm.noalias() -= cross[i] * cross[i].transpose() / dd;
        rhs += cross[i] * b[i] / dd;
      }
      if (options.fix_vy) {  // Remove the third unknown from the reduced system.
        sm.row(2).setZero();
        sm.col(2).setZero();
        sm(2, 2) = 1.0;
        rhs[2] = 0.0;
      }
      const Eigen::Vector3d dx = sm.ldlt().solve(rhs);
      for (size_t i = 0; i < n; ++i) {
        new_delta[i] = (*delta)[i] + (-b[i] - cross[i].dot(dx)) / (d_diag[i] * (1.0 + lambda));
      }
      const Eigen::Vector3d new_x = *x + dx;
      RefineDeltas(p, new_x, &new_delta);
      const double new_cost = Cost(p, new_x, new_delta);
      if (std::isfinite(new_cost) && new_cost <= cost) {
        const double step = dx.norm() / std::max(1e-12, x->norm());
        const double drop = (cost - new_cost) / std::max(1e-300, cost);
        *x = new_x;
        delta->swap(new_delta);
        cost = new_cost;
        lambda = std::max(1e-12, lambda * 0.1);
        improved = true;
        if (step < options.relative_tolerance || drop < options.relative_tolerance) {
          *converged = true;
        }
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) {  // No descent possible: at the minimum to machine precision.
      *converged = true;
    }
    if (*converged) break;
  }
  // Schur complement of the undamped normal matrix at the solution.
  Eigen::Matrix3d schur = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double inv_sy = 1.0 / obs[i].sigma_velocity_mps;
    const double inv_st = 1.0 / obs[i].sigma_azimuth_rad;
    double c, s, f, hi;
    Eigen::Vector3d g;
    CosSin(p, i, (*delta)[i], &c, &s);
    Eval(obs[i], c, s, *x, &f, &hi, &g);
    g *= inv_sy;
    hi *= inv_sy;
    const double dd = hi * hi + inv_st * inv_st;
    schur.noalias() += g * g.transpose() - (g * hi) * (g * hi).transpose() / dd;
  }
  if (options.fix_vy) {
    schur.row(2).setZero();
    schur.col(2).setZero();
  }
  *iterations += it + 1;
  *final_cost = cost;
  return schur;
}

}  // namespace

OdrResult SolveOdr(const std::vector<OdrObservation>& observations, const Eigen::Vector3d& start,
                   const OdrOptions& options) {
  OdrResult result;
  const size_t n = observations.size();
  if (n < 4) return result;
  Problem p{&observations, {}, {}, {}, {}};
  p.theta.resize(n);
  p.y.resize(n);
  for (size_t i = 0; i < n; ++i) {
    p.theta[i] = observations[i].azimuth_rad;
    p.y[i] = observations[i].velocity_mps;
  }
  p.UpdateTrig();
  Eigen::Vector3d x = start;
  if (options.fix_vy) x[2] = options.fixed_vy_mps;
  std::vector<double> delta(n, 0.0);
  bool converged = false;
  double cost = 0.0;
  Eigen::Matrix3d schur = Fit(p, options, &x, &delta, &result.iterations, &converged, &cost);

  const int passes = options.bias_compensation ? options.compensation_passes : 0;
  for (int pass = 0; pass < passes; ++pass) {
    // Move each observation by kappa/2 along the normal of the fitted curve at its foot point
    // (coordinates normalised by the sigmas), undoing the expected scatter to the convex side.
    double largest_shift = 0.0;  // In units of the sigmas.
    for (size_t i = 0; i < n; ++i) {
      const auto& o = observations[i];
      const double th = o.azimuth_rad + delta[i];
      const double w1 = DopplerModelAzimuthDerivative(o, th, x) * o.sigma_azimuth_rad /
                        o.sigma_velocity_mps;                        // dw/du
      const double w2 = -DopplerModel(o, th, x) * o.sigma_azimuth_rad * o.sigma_azimuth_rad /
                        o.sigma_velocity_mps;                        // d2w/du2 (f'' = -f)
      const double norm = std::sqrt(1.0 + w1 * w1);
      const double kappa = w2 / (norm * norm * norm);
      p.theta[i] = o.azimuth_rad + 0.5 * kappa * (-w1 / norm) * o.sigma_azimuth_rad;
      p.y[i] = o.velocity_mps + 0.5 * kappa * (1.0 / norm) * o.sigma_velocity_mps;
      largest_shift = std::max(largest_shift, std::abs(0.5 * kappa));
    }
    // Shifts below 1e-3 sigma change the estimate far below its own uncertainty: skip the refit
    // (the usual case for datasheet azimuth noise; it matters for wide azimuth noise).
    if (largest_shift < options.min_compensation_shift_sigmas) break;
    // delta is relative to the shifted azimuths: keep the same foot points.
    for (size_t i = 0; i < n; ++i) delta[i] = observations[i].azimuth_rad + delta[i] - p.theta[i];
    p.UpdateTrig();
    schur = Fit(p, options, &x, &delta, &result.iterations, &converged, &cost);
  }

  result.converged = converged && x.allFinite();
  result.motion = x;
  result.cost = cost;
  const int num_unknowns = options.fix_vy ? 2 : 3;
  result.residual_variance =
      cost / std::max<double>(1.0, static_cast<double>(n) - num_unknowns);
  const Eigen::Matrix2d schur2 = schur.topLeftCorner<2, 2>();
  Eigen::FullPivLU<Eigen::Matrix3d> lu(schur);
  Eigen::FullPivLU<Eigen::Matrix2d> lu2(schur2);
  if (!options.fix_vy && lu.rank() == 3) {
    result.covariance_unscaled = lu.inverse();
  } else if (options.fix_vy && lu2.rank() == 2) {
    result.covariance_unscaled.setZero();
    result.covariance_unscaled.topLeftCorner<2, 2>() = lu2.inverse();
  } else {
    result.converged = false;
  }
  result.covariance = result.covariance_unscaled * result.residual_variance;
  result.azimuth_corrections_rad = std::move(delta);
  return result;
}

}  // namespace rl::radar
