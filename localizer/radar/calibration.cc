#include "localizer/radar/calibration.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <memory>

#include <ceres/ceres.h>

#include "common/statistics.h"

namespace rl::radar {

Status CalibrationOptions::Validate() const {
  if (!(min_yaw_rate_for_position_radps >= 0.0)) {
    return InvalidArgumentError("CalibrationOptions.min_yaw_rate_for_position_radps must be >= 0");
  }
  if (!(min_azimuth_spread_rad >= 0.0)) {
    return InvalidArgumentError("CalibrationOptions.min_azimuth_spread_rad must be >= 0");
  }
  if (min_detections_per_scan < 3) {
    return InvalidArgumentError("CalibrationOptions.min_detections_per_scan must be >= 3");
  }
  if (max_detections_per_sensor < 10) {
    return InvalidArgumentError("CalibrationOptions.max_detections_per_sensor must be >= 10");
  }
  if (!(prior_yaw_rad > 0.0 && prior_position_m > 0.0 && prior_alpha > 0.0)) {
    return InvalidArgumentError("CalibrationOptions.prior_* must be > 0");
  }
  if (!(huber_sigmas > 0.0)) return InvalidArgumentError("CalibrationOptions.huber_sigmas must be > 0");
  if (online_window < 1) return InvalidArgumentError("CalibrationOptions.online_window must be >= 1");
  if (max_iterations < 1) return InvalidArgumentError("CalibrationOptions.max_iterations must be >= 1");
  if (!(max_time_offset_s >= 0.0) || !(time_offset_step_s > 0.0) || time_offset_rounds < 1) {
    return InvalidArgumentError(
        "CalibrationOptions: max_time_offset_s must be >= 0, time_offset_step_s > 0, "
        "time_offset_rounds >= 1");
  }
  return Status::Ok();
}

std::vector<RadarSensor> Calibration::Apply(const std::vector<RadarSensor>& initial) const {
  std::vector<RadarSensor> out = initial;
  for (auto& s : out) {
    for (const auto& c : sensors) {
      if (c.sensor.id == s.id) {
        s.x_m = c.sensor.x_m;
        s.y_m = c.sensor.y_m;
        s.yaw_rad = c.sensor.yaw_rad;
        s.alpha_doppler = c.sensor.alpha_doppler;
        s.alpha_azimuth = c.sensor.alpha_azimuth;
        s.time_offset_s = c.sensor.time_offset_s;
      }
    }
  }
  return out;
}

namespace {

// Parameter block layout: [beta, x, y, alpha_vD, alpha_thetaS].
enum { kYaw = 0, kX, kY, kAlphaD, kAlphaA, kNumParams };
constexpr double kMinAlpha = 0.8, kMaxAlpha = 1.2;

// Residual of one detection (normalised by its sigma) for the sensor parameters.
struct DopplerCalibrationCost {
  double azimuth_s, doppler, omega, vx, vy, inv_sigma;
  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    const T theta = p[kYaw] + p[kAlphaA] * azimuth_s;
    const T vsx = vx - omega * p[kY];
    const T vsy = vy + omega * p[kX];
    residual[0] = (-p[kAlphaD] * doppler - (cos(theta) * vsx + sin(theta) * vsy)) * inv_sigma;
    return true;
  }
};

// Prior of the parameters towards the initial values (1-sigma per parameter).
struct PriorCost {
  double initial[kNumParams];
  double inv_sigma[kNumParams];
  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    for (int k = 0; k < kNumParams; ++k) residual[k] = (p[k] - initial[k]) * inv_sigma[k];
    return true;
  }
};

double Sigma(const RadarSensor& s, const Eigen::Vector3d& motion, double azimuth_s) {
  // sigma of the residual: Doppler noise plus the azimuth noise times the tangential velocity.
  const double theta = s.yaw_rad + s.alpha_azimuth * azimuth_s;
  const double vsx = motion[1] - motion[0] * s.y_m, vsy = motion[2] + motion[0] * s.x_m;
  const double h = -std::sin(theta) * vsx + std::cos(theta) * vsy;
  return std::sqrt(s.sigma_doppler_mps * s.sigma_doppler_mps +
                   h * h * s.sigma_azimuth_rad * s.sigma_azimuth_rad);
}

std::array<double, kNumParams> ToParams(const RadarSensor& s) {
  return {s.yaw_rad, s.x_m, s.y_m, s.alpha_doppler, s.alpha_azimuth};
}

void FromParams(const double* p, RadarSensor* s) {
  s->yaw_rad = p[kYaw];
  s->x_m = p[kX];
  s->y_m = p[kY];
  s->alpha_doppler = p[kAlphaD];
  s->alpha_azimuth = p[kAlphaA];
}

double AzimuthSpread(const std::vector<const Eigen::Vector2d*>& d) {
  if (d.size() < 2) return 0.0;
  double m = 0.0;
  for (auto* p : d) m += (*p)[0];
  m /= d.size();
  double v = 0.0;
  for (auto* p : d) v += ((*p)[0] - m) * ((*p)[0] - m);
  return std::sqrt(v / (d.size() - 1));
}

PriorCost MakePrior(const RadarSensor& s, const CalibrationOptions& o) {
  PriorCost prior;
  const auto p = ToParams(s);
  for (int k = 0; k < kNumParams; ++k) prior.initial[k] = p[k];
  prior.inv_sigma[kYaw] = 1.0 / o.prior_yaw_rad;
  prior.inv_sigma[kX] = prior.inv_sigma[kY] = 1.0 / o.prior_position_m;
  prior.inv_sigma[kAlphaD] = prior.inv_sigma[kAlphaA] = 1.0 / o.prior_alpha;
  return prior;
}

// Holds the parameters that the data cannot determine.
void SetConstantParams(bool position, bool alpha_azimuth, double* block,
                       ceres::Problem* problem) {
  std::vector<int> fixed;
  fixed.reserve(3);
  if (!position) {
    fixed.push_back(kX);
    fixed.push_back(kY);
  }
  if (!alpha_azimuth) fixed.push_back(kAlphaA);
  if (!fixed.empty()) {
    problem->SetManifold(block, new ceres::SubsetManifold(kNumParams, fixed));
  }
  // Scale factors are bias corrections of a few percent: bounded, so that a radar whose
  // detections lie near zero Doppler (side radars) cannot trade its scale for its mounting.
  for (int k : {kAlphaD, kAlphaA}) {
    problem->SetParameterLowerBound(block, k, kMinAlpha);
    problem->SetParameterUpperBound(block, k, kMaxAlpha);
  }
}

double ResidualRms(const RadarSensor& s,
                   const std::vector<std::pair<const Eigen::Vector3d*, const Eigen::Vector2d*>>& d) {
  if (d.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& [m, det] : d) {
    const double theta = s.yaw_rad + s.alpha_azimuth * (*det)[0];
    const double pred = std::cos(theta) * ((*m)[1] - (*m)[0] * s.y_m) +
                        std::sin(theta) * ((*m)[2] + (*m)[0] * s.x_m);
    const double r = -s.alpha_doppler * (*det)[1] - pred;
    sum += r * r;
  }
  return std::sqrt(sum / d.size());
}

}  // namespace

bool CalibrateScan(const CalibrationObservation& observation, const RadarSensor& initial,
                   const CalibrationOptions& options, SensorCalibration* out) {
  const int n = static_cast<int>(observation.azimuth_doppler.size());
  if (n < options.min_detections_per_scan) return false;
  std::vector<const Eigen::Vector2d*> dets;
  for (const auto& d : observation.azimuth_doppler) dets.push_back(&d);
  const bool position = std::abs(observation.motion[0]) >= options.min_yaw_rate_for_position_radps;
  const bool alpha_a = AzimuthSpread(dets) >= options.min_azimuth_spread_rad;
  auto params = ToParams(initial);
  ceres::Problem problem;
  for (const auto& d : observation.azimuth_doppler) {
    const double inv_sigma = 1.0 / Sigma(initial, observation.motion, d[0]);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<DopplerCalibrationCost, 1, kNumParams>(
            new DopplerCalibrationCost{d[0], d[1], observation.motion[0], observation.motion[1],
                                       observation.motion[2], inv_sigma}),
        new ceres::HuberLoss(options.huber_sigmas), params.data());
  }
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, kNumParams, kNumParams>(
                               new PriorCost(MakePrior(initial, options))),
                           nullptr, params.data());
  SetConstantParams(position, alpha_a, params.data(), &problem);
  ceres::Solver::Options solver;
  solver.max_num_iterations = 20;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  out->sensor = initial;
  FromParams(params.data(), &out->sensor);
  out->yaw_estimated = out->alpha_doppler_estimated = true;
  out->position_estimated = position;
  out->alpha_azimuth_estimated = alpha_a;
  out->num_detections = n;
  std::vector<std::pair<const Eigen::Vector3d*, const Eigen::Vector2d*>> pairs;
  for (const auto& d : observation.azimuth_doppler) pairs.push_back({&observation.motion, &d});
  out->residual_rms_mps = ResidualRms(out->sensor, pairs);
  return true;
}

OnlineCalibration::OnlineCalibration(std::vector<RadarSensor> initial, CalibrationOptions options)
    : initial_(std::move(initial)), options_(options), buffers_(initial_.size()) {}

void OnlineCalibration::Add(const CalibrationObservation& observation) {
  for (size_t k = 0; k < initial_.size(); ++k) {
    if (initial_[k].id != observation.sensor) continue;
    SensorCalibration c;
    if (!CalibrateScan(observation, initial_[k], options_, &c)) return;
    Buffers& b = buffers_[k];
    auto push = [&](std::vector<double>* v, double value) {
      v->push_back(value);
      if (static_cast<int>(v->size()) > options_.online_window) v->erase(v->begin());
    };
    push(&b.yaw, c.sensor.yaw_rad);
    push(&b.alpha_doppler, c.sensor.alpha_doppler);
    if (c.position_estimated) {
      push(&b.x, c.sensor.x_m);
      push(&b.y, c.sensor.y_m);
    }
    if (c.alpha_azimuth_estimated) push(&b.alpha_azimuth, c.sensor.alpha_azimuth);
    return;
  }
}

int OnlineCalibration::num_estimates(SensorId id) const {
  for (size_t k = 0; k < initial_.size(); ++k) {
    if (initial_[k].id == id) return static_cast<int>(buffers_[k].yaw.size());
  }
  return 0;
}

Calibration OnlineCalibration::Current() const {
  auto median = [](std::vector<double> v, double fallback) {
    return v.empty() ? fallback : Median(std::move(v));
  };
  Calibration cal;
  cal.reference = "online";
  for (size_t k = 0; k < initial_.size(); ++k) {
    const Buffers& b = buffers_[k];
    SensorCalibration c;
    c.sensor = initial_[k];
    c.sensor.yaw_rad = median(b.yaw, initial_[k].yaw_rad);
    c.sensor.alpha_doppler = median(b.alpha_doppler, initial_[k].alpha_doppler);
    c.sensor.x_m = median(b.x, initial_[k].x_m);
    c.sensor.y_m = median(b.y, initial_[k].y_m);
    c.sensor.alpha_azimuth = median(b.alpha_azimuth, initial_[k].alpha_azimuth);
    c.yaw_estimated = c.alpha_doppler_estimated = !b.yaw.empty();
    c.position_estimated = !b.x.empty();
    c.alpha_azimuth_estimated = !b.alpha_azimuth.empty();
    c.num_detections = static_cast<int>(b.yaw.size());
    cal.sensors.push_back(c);
  }
  return cal;
}

Calibration CalibrateOffline(const std::vector<CalibrationObservation>& observations,
                             const std::vector<RadarSensor>& initial,
                             const CalibrationOptions& options) {
  Calibration cal;
  ceres::Problem problem;
  std::vector<std::array<double, kNumParams>> params(initial.size());
  std::vector<std::vector<std::pair<const Eigen::Vector3d*, const Eigen::Vector2d*>>> data(
      initial.size());
  for (const auto& ob : observations) {
    for (size_t k = 0; k < initial.size(); ++k) {
      if (initial[k].id != ob.sensor) continue;
      for (const auto& d : ob.azimuth_doppler) data[k].push_back({&ob.motion, &d});
    }
  }
  std::vector<bool> position(initial.size()), alpha_a(initial.size());
  for (size_t k = 0; k < initial.size(); ++k) {
    params[k] = ToParams(initial[k]);
    auto& d = data[k];
    if (d.empty()) continue;
    // Evenly thin very long drives (the information grows slower than the cost).
    if (static_cast<int>(d.size()) > options.max_detections_per_sensor) {
      std::vector<std::pair<const Eigen::Vector3d*, const Eigen::Vector2d*>> thin;
      const double step = static_cast<double>(d.size()) / options.max_detections_per_sensor;
      for (int i = 0; i < options.max_detections_per_sensor; ++i) thin.push_back(d[static_cast<size_t>(i * step)]);
      d = std::move(thin);
    }
    double sum_w2 = 0.0;
    std::vector<const Eigen::Vector2d*> dets;
    for (const auto& [m, det] : d) {
      sum_w2 += (*m)[0] * (*m)[0];
      dets.push_back(det);
    }
    position[k] = std::sqrt(sum_w2 / d.size()) >= options.min_yaw_rate_for_position_radps;
    alpha_a[k] = AzimuthSpread(dets) >= options.min_azimuth_spread_rad;
    for (const auto& [m, det] : d) {
      const double inv_sigma = 1.0 / Sigma(initial[k], *m, (*det)[0]);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<DopplerCalibrationCost, 1, kNumParams>(
              new DopplerCalibrationCost{(*det)[0], (*det)[1], (*m)[0], (*m)[1], (*m)[2],
                                         inv_sigma}),
          new ceres::HuberLoss(options.huber_sigmas), params[k].data());
    }
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, kNumParams, kNumParams>(
                                 new PriorCost(MakePrior(initial[k], options))),
                             nullptr, params[k].data());
    SetConstantParams(position[k], alpha_a[k], params[k].data(), &problem);
  }
  if (problem.NumResidualBlocks() > 0) {
    ceres::Solver::Options solver;
    solver.max_num_iterations = options.max_iterations;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
  }
  for (size_t k = 0; k < initial.size(); ++k) {
    SensorCalibration c;
    c.sensor = initial[k];
    if (!data[k].empty()) {
      FromParams(params[k].data(), &c.sensor);
      c.yaw_estimated = c.alpha_doppler_estimated = true;
      c.position_estimated = position[k];
      c.alpha_azimuth_estimated = alpha_a[k];
    }
    c.num_detections = static_cast<int>(data[k].size());
    c.residual_rms_mps = ResidualRms(c.sensor, data[k]);
    cal.sensors.push_back(c);
  }
  return cal;
}

TimeOffsetEstimate EstimateTimeOffset(
    const std::vector<CalibrationObservation>& observations,
    const std::vector<RadarSensor>& sensors,
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    const CalibrationOptions& options) {
  TimeOffsetEstimate out;
  // Detections with their sensor, flattened once.
  struct Item {
    const RadarSensor* sensor;
    double t, azimuth, doppler;
  };
  std::vector<Item> items;
  for (const auto& ob : observations) {
    const auto s = std::find_if(sensors.begin(), sensors.end(),
                                [&](const RadarSensor& r) { return r.id == ob.sensor; });
    if (s == sensors.end()) continue;
    for (const auto& d : ob.azimuth_doppler) items.push_back({&*s, ob.t.seconds, d[0], d[1]});
  }
  auto residuals = [&](double shift_s, std::vector<double>* r) {
    r->clear();
    for (const auto& it : items) {
      const std::optional<Eigen::Vector3d> m = reference(Timestamp(it.t + shift_s));
      if (!m) {
        r->push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const RadarSensor& s = *it.sensor;
      const double theta = s.yaw_rad + s.alpha_azimuth * it.azimuth;
      const double pred = std::cos(theta) * ((*m)[1] - (*m)[0] * s.y_m) +
                          std::sin(theta) * ((*m)[2] + (*m)[0] * s.x_m);
      r->push_back(-s.alpha_doppler * it.doppler - pred);
    }
  };
  std::vector<double> r;
  residuals(0.0, &r);
  std::vector<double> abs_r;
  for (double v : r) {
    if (std::isfinite(v)) abs_r.push_back(std::abs(v));
  }
  if (abs_r.size() < 10) return out;
  std::nth_element(abs_r.begin(), abs_r.begin() + abs_r.size() / 2, abs_r.end());
  const double truncation = std::max(1e-3, 3.0 * 1.4826 * abs_r[abs_r.size() / 2]);
  const double t2 = truncation * truncation;
  // Truncated quadratic cost; detections without reference at a shift count as truncated, so
  // that shifts beyond the reference's ends are not favoured.
  auto cost = [&](double shift_s, double* rms, int* kept) {
    residuals(shift_s, &r);
    double c = 0.0, sum = 0.0;
    int n = 0;
    for (double v : r) {
      if (std::isfinite(v) && v * v <= t2) {
        c += v * v;
        sum += v * v;
        ++n;
      } else {
        c += t2;
      }
    }
    if (rms != nullptr) *rms = n > 0 ? std::sqrt(sum / n) : 0.0;
    if (kept != nullptr) *kept = n;
    return c;
  };
  cost(0.0, &out.rms_at_zero_mps, &out.num_detections);
  if (options.max_time_offset_s <= 0.0) return out;
  const int steps = static_cast<int>(std::floor(options.max_time_offset_s / options.time_offset_step_s));
  std::vector<double> costs;
  for (int k = -steps; k <= steps; ++k) costs.push_back(cost(k * options.time_offset_step_s, nullptr, nullptr));
  const int best = static_cast<int>(std::min_element(costs.begin(), costs.end()) - costs.begin());
  double shift = (best - steps) * options.time_offset_step_s;
  if (best > 0 && best + 1 < static_cast<int>(costs.size())) {
    // Vertex of the parabola through the best grid point and its neighbours.
    const double a = costs[best - 1], b = costs[best], c = costs[best + 1];
    const double denom = a - 2.0 * b + c;
    if (denom > 0.0) shift += 0.5 * (a - c) / denom * options.time_offset_step_s;
  }
  out.time_offset_s = shift;
  cost(shift, &out.rms_mps, &out.num_detections);
  out.estimated = true;
  return out;
}

Calibration CalibrateOfflineAgainstReference(
    const std::vector<CalibrationObservation>& observations,
    const std::vector<RadarSensor>& initial,
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    const CalibrationOptions& options, TimeOffsetEstimate* offset) {
  std::vector<RadarSensor> current = initial;
  Calibration cal;
  TimeOffsetEstimate estimate;
  for (int round = 0; round < options.time_offset_rounds; ++round) {
    estimate = EstimateTimeOffset(observations, current, reference, options);
    std::vector<CalibrationObservation> shifted = observations;
    for (auto& ob : shifted) ob.t = ob.t + estimate.time_offset_s;
    SetReferenceMotion(reference, &shifted);
    cal = CalibrateOffline(shifted, initial, options);
    for (auto& c : cal.sensors) c.sensor.time_offset_s = estimate.time_offset_s;
    current = cal.Apply(initial);
  }
  if (offset != nullptr) *offset = estimate;
  return cal;
}

void RenormaliseDopplerScale(const std::vector<RadarSensor>& nominal, Calibration* calibration) {
  // The median ratio calibrated / nominal: a side radar whose Doppler and azimuth scales trade
  // against each other (0.90 / 0.85 on city 102) must not move the others.
  std::vector<double> ratios;
  for (const SensorCalibration& c : calibration->sensors) {
    for (const RadarSensor& s : nominal) {
      if (s.id == c.sensor.id && s.alpha_doppler > 0.0 && c.sensor.alpha_doppler > 0.0) {
        ratios.push_back(c.sensor.alpha_doppler / s.alpha_doppler);
      }
    }
  }
  if (ratios.empty()) return;
  std::sort(ratios.begin(), ratios.end());
  const size_t n = ratios.size();
  const double median = n % 2 == 1 ? ratios[n / 2] : 0.5 * (ratios[n / 2 - 1] + ratios[n / 2]);
  for (SensorCalibration& c : calibration->sensors) c.sensor.alpha_doppler /= median;
}

Calibration CalibrateScansAgainstReference(
    const std::vector<RadarScan>& scans, const std::vector<RadarSensor>& initial,
    const RadarOdometryOptions& odometry_options,
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    const CalibrationOptions& options, const ScanCalibrationOptions& scan_options,
    TimeOffsetEstimate* offset, std::vector<CalibrationObservation>* observations) {
  Calibration cal;
  TimeOffsetEstimate estimate;
  std::vector<CalibrationObservation> obs;
  std::vector<RadarSensor> selection = initial;
  for (int round = 0; round < std::max(1, scan_options.rounds); ++round) {
    RadarOdometry odometry(selection, odometry_options);
    obs.clear();
    RunOverScans(
        &odometry, scans, odometry_options,
        [&](const OdometryCycle& c) { AppendCalibrationObservations(c, &obs); }, [](const Status&) {});
    cal = CalibrateOfflineAgainstReference(obs, initial, reference, options, &estimate);
    if (scan_options.keep_common_doppler_scale) RenormaliseDopplerScale(initial, &cal);
    selection = cal.Apply(initial);
    for (RadarSensor& s : selection) s.time_offset_s = 0.0;
  }
  if (offset != nullptr) *offset = estimate;
  if (observations != nullptr) {
    SetReferenceMotion([&](Timestamp t) { return reference(t + estimate.time_offset_s); }, &obs);
    *observations = std::move(obs);
  }
  return cal;
}

void AppendCalibrationObservations(const OdometryCycle& cycle,
                                   std::vector<CalibrationObservation>* out) {
  if (cycle.status != OdometryStatus::kOk) return;
  const size_t first_new = out->size();
  for (size_t w = 0; w < cycle.window.size(); ++w) {
    const RadarScan& scan = *cycle.window[w].scan;
    bool seen = false;  // Overlapping windows: the same scan appears in consecutive cycles.
    for (size_t k = out->size() > 64 ? out->size() - 64 : 0; k < first_new; ++k) {
      if ((*out)[k].sensor == scan.sensor && (*out)[k].t == scan.t) seen = true;
    }
    if (seen) continue;
    CalibrationObservation ob;
    ob.sensor = scan.sensor;
    ob.t = scan.t;
    for (const InlierRef& ref : cycle.inliers) {
      if (ref.scan_index != static_cast<int>(w)) continue;
      const RadarDetection& d = scan.detections[ref.detection_index];
      ob.azimuth_doppler.emplace_back(d.azimuth_rad, d.doppler_mps);
    }
    if (!ob.azimuth_doppler.empty()) out->push_back(std::move(ob));
  }
}

void SetReferenceMotion(
    const std::function<std::optional<Eigen::Vector3d>(Timestamp)>& reference,
    std::vector<CalibrationObservation>* observations) {
  std::vector<CalibrationObservation> kept;
  kept.reserve(observations->size());
  for (auto& ob : *observations) {
    const std::optional<Eigen::Vector3d> m = reference(ob.t);
    if (!m) continue;
    ob.motion = *m;
    kept.push_back(std::move(ob));
  }
  observations->swap(kept);
}

}  // namespace rl::radar
