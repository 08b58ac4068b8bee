#pragma once

// Orthogonal distance regression (ODR) of the radar Doppler model with bias compensation
// (ODRc), Step 3a of the paper's Sec. III-B (Kellner et al. ICRA 2014; Kellner 2016, PhD).
//
// Every static detection i gives one equation of Eq. (odo_overall):
//   y_i = f(theta_i, x) = [x_j sin(theta_i) - y_j cos(theta_i), cos(theta_i), sin(theta_i)] . x
// with x = (omega_radps, vx_mps, vy_mps), theta_i the azimuth of the detection in the vehicle
// frame (beta_j + alpha_thetaS * theta^S) and y_i = -alpha_vD * v^D (the spec's Doppler is
// negative when a target approaches, so the projected sensor velocity is -v^D). One row of
// M_j S_j is exactly this coefficient vector.
//
// Both y_i and theta_i are measured with noise (sigma_y, sigma_theta). Ordinary least squares
// treats theta_i as exact, which biases the fit; ODR estimates the true azimuths as nuisance
// parameters theta_i + delta_i and minimises
//   sum_i ((y_i - f(theta_i + delta_i, x)) / sigma_y_i)^2 + (delta_i / sigma_theta_i)^2,
// the model of scipy.odr / ODRPACK (explicit model, errors in the input). The normal equations
// have an arrowhead structure (the delta_i are coupled only through x), so each iteration costs
// O(n) with a 3x3 Schur complement.
//
// Bias compensation ("c"): even ODR stays biased for a curved model, because a point scattered
// with isotropic (normalised) noise around a curve of curvature kappa lies on average kappa/2
// on the convex side of it. With compensation on, each observation is moved back by kappa_i/2
// along the normal at its foot point (in coordinates normalised by the sigmas) and the fit is
// repeated; the correction is of order sigma_theta^2 and mostly matters for wide azimuth noise.

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace rl::radar {

struct OdrObservation {
  double azimuth_rad = 0.0;        // theta_i in the vehicle frame (with its noise).
  double velocity_mps = 0.0;       // y_i = -alpha_vD * doppler (after time sync).
  double sensor_x_m = 0.0;         // Mounting position (x_j, y_j) in the vehicle frame.
  double sensor_y_m = 0.0;
  double sigma_azimuth_rad = 0.0087;
  double sigma_velocity_mps = 0.03;
};

struct OdrOptions {
  int max_iterations = 50;          // Gauss-Newton/Levenberg-Marquardt steps per fit.
  double relative_tolerance = 1e-10;  // Stop when the relative change of x or of the cost falls
                                      // below this; tight enough to match scipy.odr to 1e-6.
  bool bias_compensation = true;    // ODRc; false gives plain ODR (what scipy.odr computes).
  int compensation_passes = 1;      // Refits with curvature-corrected observations.
  double min_compensation_shift_sigmas = 1e-3;  // Skip the refit when no observation moves more.
  // Hold v_y at fixed_vy_mps (2 unknowns). Needed when the detections come from one radar only:
  // one sensor measures only its own 2D velocity, so (omega, vx, vy) is not observable and the
  // rear-axle no-slip condition (or the previous v_y) closes the system, as in Kellner 2013.
  bool fix_vy = false;
  double fixed_vy_mps = 0.0;
};

struct OdrResult {
  bool converged = false;
  int iterations = 0;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();        // (omega_radps, vx_mps, vy_mps).
  // Covariance of the motion, the ODRPACK way: inverse of the Schur complement of the normal
  // matrix (the nuisance azimuths marginalised), scaled by the residual variance.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covariance_unscaled = Eigen::Matrix3d::Zero();  // scipy.odr's cov_beta.
  double residual_variance = 0.0;    // cost / (n - 3), scipy.odr's res_var.
  double cost = 0.0;                 // Weighted sum of squares at the solution.
  std::vector<double> azimuth_corrections_rad;  // delta_i.
};

// The model's value f(theta, x) and its derivatives for one observation.
double DopplerModel(const OdrObservation& o, double azimuth_rad, const Eigen::Vector3d& x);
Eigen::Vector3d DopplerModelGradient(const OdrObservation& o, double azimuth_rad);  // df/dx
double DopplerModelAzimuthDerivative(const OdrObservation& o, double azimuth_rad,
                                     const Eigen::Vector3d& x);  // df/dtheta

// Ordinary least squares of the same equations (azimuths taken as exact), weighted by 1/sigma
// of the combined residual. Used as the ODR's start and by the naive baseline. Returns false
// when the system is rank deficient.
bool SolveLeastSquares(const std::vector<OdrObservation>& observations, Eigen::Vector3d* motion,
                       Eigen::Matrix3d* covariance);

// Reusable buffers of SolveOdr, so that a stream of fits does not allocate and free its
// per-observation arrays every time (scratch only: a copy starts empty).
class OdrWorkspace {
 public:
  OdrWorkspace();
  ~OdrWorkspace();
  OdrWorkspace(const OdrWorkspace&);
  OdrWorkspace& operator=(const OdrWorkspace&);
  OdrWorkspace(OdrWorkspace&&) noexcept;
  OdrWorkspace& operator=(OdrWorkspace&&) noexcept;
  struct Buffers;
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

// Solves the ODR (with compensation when enabled) from `start`. Needs at least 4 observations.
// `workspace` (optional) lends the buffers.
OdrResult SolveOdr(const std::vector<OdrObservation>& observations, const Eigen::Vector3d& start,
                   const OdrOptions& options, OdrWorkspace* workspace = nullptr);

// The same with cos and sin of each observation's azimuth_rad given by the caller (cos_sin[i] =
// (cos, sin) of observations[i].azimuth_rad, e.g. kept from building the equations), so that
// the fit computes no trigonometric function of the observations. Sizes must match (else the
// result is not converged).
OdrResult SolveOdr(const std::vector<OdrObservation>& observations,
                   const std::vector<Eigen::Vector2d>& cos_sin, const Eigen::Vector3d& start,
                   const OdrOptions& options, OdrWorkspace* workspace = nullptr);

}  // namespace rl::radar
