#include "localizer/radar/odr.h"

#include <algorithm>
#include <cmath>
#include <memory>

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

// cos and sin of (c0, s0) rotated by delta without trigonometric calls for the small angles that
// azimuth noise gives (series to the 6th order: error < 1e-13 for |delta| < 0.05).
inline void Rotate(double c0, double s0, double delta, double* c, double* s) {
  double cd, sd;
  if (std::abs(delta) < 0.05) {
    const double d2 = delta * delta;
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0));
    sd = delta * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 / 5040.0)));
  } else {
    cd = std::cos(delta);
    sd = std::sin(delta);
  }
  *c = c0 * cd - s0 * sd;
  *s = s0 * cd + c0 * sd;
}

// Symmetric 3x3 sum of weighted outer products w g g^T (the six distinct entries).
struct SymmetricSum3 {
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  void Add(double w, double g0, double g1, double g2) {
    const double w0 = w * g0, w1 = w * g1;
    xx += w0 * g0;
    xy += w0 * g1;
    xz += w0 * g2;
    yy += w1 * g1;
    yz += w1 * g2;
    zz += w * g2 * g2;
  }
  Eigen::Matrix3d Full() const {
    Eigen::Matrix3d m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

// The linearisation of the ODR cost at (x, delta): the arrowhead normal matrix
//   [A  C^T; C  D] (A = sum g_i g_i^T, C with rows cross_i = h_i g_i, D diagonal d_i), the
// gradient (grad_x, b) and the cost, kept as the sums that the reduced 3x3 system needs:
//   schur_sum = sum_i cross_i cross_i^T / d_i = sum_i (h_i^2 / d_i) g_i g_i^T,
//   rhs_sum = sum_i cross_i b_i / d_i.
// A Levenberg-Marquardt damping of D by (1 + lambda) divides both sums by (1 + lambda), so the
// damped reduced system of every attempt costs O(1). (g, h normalised by sigma_y.) The per-point
// terms (h_i, d_i, b_i) are recomputed where needed rather than stored: the sweeps are bound by
// memory traffic, not arithmetic.
struct Linearization {
  SymmetricSum3 a, schur_sum;
  Eigen::Vector3d grad_x = Eigen::Vector3d::Zero();
  Eigen::Vector3d rhs_sum = Eigen::Vector3d::Zero();
  double cost = 0.0;
};

// One observation as the iterations read it (contiguous).
struct Point {
  double cos0 = 1.0, sin0 = 0.0;  // cos/sin of the observed (compensated) azimuth.
  double y = 0.0;                 // Observed (compensated) velocity.
  double sensor_x_m = 0.0, sensor_y_m = 0.0;
  double inv_sy = 1.0, inv_st = 1.0;  // 1 / sigma_y, 1 / sigma_theta.
};

// The terms of point p at the foot point theta + delta under x.
struct PointTerms {
  double c, s;       // cos/sin at the foot point.
  double f, h;       // Model value and azimuth derivative there.
  double g0, g1, g2; // -de/dx (normalised).
  double hi;         // -de/ddelta (normalised).
  double e;          // Normalised velocity residual.
  double d, b;       // Diagonal of D and J_delta^T r.
};

inline PointTerms TermsAt(const Point& p, const Eigen::Vector3d& x, double delta, double c,
                          double s) {
  PointTerms t;
  t.c = c;
  t.s = s;
  const double vsx = x[1] - x[0] * p.sensor_y_m;  // Sensor velocity in the vehicle frame.
  const double vsy = x[2] + x[0] * p.sensor_x_m;
  t.f = c * vsx + s * vsy;
  t.h = -s * vsx + c * vsy;
  t.g0 = (p.sensor_x_m * s - p.sensor_y_m * c) * p.inv_sy;
  t.g1 = c * p.inv_sy;
  t.g2 = s * p.inv_sy;
  t.hi = t.h * p.inv_sy;
  t.e = (p.y - t.f) * p.inv_sy;
  const double inv_st2 = p.inv_st * p.inv_st;
  t.d = t.hi * t.hi + inv_st2;
  t.b = -t.hi * t.e + delta * inv_st2;
  return t;
}

inline PointTerms TermsAt(const Point& p, const Eigen::Vector3d& x, double delta) {
  double c, s;
  Rotate(p.cos0, p.sin0, delta, &c, &s);
  return TermsAt(p, x, delta, c, s);
}

// What the next LM step of delta needs from its point (kept between the sweeps: recomputing
// it costs a sin/cos rotation and the model per point): delta's step is
//   -damp (b / d + (h / d) g . dx).
struct StepTerms {
  double b_over_d, h_over_d_g0, h_over_d_g1, h_over_d_g2;
};

// Adds a point's terms to `lin` and returns its StepTerms.
inline StepTerms Accumulate(const PointTerms& t, double delta, double inv_st,
                            Linearization* lin) {
  const double inv_d = 1.0 / t.d;
  const double hi_over_d = t.hi * inv_d;
  lin->a.Add(1.0, t.g0, t.g1, t.g2);
  lin->schur_sum.Add(t.hi * hi_over_d, t.g0, t.g1, t.g2);
  const double wr = hi_over_d * t.b;
  lin->rhs_sum += Eigen::Vector3d(wr * t.g0, wr * t.g1, wr * t.g2);
  lin->grad_x -= Eigen::Vector3d(t.e * t.g0, t.e * t.g1, t.e * t.g2);  // J_x^T r
  const double dn = delta * inv_st;
  lin->cost += t.e * t.e + dn * dn;
  return {t.b * inv_d, hi_over_d * t.g0, hi_over_d * t.g1, hi_over_d * t.g2};
}

// For fixed x, delta minimises the point's own 1D cost: safeguarded Newton steps (exact second
// derivative, so quadratic convergence). This makes the outer iteration a variable projection
// (the joint Gauss-Newton step alone converges only linearly when the azimuth noise is wide).
// Stops at the first Newton step below 1e-7 rad without taking it (the remaining error is that
// small) and adds the point at the returned delta to `lin` from the same evaluation, whose terms
// go to `final_terms`.
double RefineDeltaAndAccumulate(const Point& p, const Eigen::Vector3d& x, double d,
                                Linearization* lin, StepTerms* step_terms,
                                PointTerms* final_terms) {
  const double inv_sy2 = p.inv_sy * p.inv_sy;
  const double inv_st2 = p.inv_st * p.inv_st;
  const double vsx = x[1] - x[0] * p.sensor_y_m;  // Sensor velocity in the vehicle frame.
  const double vsy = x[2] + x[0] * p.sensor_x_m;
  for (int k = 0; k < 3; ++k) {
    // Only the model and its azimuth derivative per Newton step; all terms at the last one.
    double c, s;
    Rotate(p.cos0, p.sin0, d, &c, &s);
    const double f = c * vsx + s * vsy;
    const double h = -s * vsx + c * vsy;
    const double e = p.y - f;
    const double grad = -e * h * inv_sy2 + d * inv_st2;      // Half the derivative.
    const double hess = std::max(h * h * inv_sy2 + e * f * inv_sy2 + inv_st2, 0.1 * inv_st2);
    const double step = grad / hess;
    if (std::abs(step) < 1e-7) {
      *final_terms = TermsAt(p, x, d, c, s);
      *step_terms = Accumulate(*final_terms, d, p.inv_st, lin);
      return d;
    }
    d -= step;
  }
  *final_terms = TermsAt(p, x, d);
  *step_terms = Accumulate(*final_terms, d, p.inv_st, lin);
  return d;
}

// Bias compensation of one observation: moved by kappa/2 along the normal of the fitted curve at
// its foot point `t` (coordinates normalised by the sigmas), undoing the expected scatter to the
// convex side. `delta` and `shift` (the azimuth shift of the observation so far) are updated so
// that the foot point stays where it is. Returns |kappa| / 2, the move in units of the sigmas.
inline double CompensatePoint(const OdrObservation& o, const PointTerms& t, Point* p,
                              double* delta, double* shift) {
  const double st_over_sy = o.sigma_azimuth_rad * p->inv_sy;
  const double w1 = t.h * st_over_sy;                          // dw/du
  const double w2 = -t.f * o.sigma_azimuth_rad * st_over_sy;   // d2w/du2 (f'' = -f)
  const double inv_norm = 1.0 / std::sqrt(1.0 + w1 * w1);
  const double kappa = w2 * (inv_norm * inv_norm * inv_norm);
  const double new_shift = 0.5 * kappa * (-w1 * inv_norm) * o.sigma_azimuth_rad;
  p->y = o.velocity_mps + 0.5 * kappa * inv_norm * o.sigma_velocity_mps;
  // The new azimuth theta + new_shift, and delta relative to it: the same foot point.
  Rotate(t.c, t.s, -(*delta + *shift) + new_shift, &p->cos0, &p->sin0);
  *delta += *shift - new_shift;
  *shift = new_shift;
  return std::abs(0.5 * kappa);
}

// The per-point buffers of the Levenberg-Marquardt iterations.
struct FitBuffers {
  std::vector<double> new_delta;
  std::vector<StepTerms> terms, trial_terms;
};

// The first compensation pass fused into the sweeps of the fit before it: every trial sweep also
// moves each point from its new foot point (CompensatePoint, no shift so far) and linearises the
// moved point there, which is the start of the compensated refit. What the sweep of the accepted
// step computed is kept. This saves the separate compensation sweep and the refit's first sweep
// (the values are the same as those sweeps'). `valid`: a step was accepted.
struct FusedCompensation {
  const std::vector<OdrObservation>* observations = nullptr;
  bool valid = false;
  std::vector<Point> points, trial_points;
  std::vector<double> delta, trial_delta, shift, trial_shift;
  std::vector<StepTerms> terms, trial_terms;
  Linearization lin, trial_lin;
  double largest_shift = 0.0, trial_largest_shift = 0.0;

  void Resize(size_t n) {
    for (auto* v : {&points, &trial_points}) v->resize(n);
    for (auto* v : {&delta, &trial_delta, &shift, &trial_shift}) v->resize(n);
    for (auto* v : {&terms, &trial_terms}) v->resize(n);
    valid = false;
  }
  void BeginTrial() {
    trial_lin = Linearization();
    trial_largest_shift = 0.0;
  }
  // Point i at its new foot point `t` (under new_x, with azimuth correction d).
  void AddPoint(size_t i, const Point& p, const PointTerms& t, double d,
                const Eigen::Vector3d& new_x) {
    Point& q = trial_points[i];
    q = p;
    double shift_i = 0.0;
    trial_largest_shift =
        std::max(trial_largest_shift, CompensatePoint((*observations)[i], t, &q, &d, &shift_i));
    trial_delta[i] = d;
    trial_shift[i] = shift_i;
    trial_terms[i] = Accumulate(TermsAt(q, new_x, d), d, q.inv_st, &trial_lin);
  }
  void AcceptTrial() {
    points.swap(trial_points);
    delta.swap(trial_delta);
    shift.swap(trial_shift);
    terms.swap(trial_terms);
    lin = trial_lin;
    largest_shift = trial_largest_shift;
    valid = true;
  }
};

// Levenberg-Marquardt on (x, delta) with the arrowhead normal matrix reduced to 3x3. One pass
// over the points per attempt: the step of each delta_i (from its terms at the current point),
// its Newton refinement, and the cost and linearisation at the new point (kept when the step is
// accepted). On return `lin` is the linearisation at the solution; its undamped Schur
// complement is the information of x. `linearised`: `lin` and buffers->terms already hold the
// linearisation at (x, delta) (no first sweep). A step of x below the relative tolerance is taken
// without its sweep: it ends the fit anyway (the sweep would only confirm the cost decrease), so
// `lin` and delta stay those of the point before, O(tolerance) from the solution.
// `compensation` (optional): fused into the trial sweeps (FusedCompensation).
void Fit(const std::vector<Point>& points, const OdrOptions& options, int max_iterations,
         bool linearised, Eigen::Vector3d* x, std::vector<double>* delta, int* iterations,
         bool* converged, Linearization* lin, FitBuffers* buffers,
         FusedCompensation* compensation) {
  const size_t n = points.size();
  std::vector<double>& new_delta = buffers->new_delta;
  std::vector<StepTerms>& terms = buffers->terms;
  std::vector<StepTerms>& trial_terms = buffers->trial_terms;
  new_delta.resize(n);
  terms.resize(n);
  trial_terms.resize(n);
  if (compensation != nullptr) compensation->Resize(n);
  if (!linearised) {
    *lin = Linearization();
    for (size_t i = 0; i < n; ++i) {
      terms[i] =
          Accumulate(TermsAt(points[i], *x, (*delta)[i]), (*delta)[i], points[i].inv_st, lin);
    }
  }
  double lambda = 1e-6;
  *converged = false;
  int it = 0;
  for (; it < max_iterations; ++it) {
    // Try steps with increasing damping until the cost decreases.
    bool improved = false;
    const Eigen::Matrix3d a = lin->a.Full();
    const Eigen::Matrix3d schur_sum = lin->schur_sum.Full();
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double damp = 1.0 / (1.0 + lambda);
      Eigen::Matrix3d sm =
          a + lambda * Eigen::Matrix3d(a.diagonal().asDiagonal()) - schur_sum * damp;
      Eigen::Vector3d rhs = -lin->grad_x + lin->rhs_sum * damp;
      if (options.fix_vy) {  // Remove the third unknown from the reduced system.
        sm.row(2).setZero();
        sm.col(2).setZero();
        sm(2, 2) = 1.0;
        rhs[2] = 0.0;
      }
      const Eigen::Vector3d dx = sm.ldlt().solve(rhs);
      const Eigen::Vector3d new_x = *x + dx;
      const double step = dx.norm() / std::max(1e-12, x->norm());
      if (step < options.relative_tolerance && compensation == nullptr && dx.allFinite()) {
        *x = new_x;  // Converged; taken without its sweep (see above).
        improved = true;
        *converged = true;
        break;
      }
      Linearization trial;
      if (compensation != nullptr) compensation->BeginTrial();
      for (size_t i = 0; i < n; ++i) {
        const StepTerms& u = terms[i];
        const double delta_step = -damp * (u.b_over_d + u.h_over_d_g0 * dx[0] +
                                           u.h_over_d_g1 * dx[1] + u.h_over_d_g2 * dx[2]);
        PointTerms foot;
        new_delta[i] = RefineDeltaAndAccumulate(points[i], new_x, (*delta)[i] + delta_step,
                                                &trial, &trial_terms[i], &foot);
        if (compensation != nullptr) {
          compensation->AddPoint(i, points[i], foot, new_delta[i], new_x);
        }
      }
      const double new_cost = trial.cost;
      if (std::isfinite(new_cost) && new_cost <= lin->cost) {
        const double drop = (lin->cost - new_cost) / std::max(1e-300, lin->cost);
        *x = new_x;
        delta->swap(new_delta);
        terms.swap(trial_terms);
        *lin = trial;
        if (compensation != nullptr) compensation->AcceptTrial();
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
  *iterations += it + 1;
}

}  // namespace

struct OdrWorkspace::Buffers {
  std::vector<Point> points;
  std::vector<double> delta, shift;
  FitBuffers fit;
  FusedCompensation compensation;
};
OdrWorkspace::OdrWorkspace() : buffers_(std::make_unique<Buffers>()) {}
OdrWorkspace::~OdrWorkspace() = default;
OdrWorkspace::OdrWorkspace(const OdrWorkspace&) : buffers_(std::make_unique<Buffers>()) {}
OdrWorkspace& OdrWorkspace::operator=(const OdrWorkspace&) { return *this; }
OdrWorkspace::OdrWorkspace(OdrWorkspace&&) noexcept = default;
OdrWorkspace& OdrWorkspace::operator=(OdrWorkspace&&) noexcept = default;

namespace {

// cos and sin of observation i's azimuth: from `cos_sin` when given, else computed.
inline void ObservedCosSin(const std::vector<OdrObservation>& observations,
                           const std::vector<Eigen::Vector2d>* cos_sin, size_t i, double* c,
                           double* s) {
  if (cos_sin != nullptr) {
    *c = (*cos_sin)[i][0];
    *s = (*cos_sin)[i][1];
    return;
  }
  const double azimuth_rad = observations[i].azimuth_rad;  // A local: cos and sin fused.
  *c = std::cos(azimuth_rad);
  *s = std::sin(azimuth_rad);
}

OdrResult SolveOdrImpl(const std::vector<OdrObservation>& observations,
                       const std::vector<Eigen::Vector2d>* cos_sin, const Eigen::Vector3d& start,
                       const OdrOptions& options, OdrWorkspace* workspace) {
  OdrResult result;
  const size_t n = observations.size();
  if (n < 4) return result;
  OdrWorkspace local;
  OdrWorkspace::Buffers& buffers = (workspace != nullptr ? *workspace : local).buffers();
  std::vector<Point>& points = buffers.points;
  points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& o = observations[i];
    Point& p = points[i];
    ObservedCosSin(observations, cos_sin, i, &p.cos0, &p.sin0);
    p.y = o.velocity_mps;
    p.sensor_x_m = o.sensor_x_m;
    p.sensor_y_m = o.sensor_y_m;
    p.inv_sy = 1.0 / o.sigma_velocity_mps;
    p.inv_st = 1.0 / o.sigma_azimuth_rad;
  }
  Eigen::Vector3d x = start;
  if (options.fix_vy) x[2] = options.fixed_vy_mps;
  std::vector<double>& delta = buffers.delta;
  delta.assign(n, 0.0);
  bool converged = false;
  Linearization lin;
  const int passes = options.bias_compensation ? options.compensation_passes : 0;
  // With compensation, the first fit only places the foot points at which the observations are
  // moved: one step from the start (the effective-variance solution of the odometry is within
  // 1e-4 of the ODR), since the compensated fit converges from there; the first compensation
  // pass is computed in that step's sweep. Without, it is the fit.
  const int first_iterations = passes > 0 ? 1 : options.max_iterations;
  FusedCompensation* fused = passes > 0 ? &buffers.compensation : nullptr;
  if (fused != nullptr) fused->observations = &observations;
  Fit(points, options, first_iterations, false, &x, &delta, &result.iterations, &converged, &lin,
      &buffers.fit, fused);

  std::vector<double>& shift = buffers.shift;  // Azimuth shift of each observation so far.
  shift.assign(n, 0.0);
  for (int pass = 0; pass < passes; ++pass) {
    // Move each observation by kappa/2 along the normal of the fitted curve at its foot point.
    double largest_shift = 0.0;  // In units of the sigmas.
    const bool from_fused = pass == 0 && fused->valid;
    if (from_fused) {
      points.swap(fused->points);
      delta.swap(fused->delta);
      shift.swap(fused->shift);
      largest_shift = fused->largest_shift;
    } else {
      for (size_t i = 0; i < n; ++i) {
        const PointTerms t = TermsAt(points[i], x, delta[i]);  // At the foot point.
        largest_shift = std::max(
            largest_shift, CompensatePoint(observations[i], t, &points[i], &delta[i], &shift[i]));
      }
    }
    // Shifts below 1e-3 sigma change the estimate far below its own uncertainty: skip the refit
    // (the usual case for datasheet azimuth noise; it matters for wide azimuth noise). The first
    // fit is then the fit: it converges on the observations as measured.
    if (largest_shift < options.min_compensation_shift_sigmas) {
      if (pass == 0 && !converged) {
        for (size_t i = 0; i < n; ++i) {
          const auto& o = observations[i];
          Point& p = points[i];
          ObservedCosSin(observations, cos_sin, i, &p.cos0, &p.sin0);
          p.y = o.velocity_mps;
          delta[i] += shift[i];
        }
        Fit(points, options, options.max_iterations, false, &x, &delta, &result.iterations,
            &converged, &lin, &buffers.fit, nullptr);
      }
      break;
    }
    if (from_fused) {  // The refit starts from the linearisation of the fused sweep.
      lin = fused->lin;
      buffers.fit.terms.swap(fused->terms);
    }
    Fit(points, options, options.max_iterations, from_fused, &x, &delta, &result.iterations,
        &converged, &lin, &buffers.fit, nullptr);
  }

  // Schur complement of the undamped normal matrix at the solution.
  Eigen::Matrix3d schur = lin.a.Full() - lin.schur_sum.Full();
  if (options.fix_vy) {
    schur.row(2).setZero();
    schur.col(2).setZero();
  }
  result.converged = converged && x.allFinite();
  result.motion = x;
  result.cost = lin.cost;
  const int num_unknowns = options.fix_vy ? 2 : 3;
  result.residual_variance =
      result.cost / std::max<double>(1.0, static_cast<double>(n) - num_unknowns);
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
  result.azimuth_corrections_rad = delta;
  return result;
}

}  // namespace

OdrResult SolveOdr(const std::vector<OdrObservation>& observations, const Eigen::Vector3d& start,
                   const OdrOptions& options, OdrWorkspace* workspace) {
  return SolveOdrImpl(observations, nullptr, start, options, workspace);
}

OdrResult SolveOdr(const std::vector<OdrObservation>& observations,
                   const std::vector<Eigen::Vector2d>& cos_sin, const Eigen::Vector3d& start,
                   const OdrOptions& options, OdrWorkspace* workspace) {
  if (cos_sin.size() != observations.size()) return OdrResult();  // Not converged.
  return SolveOdrImpl(observations, &cos_sin, start, options, workspace);
}

}  // namespace rl::radar
