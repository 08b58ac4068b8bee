#include "localizer/radar/ego_motion.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <set>
#include <string>

#include <Eigen/Dense>

namespace rl::radar {

std::vector<RadarSensor> RadarSensorsFromDrive(const DriveInfo& drive) {
  std::vector<RadarSensor> sensors;
  for (const auto& s : drive.sensors) {
    if (s.type != SensorType::kRadar) continue;
    RadarSensor r;
    r.id = s.id;
    r.x_m = s.T_vehicle_sensor.x();
    r.y_m = s.T_vehicle_sensor.y();
    r.yaw_rad = s.T_vehicle_sensor.yaw();
    if (s.sigma_doppler_mps && *s.sigma_doppler_mps > 0.0) r.sigma_doppler_mps = *s.sigma_doppler_mps;
    if (s.sigma_azimuth_rad && *s.sigma_azimuth_rad > 0.0) r.sigma_azimuth_rad = *s.sigma_azimuth_rad;
    sensors.push_back(r);
  }
  return sensors;
}

const char* TerminationName(EgoMotion::Termination t) {
  switch (t) {
    case EgoMotion::Termination::kConverged: return "converged";
    case EgoMotion::Termination::kTooFewDetections: return "too_few_detections";
    case EgoMotion::Termination::kTooFewInliers: return "too_few_inliers";
    case EgoMotion::Termination::kNotConverged: return "not_converged";
    case EgoMotion::Termination::kPredicted: return "predicted";
  }
  return "unknown";
}

Status EgoMotionOptions::Validate() const {
  auto positive = [](double v, const char* name) -> Status {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return InvalidArgumentError(std::string("EgoMotionOptions.") + name + " must be > 0, is " +
                                  std::to_string(v));
    }
    return Status::Ok();
  };
  RL_RETURN_IF_ERROR(positive(max_longitudinal_accel_mps2, "max_longitudinal_accel_mps2"));
  RL_RETURN_IF_ERROR(positive(max_lateral_accel_mps2, "max_lateral_accel_mps2"));
  RL_RETURN_IF_ERROR(positive(max_yaw_accel_radps2, "max_yaw_accel_radps2"));
  RL_RETURN_IF_ERROR(positive(gate_margin_mps, "gate_margin_mps"));
  RL_RETURN_IF_ERROR(positive(gate_margin_radps, "gate_margin_radps"));
  RL_RETURN_IF_ERROR(positive(gate_sigmas, "gate_sigmas"));
  RL_RETURN_IF_ERROR(positive(msac_threshold_sigmas, "msac_threshold_sigmas"));
  if (!(refine_threshold_sigmas >= 0.0)) {
    return InvalidArgumentError("EgoMotionOptions.refine_threshold_sigmas must be >= 0");
  }
  if (!(max_noise_scale_change >= 1.0)) {
    return InvalidArgumentError("EgoMotionOptions.max_noise_scale_change must be >= 1");
  }
  if (msac.max_iterations < 1) return InvalidArgumentError("EgoMotionOptions.msac.max_iterations must be >= 1");
  if (!(msac.confidence > 0.0 && msac.confidence < 1.0)) {
    return InvalidArgumentError("EgoMotionOptions.msac.confidence must be in (0, 1)");
  }
  if (min_inliers < 4) return InvalidArgumentError("EgoMotionOptions.min_inliers must be >= 4");
  if (min_detections < min_inliers) {
    return InvalidArgumentError("EgoMotionOptions.min_detections must be >= min_inliers");
  }
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio < 1.0)) {
    return InvalidArgumentError("EgoMotionOptions.min_inlier_ratio must be in [0, 1)");
  }
  if (odr.max_iterations < 1) return InvalidArgumentError("EgoMotionOptions.odr.max_iterations must be >= 1");
  return Status::Ok();
}

Status NaiveEgoMotionOptions::Validate() const {
  if (!(threshold_mps > 0.0)) return InvalidArgumentError("NaiveEgoMotionOptions.threshold_mps must be > 0");
  if (ransac.max_iterations < 1) return InvalidArgumentError("NaiveEgoMotionOptions.ransac.max_iterations must be >= 1");
  if (min_inliers < 4) return InvalidArgumentError("NaiveEgoMotionOptions.min_inliers must be >= 4");
  return Status::Ok();
}

namespace {

// One equation of Eq. (odo_overall) with its origin.
struct Equation {
  OdrObservation obs;
  InlierRef ref;
  int sensor_slot = 0;  // Index of the sensor in the window (for counting radars).
  double c = 1.0, s = 0.0;  // cos and sin of obs.azimuth_rad (computed once).

  Eigen::Vector3d Gradient() const {  // One row of M_j S_j.
    return {obs.sensor_x_m * s - obs.sensor_y_m * c, c, s};
  }
  double Model(const Eigen::Vector3d& x) const {
    return c * (x[1] - x[0] * obs.sensor_y_m) + s * (x[2] + x[0] * obs.sensor_x_m);
  }
  double AzimuthDerivative(const Eigen::Vector3d& x) const {
    return -s * (x[1] - x[0] * obs.sensor_y_m) + c * (x[2] + x[0] * obs.sensor_x_m);
  }
  // Variance of the residual at x: sigma_y^2 + (df/dtheta sigma_theta)^2.
  double ResidualVariance(const Eigen::Vector3d& x) const {
    const double h = AzimuthDerivative(x);
    return obs.sigma_velocity_mps * obs.sigma_velocity_mps +
           h * h * obs.sigma_azimuth_rad * obs.sigma_azimuth_rad;
  }
};

// Step 1: the system of equations over all radars' detections (Eq. odo_overall, s_j_m_j), each
// radar with its mounting and scale factors, synchronised from T_j to T_odo:
//   v^D_j -> v^D_j - Delta v_j,  M_j -> M_j^{T_odo} (azimuths + Delta psi_j),
//   Delta v_j = M_j S_j x(T_j) - M_j^{T_odo} S_j x(T_odo),  Delta psi_j = psi(T_j) - psi(T_odo),
// with x(tau) and psi(tau) extrapolated from the last cycles (`prior`).
// The cos and sin of the azimuths beta_j + alpha_thetaS theta^S of the scans of the last window:
// at 20 Hz a scan of a 13-20 Hz radar is in one or two consecutive windows, so about half of
// Step 1's trigonometric calls are repeated. An entry is the scan's (sensor, time, detection
// storage and count) under the mounting yaw and azimuth scale it was computed with; an online
// calibration that changes them recomputes it.
class AzimuthTrigCache {
 public:
  // cos/sin pairs of scan `in`'s detections (non-finite azimuths: unspecified).
  const std::vector<Eigen::Vector2d>& Get(const ScanInput& in) {
    const RadarScan& scan = *in.scan;
    for (Entry& e : previous_) {
      if (e.Matches(in)) {
        current_.push_back(std::move(e));
        e.detections = nullptr;  // Taken: the husk left behind matches nothing.
        return current_.back().cos_sin;
      }
    }
    Entry e;
    e.sensor = scan.sensor;
    e.t_s = scan.t.seconds;
    e.detections = scan.detections.data();
    e.count = scan.detections.size();
    e.yaw_rad = in.sensor->yaw_rad;
    e.alpha_azimuth = in.sensor->alpha_azimuth;
    e.cos_sin.resize(e.count);
    for (size_t i = 0; i < e.count; ++i) {
      const double azimuth_rad = e.yaw_rad + e.alpha_azimuth * scan.detections[i].azimuth_rad;
      e.cos_sin[i] = Eigen::Vector2d(std::cos(azimuth_rad), std::sin(azimuth_rad));
    }
    current_.push_back(std::move(e));
    return current_.back().cos_sin;
  }
  // Call after each window: its scans are what the next window may reuse.
  void EndWindow() {
    previous_.swap(current_);
    current_.clear();
  }

 private:
  struct Entry {
    SensorId sensor;
    double t_s = 0.0;
    const RadarDetection* detections = nullptr;
    size_t count = 0;
    double yaw_rad = 0.0, alpha_azimuth = 1.0;
    std::vector<Eigen::Vector2d> cos_sin;
    bool Matches(const ScanInput& in) const {
      return detections != nullptr && detections == in.scan->detections.data() &&
             count == in.scan->detections.size() && sensor == in.scan->sensor &&
             t_s == in.scan->t.seconds && yaw_rad == in.sensor->yaw_rad &&
             alpha_azimuth == in.sensor->alpha_azimuth;
    }
  };
  std::vector<Entry> previous_, current_;
};

// `trig` (optional): the cache of the cos/sin of the scans' azimuths.
void BuildSystem(const std::vector<ScanInput>& window, Timestamp t_odo, const MotionPrior* prior,
                 bool time_sync, std::vector<Equation>* out, AzimuthTrigCache* trig = nullptr) {
  std::vector<Equation>& eqs = *out;
  eqs.clear();
  size_t total = 0;
  for (const auto& in : window) total += in.scan->detections.size();
  eqs.reserve(total);
  for (size_t s = 0; s < window.size(); ++s) {
    const RadarSensor& sensor = *window[s].sensor;
    const RadarScan& scan = *window[s].scan;
    const std::vector<Eigen::Vector2d>* cos_sin =
        trig != nullptr ? &trig->Get(window[s]) : nullptr;
    const bool sync = time_sync && prior != nullptr;
    double dpsi = 0.0, cos_dpsi = 1.0, sin_dpsi = 0.0;
    Eigen::Vector3d x_tj = Eigen::Vector3d::Zero(), x_todo = Eigen::Vector3d::Zero();
    if (sync) {
      dpsi = prior->HeadingChange(t_odo, scan.t);  // psi(T_j) - psi(T_odo)
      cos_dpsi = std::cos(dpsi);
      sin_dpsi = std::sin(dpsi);
      x_tj = prior->MotionAt(scan.t);
      x_todo = prior->MotionAt(t_odo);
    }
    for (size_t i = 0; i < scan.detections.size(); ++i) {
      const RadarDetection& d = scan.detections[i];
      if (!std::isfinite(d.azimuth_rad) || !std::isfinite(d.doppler_mps)) continue;
      Equation e;
      e.obs.sensor_x_m = sensor.x_m;
      e.obs.sensor_y_m = sensor.y_m;
      // theta_{j,i} = beta_j + alpha_thetaS theta^S_{j,i}; y = -alpha_vD v^D (spec's sign).
      e.obs.azimuth_rad = sensor.yaw_rad + sensor.alpha_azimuth * d.azimuth_rad;
      e.obs.velocity_mps = -sensor.alpha_doppler * d.doppler_mps;
      e.obs.sigma_azimuth_rad = std::abs(sensor.alpha_azimuth) * sensor.sigma_azimuth_rad;
      e.obs.sigma_velocity_mps = std::abs(sensor.alpha_doppler) * sensor.sigma_doppler_mps;
      if (cos_sin != nullptr) {
        e.c = (*cos_sin)[i][0];
        e.s = (*cos_sin)[i][1];
      } else {
        e.c = std::cos(e.obs.azimuth_rad);
        e.s = std::sin(e.obs.azimuth_rad);
      }
      if (sync) {
        // Delta v = M_j S_j x(T_j) - M_j^{T_odo} S_j x(T_odo); M^{T_odo}: azimuths + Delta psi.
        const double before = e.Model(x_tj);
        const double c = e.c * cos_dpsi - e.s * sin_dpsi;
        e.s = e.s * cos_dpsi + e.c * sin_dpsi;
        e.c = c;
        e.obs.azimuth_rad += dpsi;
        e.obs.velocity_mps -= before - e.Model(x_todo);
      }
      e.ref = {static_cast<int>(s), static_cast<int>(i)};
      e.sensor_slot = static_cast<int>(s);
      eqs.push_back(e);
    }
  }
  if (trig != nullptr) trig->EndWindow();
}

// Step 2, first stage: keep the detections whose velocity the vehicle could produce, given the
// prior and the largest changes of the vehicle model since the last accepted result.
void Gate(Timestamp t_odo, const MotionPrior& prior, const EgoMotionOptions& o,
          std::vector<Equation>* eqs) {
  const Eigen::Vector3d x = prior.MotionAt(t_odo);
  const double dt = std::max(0.0, prior.age_s + (t_odo - prior.t_ref));
  const Eigen::Vector3d bound(o.max_yaw_accel_radps2 * dt + o.gate_margin_radps,
                              o.max_longitudinal_accel_mps2 * dt + o.gate_margin_mps,
                              o.max_lateral_accel_mps2 * dt + o.gate_margin_mps);
  const auto outside = [&](const Equation& e) {
    const Eigen::Vector3d g = e.Gradient();
    const double gate = g.cwiseAbs().dot(bound) + o.gate_sigmas * std::sqrt(e.ResidualVariance(x));
    return !(std::abs(e.obs.velocity_mps - g.dot(x)) <= gate);
  };
  eqs->erase(std::remove_if(eqs->begin(), eqs->end(), outside), eqs->end());
}

// Step 2, second stage: MSAC on the plane z = a omega + c vx, with z = y - sin(theta) vy_prior.
// One equation as the 2D MSAC reads it, contiguous: z = a omega + c vx + r, and
// df/dtheta = p omega - s vx + q.
struct MsacRow {
  double a, c, s, z, p, q, var_y, var_theta;
};

// `rows_buffer`, `threshold_buffer`: reused storage.
std::vector<int> Msac2d(const std::vector<Equation>& eqs, double vy, double threshold_sigmas,
                        const EgoMotionOptions& o, Eigen::Vector2d* model_out,
                        std::vector<MsacRow>* rows_buffer, std::vector<double>* threshold_buffer) {
  const int n = static_cast<int>(eqs.size());
  using Row = MsacRow;
  std::vector<Row>& rows = *rows_buffer;
  rows.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& e = eqs[i];
    const auto& ob = e.obs;
    rows[i] = {ob.sensor_x_m * e.s - ob.sensor_y_m * e.c,
               e.c,
               e.s,
               ob.velocity_mps - e.s * vy,
               e.s * ob.sensor_y_m + e.c * ob.sensor_x_m,
               e.c * vy,
               ob.sigma_velocity_mps * ob.sigma_velocity_mps,
               ob.sigma_azimuth_rad * ob.sigma_azimuth_rad};
  }
  const double k2 = threshold_sigmas * threshold_sigmas;
  std::vector<double>& threshold_sq = *threshold_buffer;
  threshold_sq.assign(n, k2);
  auto fit = [&](const int* idx, int) -> std::optional<Eigen::Vector2d> {
    const Row& u = rows[idx[0]];
    const Row& v = rows[idx[1]];
    const double det = u.a * v.c - v.a * u.c;
    if (std::abs(det) < 1e-3) return std::nullopt;  // Same line of sight: degenerate.
    return Eigen::Vector2d((u.z * v.c - v.z * u.c) / det, (u.a * v.z - v.a * u.z) / det);
  };
  auto residual_sq = [&](const Eigen::Vector2d& m, int i) {
    const Row& u = rows[i];
    const double r = u.z - u.a * m[0] - u.c * m[1];
    const double h = u.p * m[0] - u.s * m[1] + u.q;
    return r * r / (u.var_y + h * h * u.var_theta);
  };
  auto result = RunMsac<Eigen::Vector2d>(n, 2, threshold_sq, o.msac, fit, residual_sq);
  if (!result.model) return {};
  *model_out = *result.model;
  return result.inliers;
}

// Without a previous result there is no v_y to subtract: MSAC on the full 3D plane
// (omega, vx, vy), 3-point samples. Returns the model as (omega, vx, vy).
std::vector<int> Msac3d(const std::vector<Equation>& eqs, double threshold_sigmas,
                        const EgoMotionOptions& o, Eigen::Vector3d* model_out) {
  const int n = static_cast<int>(eqs.size());
  std::vector<Eigen::Vector3d> g(n);
  for (int i = 0; i < n; ++i) g[i] = eqs[i].Gradient();
  const std::vector<double> threshold_sq(n, threshold_sigmas * threshold_sigmas);
  auto fit = [&](const int* idx, int) -> std::optional<Eigen::Vector3d> {
    Eigen::Matrix3d a;
    Eigen::Vector3d b;
    for (int k = 0; k < 3; ++k) {
      a.row(k) = g[idx[k]].transpose();
      b[k] = eqs[idx[k]].obs.velocity_mps;
    }
    if (std::abs(a.determinant()) < 1e-3) return std::nullopt;
    return Eigen::Vector3d(a.partialPivLu().solve(b));
  };
  auto residual_sq = [&](const Eigen::Vector3d& m, int i) {
    const double r = eqs[i].obs.velocity_mps - g[i].dot(m);
    return r * r / eqs[i].ResidualVariance(m);
  };
  MsacOptions msac = o.msac;
  msac.max_iterations *= 2;  // Larger samples need more draws for the same confidence.
  auto result = RunMsac<Eigen::Vector3d>(n, 3, threshold_sq, msac, fit, residual_sq);
  if (!result.model) return {};
  *model_out = *result.model;
  return result.inliers;
}

// Multiplies every equation's sigmas by its radar's noise scale (1.4826 median of the
// normalised residuals z of that radar), or by `window_scale` for radars with few detections.
void ScaleSigmasPerSensor(const std::vector<double>& z, double window_scale, int min_detections,
                          std::vector<Equation>* eqs) {
  int num_slots = 0;
  for (const auto& e : *eqs) num_slots = std::max(num_slots, e.sensor_slot + 1);
  std::vector<std::vector<double>> per_slot(num_slots);
  for (size_t i = 0; i < eqs->size(); ++i) per_slot[(*eqs)[i].sensor_slot].push_back(z[i]);
  std::vector<double> scale(num_slots, window_scale);
  for (int j = 0; j < num_slots; ++j) {
    auto& v = per_slot[j];
    if (static_cast<int>(v.size()) < min_detections) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    scale[j] = std::max(0.5, 1.4826 * v[v.size() / 2]);
  }
  for (auto& e : *eqs) {
    e.obs.sigma_velocity_mps *= scale[e.sensor_slot];
    e.obs.sigma_azimuth_rad *= scale[e.sensor_slot];
  }
}

int CountSensors(const std::vector<Equation>& eqs, const std::vector<int>& idx, int min_each) {
  // Slots are the window's scan indices (a handful): one counter each, on the stack for up to
  // kStackSlots scans.
  constexpr size_t kStackSlots = 32;
  int stack_counts[kStackSlots] = {};
  std::vector<int> heap_counts;
  int* counts = stack_counts;
  size_t num_slots = kStackSlots;
  for (int i : idx) {
    const size_t slot = static_cast<size_t>(eqs[i].sensor_slot);
    if (slot >= num_slots) {
      if (heap_counts.empty()) heap_counts.assign(stack_counts, stack_counts + kStackSlots);
      heap_counts.resize(2 * slot + 1, 0);
      counts = heap_counts.data();
      num_slots = heap_counts.size();
    }
    ++counts[slot];
  }
  int n = 0;
  for (size_t j = 0; j < num_slots; ++j) n += counts[j] >= min_each ? 1 : 0;
  return n;
}

std::vector<int> SelectInliers(const std::vector<Equation>& eqs, const Eigen::Vector3d& x,
                               double k) {
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(eqs.size()); ++i) {
    const double r = eqs[i].obs.velocity_mps - eqs[i].Model(x);
    if (r * r <= k * k * eqs[i].ResidualVariance(x)) idx.push_back(i);
  }
  return idx;
}

// The sums of the normal equations of the weighted least squares of Eq. (odo_overall)
// (azimuths as measured): the six distinct entries of the symmetric sum w g g^T, and sum w y g.
// T: double, or two lanes of doubles (Double2, below) summed at the end.
template <typename T>
struct NormalSums {
  T xx{}, xy{}, xz{}, yy{}, yz{}, zz{}, b0{}, b1{}, b2{};
  // The equation y = [x_j s - y_j c, c, s] . x with weight w (c, s: cos/sin of its azimuth).
  void Add(T c, T s, T sensor_x_m, T sensor_y_m, T y, T weight) {
    const T g0 = sensor_x_m * s - sensor_y_m * c;  // Equation::Gradient().
    const T w0 = weight * g0, w1 = weight * c, w2 = weight * s;
    xx += w0 * g0;
    xy += w0 * c;
    xz += w0 * s;
    yy += w1 * c;
    yz += w1 * s;
    zz += w2 * s;
    b0 += w0 * y;
    b1 += w1 * y;
    b2 += w2 * y;
  }
};

struct NormalEquations : NormalSums<double> {
  using NormalSums<double>::Add;
  void Add(const Equation& e, double weight) {
    Add(e.c, e.s, e.obs.sensor_x_m, e.obs.sensor_y_m, e.obs.velocity_mps, weight);
  }
  void operator+=(const NormalSums<double>& o) {
    xx += o.xx;
    xy += o.xy;
    xz += o.xz;
    yy += o.yy;
    yz += o.yz;
    zz += o.zz;
    b0 += o.b0;
    b1 += o.b1;
    b2 += o.b2;
  }
  Eigen::Vector3d B() const { return Eigen::Vector3d(b0, b1, b2); }
  Eigen::Matrix3d Matrix() const {
    Eigen::Matrix3d a;
    a << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return a;
  }
};

// Solves the normal equations; with fix_vy, v_y is held at fixed_vy (its column moved to the
// right-hand side).
bool SolveNormalEquations(const NormalEquations& ne, bool fix_vy, double fixed_vy,
                          Eigen::Vector3d* x) {
  const Eigen::Matrix3d a = ne.Matrix();
  if (fix_vy) {
    const Eigen::Matrix2d n2 = a.topLeftCorner<2, 2>();
    if (std::abs(n2.determinant()) < 1e-12) return false;
    const Eigen::Vector2d rhs = ne.B().head<2>() - fixed_vy * a.block<2, 1>(0, 2);
    x->head<2>() = n2.ldlt().solve(rhs);
    (*x)[2] = fixed_vy;
    return x->allFinite();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (lu.rank() < 3) return false;
  *x = lu.solve(ne.B());
  return x->allFinite();
}

// Weighted least squares with the effective variance of each equation at `x` (the azimuth
// noise mapped through df/dtheta): a close, cheap approximation of the ODR, used inside the
// robust loops; the ODR itself runs once on the final inliers. v_y held when one radar.
bool FitEffectiveVariance(const std::vector<Equation>& eqs, const std::vector<int>& idx,
                          double fixed_vy, Eigen::Vector3d* x) {
  const bool fix_vy = CountSensors(eqs, idx, 3) < 2;
  NormalEquations ne;
  for (int i : idx) ne.Add(eqs[i], 1.0 / eqs[i].ResidualVariance(*x));
  return SolveNormalEquations(ne, fix_vy, fixed_vy, x);
}

// The equations as the re-selection loop reads them: structure of arrays, built once per window
// after the noise scale is known, so that a pass handles two equations per instruction.
struct BandRows {
  std::vector<double> c, s, sensor_x_m, sensor_y_m, y, var_y, var_theta;  // var: sigma^2.
  std::vector<int> slot;
  std::vector<unsigned char> in;  // Scratch: the selection of a pass.
};

void BuildBandRows(const std::vector<Equation>& eqs, BandRows* rows) {
  const size_t n = eqs.size();
  for (auto* v : {&rows->c, &rows->s, &rows->sensor_x_m, &rows->sensor_y_m, &rows->y,
                  &rows->var_y, &rows->var_theta}) {
    v->resize(n);
  }
  rows->slot.resize(n);
  rows->in.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Equation& e = eqs[i];
    rows->c[i] = e.c;
    rows->s[i] = e.s;
    rows->sensor_x_m[i] = e.obs.sensor_x_m;
    rows->sensor_y_m[i] = e.obs.sensor_y_m;
    rows->y[i] = e.obs.velocity_mps;
    rows->var_y[i] = e.obs.sigma_velocity_mps * e.obs.sigma_velocity_mps;
    rows->var_theta[i] = e.obs.sigma_azimuth_rad * e.obs.sigma_azimuth_rad;
    rows->slot[i] = e.sensor_slot;
  }
}

// Two doubles per operation (the GCC/Clang vector extension: SSE2 on x86-64, NEON on AArch64,
// plain scalar code where there is none).
typedef double Double2 __attribute__((vector_size(16)));
inline Double2 Load2(const std::vector<double>& v, size_t i) {
  Double2 out;
  std::memcpy(&out, v.data() + i, sizeof(out));
  return out;
}

// The residual y - f and its variance sigma_y^2 + (df/dtheta)^2 sigma_theta^2 of equation i at x
// (Equation::Model, ResidualVariance), and of equations i, i + 1.
inline void ResidualAndVariance(const BandRows& rows, size_t i, const Eigen::Vector3d& x,
                                double* r, double* variance) {
  const double vsx = x[1] - x[0] * rows.sensor_y_m[i];  // Sensor velocity in the vehicle frame.
  const double vsy = x[2] + x[0] * rows.sensor_x_m[i];
  *r = rows.y[i] - (rows.c[i] * vsx + rows.s[i] * vsy);
  const double h = -rows.s[i] * vsx + rows.c[i] * vsy;  // df/dtheta.
  *variance = rows.var_y[i] + h * h * rows.var_theta[i];
}
inline void ResidualAndVariance2(const BandRows& rows, size_t i, Double2 x0, Double2 x1,
                                 Double2 x2, Double2* r, Double2* variance) {
  const Double2 c = Load2(rows.c, i), s = Load2(rows.s, i);
  const Double2 vsx = x1 - x0 * Load2(rows.sensor_y_m, i);
  const Double2 vsy = x2 + x0 * Load2(rows.sensor_x_m, i);
  *r = Load2(rows.y, i) - (c * vsx + s * vsy);
  const Double2 h = -s * vsx + c * vsy;
  *variance = Load2(rows.var_y, i) + h * h * Load2(rows.var_theta, i);
}

// (r_i / sigma_i)^2 of every equation at x.
void NormalisedResidualsSquared(const BandRows& rows, const Eigen::Vector3d& x,
                                std::vector<double>* z2) {
  const size_t n = rows.y.size();
  z2->resize(n);
  const Double2 x0 = {x[0], x[0]}, x1 = {x[1], x[1]}, x2 = {x[2], x[2]};
  size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    Double2 r, variance;
    ResidualAndVariance2(rows, i, x0, x1, x2, &r, &variance);
    const Double2 q = r * r / variance;
    std::memcpy(z2->data() + i, &q, sizeof(q));
  }
  for (; i < n; ++i) {
    double r, variance;
    ResidualAndVariance(rows, i, x, &r, &variance);
    (*z2)[i] = r * r / variance;
  }
}

// The two lanes (even and odd equations) of NormalSums<Double2> added.
NormalEquations SumLanes(const NormalSums<Double2>& l) {
  NormalEquations ne;
  ne.xx = l.xx[0] + l.xx[1];
  ne.xy = l.xy[0] + l.xy[1];
  ne.xz = l.xz[0] + l.xz[1];
  ne.yy = l.yy[0] + l.yy[1];
  ne.yz = l.yz[0] + l.yz[1];
  ne.zz = l.zz[0] + l.zz[1];
  ne.b0 = l.b0[0] + l.b0[1];
  ne.b1 = l.b1[0] + l.b1[1];
  ne.b2 = l.b2[0] + l.b2[1];
  return ne;
}

// SelectInliers and the effective-variance normal equations over the selected equations, both
// at x, in one pass (one step of the re-selection loop). `fix_vy`: fewer than two radars with
// at least 3 inliers. Branch-free, two equations at a time: an equation outside the band adds
// with weight 0 (exactly nothing). `per_slot`: reused storage.
void SelectInliersAndNormalEquations(BandRows* rows, const Eigen::Vector3d& x, double k,
                                     std::vector<int>* idx, NormalEquations* ne, bool* fix_vy,
                                     std::vector<int>* per_slot) {
  const size_t n = rows->y.size();
  const double k2 = k * k;
  NormalSums<Double2> sums;
  const Double2 x0 = {x[0], x[0]}, x1 = {x[1], x[1]}, x2 = {x[2], x[2]};
  const Double2 k2v = {k2, k2}, zero = {0.0, 0.0}, one = {1.0, 1.0};
  size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    Double2 r, variance;
    ResidualAndVariance2(*rows, i, x0, x1, x2, &r, &variance);
    const auto in = r * r <= k2v * variance;  // Lanes: -1 (inside) or 0.
    sums.Add(Load2(rows->c, i), Load2(rows->s, i), Load2(rows->sensor_x_m, i),
             Load2(rows->sensor_y_m, i), Load2(rows->y, i), in ? one / variance : zero);
    rows->in[i] = in[0] != 0;
    rows->in[i + 1] = in[1] != 0;
  }
  NormalEquations tail;
  for (; i < n; ++i) {
    double r, variance;
    ResidualAndVariance(*rows, i, x, &r, &variance);
    const bool in = r * r <= k2 * variance;
    if (in) {
      tail.Add(rows->c[i], rows->s[i], rows->sensor_x_m[i], rows->sensor_y_m[i], rows->y[i],
               1.0 / variance);
    }
    rows->in[i] = in;
  }
  *ne = SumLanes(sums);
  *ne += tail;
  idx->resize(n);
  int* out = idx->data();
  int count = 0;
  per_slot->clear();
  for (size_t j = 0; j < n; ++j) {
    const int in = rows->in[j];
    out[count] = static_cast<int>(j);
    count += in;
    const size_t slot = static_cast<size_t>(rows->slot[j]);
    if (slot >= per_slot->size()) per_slot->resize(slot + 1, 0);
    (*per_slot)[slot] += in;
  }
  idx->resize(count);
  int sensors = 0;
  for (int c : *per_slot) sensors += c >= 3 ? 1 : 0;
  *fix_vy = sensors < 2;
}

OdrResult FitOdr(const std::vector<Equation>& eqs, const std::vector<int>& idx,
                 const Eigen::Vector3d& start, double fixed_vy, const EgoMotionOptions& o,
                 std::vector<OdrObservation>* obs_buffer,
                 std::vector<Eigen::Vector2d>* cos_sin_buffer, OdrWorkspace* workspace) {
  std::vector<OdrObservation>& obs = *obs_buffer;
  std::vector<Eigen::Vector2d>& cos_sin = *cos_sin_buffer;  // Kept from Step 1.
  obs.clear();
  obs.reserve(idx.size());
  cos_sin.clear();
  cos_sin.reserve(idx.size());
  for (int i : idx) {
    obs.push_back(eqs[i].obs);
    cos_sin.emplace_back(eqs[i].c, eqs[i].s);
  }
  OdrOptions odr = o.odr;
  // One radar measures its own 2D velocity only: close the system with v_y of the prior.
  if (CountSensors(eqs, idx, 3) < 2) {
    odr.fix_vy = true;
    odr.fixed_vy_mps = fixed_vy;
  }
  return SolveOdr(obs, cos_sin, start, odr, workspace);
}

}  // namespace

struct EgoMotionWorkspace::Buffers {
  std::vector<Equation> eqs;
  std::vector<MsacRow> msac_rows;
  std::vector<double> msac_threshold_sq, normalised_residuals;
  std::vector<OdrObservation> odr_observations;
  std::vector<Eigen::Vector2d> odr_cos_sin;
  BandRows band_rows;
  std::vector<int> per_slot;
  AzimuthTrigCache azimuth_trig;
  OdrWorkspace odr;
};
EgoMotionWorkspace::EgoMotionWorkspace() : buffers_(std::make_unique<Buffers>()) {}
EgoMotionWorkspace::~EgoMotionWorkspace() = default;
EgoMotionWorkspace::EgoMotionWorkspace(const EgoMotionWorkspace&)
    : buffers_(std::make_unique<Buffers>()) {}
EgoMotionWorkspace& EgoMotionWorkspace::operator=(const EgoMotionWorkspace&) { return *this; }
EgoMotionWorkspace::EgoMotionWorkspace(EgoMotionWorkspace&&) noexcept = default;
EgoMotionWorkspace& EgoMotionWorkspace::operator=(EgoMotionWorkspace&&) noexcept = default;

namespace {
EgoMotion EstimateWithPrior(const std::vector<ScanInput>& window, Timestamp t_odo,
                            const MotionPrior* prior, const EgoMotionOptions& options,
                            std::vector<InlierRef>* inliers,
                            EgoMotionWorkspace::Buffers* ws,
                            const Eigen::Vector3d* hypothesis = nullptr);
}  // namespace

EgoMotion EstimateEgoMotionAround(const std::vector<ScanInput>& window, Timestamp t_odo,
                                  const MotionPrior& prior, const Eigen::Vector3d& hypothesis,
                                  const EgoMotionOptions& options,
                                  std::vector<InlierRef>* inliers,
                                  EgoMotionWorkspace* workspace) {
  EgoMotionWorkspace local;
  EgoMotionWorkspace::Buffers& ws = (workspace != nullptr ? *workspace : local).buffers();
  return EstimateWithPrior(window, t_odo, &prior, options, inliers, &ws, &hypothesis);
}

EgoMotion EstimateEgoMotion(const std::vector<ScanInput>& window, Timestamp t_odo,
                            const MotionPrior* prior, const EgoMotionOptions& options,
                            std::vector<InlierRef>* inliers, EgoMotionWorkspace* workspace) {
  EgoMotionWorkspace local;
  EgoMotionWorkspace::Buffers& ws = (workspace != nullptr ? *workspace : local).buffers();
  EgoMotion result = EstimateWithPrior(window, t_odo, prior, options, inliers, &ws);
  if (!result.ok() && prior != nullptr) {
    // The prior may be what failed (a wrong v_y or gate after a bad extrapolation): the window
    // alone, with the 3D plane and no gate, before giving up.
    EgoMotion alone = EstimateWithPrior(window, t_odo, nullptr, options, inliers, &ws);
    if (alone.ok()) return alone;
  }
  return result;
}

namespace {
EgoMotion EstimateWithPrior(const std::vector<ScanInput>& window, Timestamp t_odo,
                            const MotionPrior* prior, const EgoMotionOptions& options,
                            std::vector<InlierRef>* inliers, EgoMotionWorkspace::Buffers* ws,
                            const Eigen::Vector3d* hypothesis) {
  EgoMotion result;
  result.t = t_odo;
  // Step 1.
  std::vector<Equation>& eqs = ws->eqs;
  BuildSystem(window, t_odo, prior, options.time_sync, &eqs, &ws->azimuth_trig);
  result.num_detections = static_cast<int>(eqs.size());
  // Step 2, first stage.
  if (prior != nullptr && options.gating) Gate(t_odo, *prior, options, &eqs);
  result.num_gated = static_cast<int>(eqs.size());
  if (result.num_gated < options.min_detections) {
    result.termination = EgoMotion::Termination::kTooFewDetections;
    return result;
  }
  BandRows& rows = ws->band_rows;  // The equations as arrays (rebuilt when sigmas change).
  BuildBandRows(eqs, &rows);
  NormalEquations first_ne;  // Of the band around the consensus, when formed with it.
  bool first_fix_vy = false, have_first_ne = false;
  // Step 2, second stage.
  double vy_prior = prior != nullptr ? prior->MotionAt(t_odo)[2] : 0.0;
  Eigen::Vector2d plane = Eigen::Vector2d::Zero();
  double k = options.msac_threshold_sigmas;
  std::vector<int> idx;
  // Without a prior (first cycle, after a failure) the 3D plane; else the paper's 2D plane.
  auto consensus = [&](double threshold_sigmas) {
    if (hypothesis != nullptr) {  // Step 4a's re-selection: the band around the prediction.
      plane = hypothesis->head<2>();
      vy_prior = (*hypothesis)[2];
      return SelectInliers(eqs, *hypothesis, threshold_sigmas);
    }
    if (prior != nullptr) {
      return Msac2d(eqs, vy_prior, threshold_sigmas, options, &plane, &ws->msac_rows,
                    &ws->msac_threshold_sq);
    }
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    std::vector<int> in = Msac3d(eqs, threshold_sigmas, options, &m);
    if (in.empty()) {  // One radar: the 3D plane is degenerate; no-slip vy = 0 (Kellner 2013).
      vy_prior = 0.0;
      return Msac2d(eqs, vy_prior, threshold_sigmas, options, &plane, &ws->msac_rows,
                    &ws->msac_threshold_sq);
    }
    plane = m.head<2>();
    vy_prior = m[2];
    return in;
  };
  if (hypothesis != nullptr && options.estimate_noise_scale && prior != nullptr &&
      prior->noise_scale > 0.0) {
    result.noise_scale = prior->noise_scale;
    k *= result.noise_scale;
    idx = consensus(k);
  } else if (options.estimate_noise_scale) {
    // A wide consensus first, then the scatter of the window around it.
    idx = consensus(options.consensus_threshold_sigmas);
    if (static_cast<int>(idx.size()) >= options.min_inliers) {
      Eigen::Vector3d x(plane[0], plane[1], vy_prior);
      if (FitEffectiveVariance(eqs, idx, vy_prior, &x)) plane = x.head<2>();
      if (prior == nullptr) vy_prior = x[2];
      // |r_i| / sigma_i, squared (the median of the squares is the square of the median).
      std::vector<double>& z2 = ws->normalised_residuals;
      NormalisedResidualsSquared(rows, x, &z2);
      std::vector<double> z;
      if (options.per_sensor_noise_scale) {  // Needed per radar below.
        z.resize(z2.size());
        for (size_t i = 0; i < z2.size(); ++i) z[i] = std::sqrt(z2[i]);
      }
      // Median over all detections of the window: robust while the static world is the
      // majority.
      std::nth_element(z2.begin(), z2.begin() + z2.size() / 2, z2.end());
      result.noise_scale = std::max(0.5, 1.4826 * std::sqrt(z2[z2.size() / 2]));
      if (prior != nullptr && prior->noise_scale > 0.0) {
        const double limited =
            std::clamp(result.noise_scale, prior->noise_scale / options.max_noise_scale_change,
                       prior->noise_scale * options.max_noise_scale_change);
        result.noise_scale_limited = limited != result.noise_scale;
        result.noise_scale = limited;
      }
      if (options.per_sensor_noise_scale) {
        ScaleSigmasPerSensor(z, result.noise_scale, options.min_detections_for_sensor_scale, &eqs);
        BuildBandRows(eqs, &rows);
      } else {
        k *= result.noise_scale;
      }
    }
    // The band around the consensus and the normal equations of the re-selection's first fit
    // (both at the same point) in one pass.
    SelectInliersAndNormalEquations(&rows, Eigen::Vector3d(plane[0], plane[1], vy_prior), k, &idx,
                                    &first_ne, &first_fix_vy, &ws->per_slot);
    have_first_ne = true;
  } else {
    idx = consensus(k);
  }
  const auto enough = [&](const std::vector<int>& v) {
    return static_cast<int>(v.size()) >= options.min_inliers &&
           static_cast<double>(v.size()) >= options.min_inlier_ratio * result.num_gated;
  };
  if (!enough(idx)) {
    result.termination = EgoMotion::Termination::kTooFewInliers;
    result.num_inliers = static_cast<int>(idx.size());
    return result;
  }
  // Re-select the inliers around the current solution until the set is stable: a narrow band
  // around the (noisy) MSAC hypothesis would otherwise anchor the fit to that hypothesis; each
  // pass moves the band towards the solution that is centred in its own inliers. The band is
  // refine_threshold_sigmas wide (2 sigma: 95 % of the static detections), not the consensus
  // band: re-centred on its own solution, a 70 % band is a skipped mean of 22 % efficiency.
  // Each pass fits the current inliers with the effective variances at the current solution
  // and selects the band around the new one; the selection of a pass and the normal equations
  // of the next are formed in one sweep over the equations.
  // When the band's edge points make the selection alternate between two sets (this pass selects
  // the set before the current one), the remaining passes would only flip between them: the set
  // and the start that the last pass would leave are taken by the parity of the passes left.
  Eigen::Vector3d start(plane[0], plane[1], vy_prior);
  // The re-selection's band (the consensus band scaled like k).
  const double k_refine =
      options.refine_threshold_sigmas > 0.0 ? k * options.refine_threshold_sigmas /
                                                  options.msac_threshold_sigmas
                                            : k;
  const bool refine = options.refine_inliers && options.max_refine_passes > 0;
  if (refine) {
    Eigen::Vector3d x = start;
    std::vector<int> refined, previous;  // previous: the inliers before idx.
    NormalEquations ne;
    bool fix_vy = false;
    bool solved = have_first_ne ? SolveNormalEquations(first_ne, first_fix_vy, vy_prior, &x)
                                : FitEffectiveVariance(eqs, idx, vy_prior, &x);
    for (int pass = 0; solved; ++pass) {
      const Eigen::Vector3d previous_start = start;  // Fitted to `previous` (from pass 1 on).
      start = x;
      SelectInliersAndNormalEquations(&rows, x, k_refine, &refined, &ne, &fix_vy,
                                      &ws->per_slot);
      if (!enough(refined) || refined == idx) break;
      if (pass > 0 && refined == previous) {
        if ((options.max_refine_passes - 1 - pass) % 2 == 0) {
          idx.swap(refined);  // The last pass would select `previous` at the current start.
        } else {
          start = previous_start;  // It would select idx at a start fitted to `previous`.
        }
        break;
      }
      previous.swap(idx);
      idx.swap(refined);
      if (pass + 1 >= options.max_refine_passes) break;
      solved = SolveNormalEquations(ne, fix_vy, vy_prior, &x);
    }
  }
  // Step 3a: ODRc on the final inliers.
  OdrResult odr = FitOdr(eqs, idx, start, vy_prior, options, &ws->odr_observations,
                         &ws->odr_cos_sin, &ws->odr);
  result.num_inliers = static_cast<int>(idx.size());
  result.num_sensors = CountSensors(eqs, idx, 1);
  if (!odr.converged) {
    result.termination = EgoMotion::Termination::kNotConverged;
    return result;
  }
  result.motion = odr.motion;
  // The ODR's covariance treats the inliers as a Gaussian sample; they are a band of +-k sigma,
  // whose estimate is a skipped mean with the (Gaussian) variance factor P^2 / (P - 2 k phi(k))^2
  // over the naive one (P = erf(k / sqrt 2), the kept share; Huber 1981, Sec. 4.2); k is the
  // re-selection's band.
  const double kn = refine && options.refine_threshold_sigmas > 0.0
                        ? options.refine_threshold_sigmas
                        : options.msac_threshold_sigmas;  // In units of the measured scatter.
  const double p_kept = std::erf(kn / std::sqrt(2.0));
  const double psi_slope = p_kept - 2.0 * kn * std::exp(-0.5 * kn * kn) / std::sqrt(2.0 * M_PI);
  const double factor = psi_slope > 1e-3 ? (p_kept * p_kept) / (psi_slope * psi_slope) : 1e3;
  result.covariance = odr.covariance * factor;
  result.termination = EgoMotion::Termination::kConverged;
  if (inliers != nullptr) {
    inliers->clear();
    for (int i : idx) inliers->push_back(eqs[i].ref);
  }
  return result;
}
}  // namespace

EgoMotion EstimateEgoMotionNaive(const std::vector<ScanInput>& window, Timestamp t_odo,
                                 const NaiveEgoMotionOptions& options,
                                 std::vector<InlierRef>* inliers) {
  EgoMotion result;
  result.t = t_odo;
  std::vector<Equation> eqs;
  BuildSystem(window, t_odo, nullptr, false, &eqs);
  const int n = static_cast<int>(eqs.size());
  result.num_detections = result.num_gated = n;
  if (n < options.min_inliers) return result;
  std::vector<Eigen::Vector3d> g(n);
  for (int i = 0; i < n; ++i) g[i] = eqs[i].Gradient();
  const double t2 = options.threshold_mps * options.threshold_mps;
  // RANSAC: with all weights equal, the truncated cost of MSAC ranks like the inlier count;
  // a 0/1 residual makes RunMsac exactly RANSAC.
  const std::vector<double> threshold_sq(n, 0.5);
  auto fit = [&](const int* idx, int) -> std::optional<Eigen::Vector3d> {
    Eigen::Matrix3d a;
    Eigen::Vector3d b;
    for (int k = 0; k < 3; ++k) {
      a.row(k) = g[idx[k]].transpose();
      b[k] = eqs[idx[k]].obs.velocity_mps;
    }
    Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
    if (lu.rank() < 3 || std::abs(lu.determinant()) < 1e-4) return std::nullopt;
    return Eigen::Vector3d(lu.solve(b));
  };
  auto residual_sq = [&](const Eigen::Vector3d& m, int i) {
    const double r = eqs[i].obs.velocity_mps - g[i].dot(m);
    return r * r <= t2 ? 0.0 : 1.0;
  };
  auto ransac = RunMsac<Eigen::Vector3d>(n, 3, threshold_sq, options.ransac, fit, residual_sq);
  if (!ransac.model || static_cast<int>(ransac.inliers.size()) < options.min_inliers) {
    result.termination = EgoMotion::Termination::kTooFewInliers;
    result.num_inliers = static_cast<int>(ransac.inliers.size());
    return result;
  }
  std::vector<OdrObservation> obs;
  for (int i : ransac.inliers) obs.push_back(eqs[i].obs);
  Eigen::Vector3d x;
  Eigen::Matrix3d cov;
  result.num_inliers = static_cast<int>(obs.size());
  result.num_sensors = CountSensors(eqs, ransac.inliers, 1);
  if (!SolveLeastSquares(obs, &x, &cov)) {
    result.termination = EgoMotion::Termination::kNotConverged;
    return result;
  }
  result.motion = x;
  result.covariance = cov;
  result.termination = EgoMotion::Termination::kConverged;
  if (inliers != nullptr) {
    inliers->clear();
    for (int i : ransac.inliers) inliers->push_back(eqs[i].ref);
  }
  return result;
}

}  // namespace rl::radar
