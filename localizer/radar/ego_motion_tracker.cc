#include "localizer/radar/ego_motion_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Dense>

namespace rl::radar {

Status RadarOdometryOptions::Validate() const {
  if (!(output_rate_hz > 0.0) || !std::isfinite(output_rate_hz)) {
    return InvalidArgumentError("RadarOdometryOptions.output_rate_hz must be > 0");
  }
  if (!(window_s > 0.0) || !std::isfinite(window_s)) {
    return InvalidArgumentError("RadarOdometryOptions.window_s must be > 0");
  }
  if (regression_cycles < 2) return InvalidArgumentError("RadarOdometryOptions.regression_cycles must be >= 2");
  if (min_cycles_for_rate < 2) return InvalidArgumentError("RadarOdometryOptions.min_cycles_for_rate must be >= 2");
  if (!(max_longitudinal_jerk_mps3 > 0.0) || !(max_lateral_jerk_mps3 > 0.0) ||
      !(max_yaw_jerk_radps3 > 0.0)) {
    return InvalidArgumentError("RadarOdometryOptions.max_*_jerk must be > 0");
  }
  if (!(outlier_sigmas > 0.0)) return InvalidArgumentError("RadarOdometryOptions.outlier_sigmas must be > 0");
  if (!(outlier_margin_mps >= 0.0) || !(outlier_margin_radps >= 0.0)) {
    return InvalidArgumentError("RadarOdometryOptions.outlier_margin_* must be >= 0");
  }
  if (!(max_prediction_s >= 0.0)) return InvalidArgumentError("RadarOdometryOptions.max_prediction_s must be >= 0");
  if (!(max_rate_extrapolation_s >= 0.0)) {
    return InvalidArgumentError("RadarOdometryOptions.max_rate_extrapolation_s must be >= 0");
  }
  RL_RETURN_IF_ERROR(ego_motion.Validate());
  return naive.Validate();
}

RadarOdometry::RadarOdometry(std::vector<RadarSensor> sensors, RadarOdometryOptions options)
    : sensors_(sensors), nominal_sensors_(std::move(sensors)), options_(std::move(options)) {}

void RadarOdometry::SetSensors(std::vector<RadarSensor> sensors) { sensors_ = std::move(sensors); }

Status RadarOdometry::AddScan(const RadarScan& scan) {
  const auto it = std::find_if(sensors_.begin(), sensors_.end(),
                               [&](const RadarSensor& s) { return s.id == scan.sensor; });
  // Formed only for a message (a string per scan is a measurable part of a cycle).
  const auto where = [&scan]() {
    return "scan of sensor " + std::to_string(scan.sensor.value()) + " at t=" +
           std::to_string(scan.t.seconds);
  };
  if (it == sensors_.end()) {
    ++counts_.unknown_sensor;
    return NotFoundError(where() + ": sensor is not a radar of drive.json; scan skipped");
  }
  if (!scan.t.IsFinite()) {
    ++counts_.time_backwards;
    return InvalidArgumentError(where() + ": time is not finite; scan skipped");
  }
  // The scan on the vehicle clock (the radar's calibrated stamp latency).
  const Timestamp t_vehicle = scan.t + it->time_offset_s;
  auto& queue = scans_[scan.sensor.value()];
  if (!queue.empty() && !(t_vehicle > queue.back().t)) {
    ++counts_.time_backwards;
    return InvalidArgumentError(where() + ": time not after the previous scan of this sensor (t=" +
                                std::to_string(queue.back().t.seconds) + "); scan skipped");
  }
  RadarScan clean{t_vehicle, scan.sensor, {}};
  clean.detections.reserve(scan.detections.size());
  int bad = 0;
  for (const auto& d : scan.detections) {
    if (std::isfinite(d.range_m) && std::isfinite(d.azimuth_rad) && std::isfinite(d.doppler_mps)) {
      clean.detections.push_back(d);
    } else {
      ++bad;
    }
  }
  counts_.non_finite_detections += bad;
  if (clean.detections.empty()) {
    ++counts_.empty;
    return InvalidArgumentError(where() + ": no (finite) detections; scan skipped");
  }
  queue.push_back(std::move(clean));
  while (queue.size() > 4) queue.pop_front();
  ++counts_.scans_accepted;
  if (bad > 0) {
    return InvalidArgumentError(where() + ": " + std::to_string(bad) +
                                " detections with non-finite values dropped");
  }
  return Status::Ok();
}

bool RadarOdometry::Regress(Timestamp t, Eigen::Vector3d* value, Eigen::Vector3d* rate,
                            Eigen::Vector3d* sd) const {
  const int n = std::min<int>(options_.regression_cycles, static_cast<int>(accepted_.size()));
  if (n == 0) return false;
  const size_t first = accepted_.size() - n;
  if (n < options_.min_cycles_for_rate) {  // Too few for a slope: hold the mean.
    value->setZero();
    for (size_t i = first; i < accepted_.size(); ++i) *value += accepted_[i].motion / n;
    rate->setZero();
    sd->setZero();
    for (size_t i = first; i < accepted_.size(); ++i) {
      *sd += (accepted_[i].motion - *value).cwiseAbs2() / std::max(1, n - 1);
    }
    *sd = sd->cwiseSqrt();
    return true;
  }
  if (n == 1) {
    *value = accepted_.back().motion;
    rate->setZero();
    sd->setZero();
    return true;
  }
  // Least-squares line per component over time (constant acceleration).
  Eigen::MatrixXd a(n, 2);
  Eigen::MatrixXd b(n, 3);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = accepted_[first + i].t - t;
    b.row(i) = accepted_[first + i].motion.transpose();
  }
  const Eigen::MatrixXd coef = (a.transpose() * a).ldlt().solve(a.transpose() * b);
  *value = coef.row(0).transpose();
  *rate = coef.row(1).transpose();
  const Eigen::MatrixXd res = b - a * coef;
  const double dof = std::max(1, n - 2);
  const Eigen::Vector3d scatter = (res.colwise().squaredNorm() / dof).cwiseSqrt().transpose();
  // Prediction variance of a fitted line at t (offset 0): s^2 (1 + [1 0] (A^T A)^-1 [1 0]^T).
  const Eigen::Matrix2d inv = (a.transpose() * a).inverse();
  *sd = scatter * std::sqrt(1.0 + inv(0, 0));
  return true;
}

std::optional<MotionPrior> RadarOdometry::Prior(Timestamp t) const {
  if (accepted_.empty() || t - accepted_.back().t > options_.max_prediction_s + options_.window_s) {
    return std::nullopt;
  }
  MotionPrior prior;
  Eigen::Vector3d rms;
  const Timestamp last = accepted_.back().t;
  prior.t_ref = last;
  if (!Regress(prior.t_ref, &prior.motion, &prior.rate, &rms)) return std::nullopt;
  prior.age_s = 0.0;
  std::vector<double> scales(noise_scales_.begin(), noise_scales_.end());
  if (!scales.empty()) {
    std::nth_element(scales.begin(), scales.begin() + scales.size() / 2, scales.end());
    prior.noise_scale = scales[scales.size() / 2];
  }
  if (t - last > options_.max_rate_extrapolation_s) {
    // Far from the data: hold the extrapolated motion instead of following a noisy slope.
    prior.motion = prior.MotionAt(last + options_.max_rate_extrapolation_s);
    prior.rate.setZero();
    prior.t_ref = t;
    prior.age_s = t - last;
  }
  return prior;
}

OdometryCycle RadarOdometry::ComputeCycle(Timestamp t_end) {
  OdometryCycle cycle;
  const bool naive = options_.method == RadarOdometryOptions::Method::kNaive;
  const std::vector<RadarSensor>& models = naive ? nominal_sensors_ : sensors_;
  // The latest scan of every radar inside (t_end - window, t_end].
  for (const auto& [id, queue] : scans_) {
    for (auto it = queue.rbegin(); it != queue.rend(); ++it) {
      if (it->t > t_end) continue;
      if (!(it->t > t_end - options_.window_s)) break;
      const auto s = std::find_if(models.begin(), models.end(),
                                  [&](const RadarSensor& r) { return r.id.value() == id; });
      cycle.window.push_back({&*s, &*it});
      break;
    }
  }
  cycle.num_scans = static_cast<int>(cycle.window.size());
  Timestamp t_odo = t_end - 0.5 * options_.window_s;
  if (options_.stamp_at_detection_mean && !naive) {
    double sum_t = 0.0, count = 0.0;
    for (const ScanInput& in : cycle.window) {
      const double n = static_cast<double>(in.scan->detections.size());
      sum_t += n * (in.scan->t - t_odo);
      count += n;
    }
    if (count > 0.0) t_odo = t_odo + sum_t / count;
    // Increasing stamps even when a radar drops out of the window.
    if (last_t_odo_ && !(t_odo > *last_t_odo_)) t_odo = *last_t_odo_ + 1e-6;
    last_t_odo_ = t_odo;
  }
  cycle.t = t_odo;

  if (naive) {  // The baseline: the raw estimate is the output.
    cycle.raw = EstimateEgoMotionNaive(cycle.window, t_odo, options_.naive, &cycle.inliers);
    cycle.status = cycle.raw.ok() ? OdometryStatus::kOk : OdometryStatus::kFailed;
    cycle.motion = cycle.raw.motion;
    cycle.covariance = cycle.raw.covariance;
    return cycle;
  }

  const std::optional<MotionPrior> prior = Prior(t_odo);
  cycle.raw = EstimateEgoMotion(cycle.window, t_odo, prior ? &*prior : nullptr,
                                options_.ego_motion, &cycle.inliers, &workspace_);

  // Step 4a: compare with the regression over the previous accepted results.
  Eigen::Vector3d predicted, rate, rms;
  const bool have_prediction =
      prior.has_value() &&
      Regress(std::min(t_odo, accepted_.back().t + options_.max_rate_extrapolation_s), &predicted,
              &rate, &rms);
  bool accept = cycle.raw.ok();
  // A result departs from the regression by more than the jerk limits, a floor and a few sigmas.
  const auto is_outlier = [&](const EgoMotion& m) {
    const auto& o = options_;
    const double dt = t_odo - accepted_.back().t;
    const Eigen::Vector3d change = 0.5 * dt * dt *
        Eigen::Vector3d(o.max_yaw_jerk_radps3, o.max_longitudinal_jerk_mps3, o.max_lateral_jerk_mps3);
    const Eigen::Vector3d floor(o.outlier_margin_radps, o.outlier_margin_mps, o.outlier_margin_mps);
    const Eigen::Vector3d sigma =
        (rms.cwiseProduct(rms) + m.covariance.diagonal().cwiseMax(0.0)).cwiseSqrt();
    const Eigen::Vector3d bound = change + floor + o.outlier_sigmas * sigma;
    const Eigen::Vector3d dev = (m.motion - predicted).cwiseAbs();
    return (dev.array() > bound.array()).any();
  };
  const bool long_prediction =
      predicting_since_s_ >= 0.0 && t_odo.seconds - predicting_since_s_ > options_.max_prediction_s;
  if (accept && have_prediction) {
    const bool outlier = is_outlier(cycle.raw);
    if (outlier && !long_prediction) {
      accept = false;
      cycle.raw_rejected = true;
    }
    if (outlier && long_prediction) {  // Re-initialise on the new result.
      accepted_.clear();
      noise_scales_.clear();
    }
  }
  EgoMotion chosen = cycle.raw;
  if (!accept && have_prediction && !long_prediction && options_.reselect_around_prediction) {
    // Step 4a, re-selection: the detections that agree with the prediction.
    std::vector<InlierRef> around_inliers;
    EgoMotion around = EstimateEgoMotionAround(cycle.window, t_odo, *prior, predicted,
                                               options_.ego_motion, &around_inliers, &workspace_);
    if (around.ok() && around.num_inliers >= options_.min_reselected_inliers &&
        around.num_sensors >= 2 && !is_outlier(around)) {
      accept = true;
      cycle.reselected = true;
      chosen = around;
      cycle.inliers = std::move(around_inliers);
    }
  }
  if (accept) {
    cycle.status = OdometryStatus::kOk;
    cycle.motion = chosen.motion;
    cycle.covariance = chosen.covariance;
    accepted_.push_back({t_odo, cycle.motion});
    if (!chosen.noise_scale_limited && !cycle.reselected && chosen.noise_scale > 0.0) {
      noise_scales_.push_back(chosen.noise_scale);
      if (noise_scales_.size() > 100) noise_scales_.pop_front();  // 5 s at 20 Hz.
    }
    while (static_cast<int>(accepted_.size()) > options_.regression_cycles) accepted_.pop_front();
    predicting_since_s_ = -1.0;
    return cycle;
  }
  if (predicting_since_s_ < 0.0) predicting_since_s_ = t_odo.seconds;
  if (have_prediction && t_odo.seconds - predicting_since_s_ <= options_.max_prediction_s) {
    cycle.status = OdometryStatus::kPredicted;
    cycle.motion = predicted;
    // Uncertainty of an extrapolation grows with the horizon (rates' spread over the window).
    const double horizon = t_odo - accepted_.back().t;
    const Eigen::Vector3d sd = rms + horizon * (rms / std::max(1e-3, options_.window_s));
    cycle.covariance = sd.cwiseProduct(sd).asDiagonal();
    return cycle;
  }
  cycle.status = OdometryStatus::kFailed;
  return cycle;
}

void RunOverScans(RadarOdometry* odometry, const std::vector<RadarScan>& scans,
                  const RadarOdometryOptions& options,
                  const std::function<void(const OdometryCycle&)>& on_cycle,
                  const std::function<void(const Status&)>& on_issue) {
  if (scans.empty()) return;
  // Cycles run on the vehicle clock: every scan's stamp plus its radar's time offset. The
  // scans are handed over in that order (stable: equal times keep the input order).
  std::vector<std::pair<double, size_t>> order;
  order.reserve(scans.size());
  for (size_t i = 0; i < scans.size(); ++i) {
    double offset_s = 0.0;
    for (const auto& sensor : odometry->sensors()) {
      if (sensor.id == scans[i].sensor) offset_s = sensor.time_offset_s;
    }
    const double t = scans[i].t.seconds + offset_s;
    order.push_back({std::isfinite(t) ? t : std::numeric_limits<double>::infinity(), i});
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  bool any_finite = false;
  double t_min = 0.0, t_max = 0.0;
  for (const auto& [t, i] : order) {
    if (!std::isfinite(t)) continue;
    t_min = any_finite ? std::min(t_min, t) : t;
    t_max = any_finite ? std::max(t_max, t) : t;
    any_finite = true;
  }
  const double dt = 1.0 / options.output_rate_hz;
  const double t_first = t_min + options.window_s;
  size_t next = 0;
  for (int64_t k = 0; any_finite; ++k) {
    const double t_end = t_first + static_cast<double>(k) * dt;
    if (t_end > t_max + dt) break;
    while (next < order.size() && !(order[next].first > t_end)) {
      const Status s = odometry->AddScan(scans[order[next].second]);
      if (!s.ok() && on_issue) on_issue(s);
      ++next;
    }
    on_cycle(odometry->ComputeCycle(Timestamp(t_end)));
  }
  // Scans never reached (non-finite times sort last) still go through the checks.
  for (; next < order.size(); ++next) {
    const Status s = odometry->AddScan(scans[order[next].second]);
    if (!s.ok() && on_issue) on_issue(s);
  }
}

}  // namespace rl::radar
