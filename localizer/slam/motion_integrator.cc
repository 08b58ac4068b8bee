#include "localizer/slam/motion_integrator.h"

#include <algorithm>
#include <cmath>

namespace rl::slam {

Status MotionIntegratorOptions::Validate() const {
  for (double v : {wheel_speed_sigma_mps, wheel_vy_sigma_mps, wheel_yaw_rate_sigma_radps,
                   imu_yaw_rate_sigma_radps, radar_vx_sigma_mps, radar_vy_sigma_mps,
                   radar_yaw_rate_sigma_radps, max_sample_age_s, no_motion_sigma_mps,
                   no_motion_sigma_radps, correlation_time_s, history_s}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return InvalidArgumentError("motion integrator: every sigma, age and time must be positive");
    }
  }
  if (wheel_speed_sigma_fraction < 0.0) return InvalidArgumentError("wheel_speed_sigma_fraction < 0");
  return Status::Ok();
}

MotionIntegrator::MotionIntegrator(const MotionIntegratorOptions& options) : options_(options) {}

int MotionIntegrator::SourceIndex(MeasurementSource s) const {
  switch (s) {
    case MeasurementSource::kRadar: return 0;
    case MeasurementSource::kWheel: return 1;
    case MeasurementSource::kImu: return 2;
    default: return 1;
  }
}

void MotionIntegrator::Add(const TwistSample& s) {
  AdvanceTo(s.t);
  auto& src = latest_[SourceIndex(s.source)];
  auto take = [&](int c, const std::optional<double>& v, double sigma) {
    if (!v.has_value() || !std::isfinite(*v)) return;
    src[c] = Component{*v, sigma, s.t, true};
    has_any_sample_ = true;
  };
  const bool radar = s.source == MeasurementSource::kRadar;
  const bool imu = s.source == MeasurementSource::kImu;
  double sx = s.sigma_vx_mps, sy = s.sigma_vy_mps, sw = s.sigma_yaw_rate_radps;
  if (sx <= 0.0) {
    sx = radar ? options_.radar_vx_sigma_mps
               : options_.wheel_speed_sigma_mps + options_.wheel_speed_sigma_fraction * std::abs(s.vx_mps.value_or(0.0));
  }
  if (sy <= 0.0) sy = radar ? options_.radar_vy_sigma_mps : options_.wheel_vy_sigma_mps;
  if (sw <= 0.0) {
    sw = radar ? options_.radar_yaw_rate_sigma_radps
               : (imu ? options_.imu_yaw_rate_sigma_radps : options_.wheel_yaw_rate_sigma_radps);
  }
  take(0, s.vx_mps, sx);
  // A wheel speed measures the non-holonomic constraint vy = 0 as well.
  take(1, s.vy_mps.has_value() || radar ? s.vy_mps : (s.vx_mps ? std::optional<double>(0.0) : std::nullopt), sy);
  take(2, s.yaw_rate_radps, sw);
}

Eigen::Vector3d MotionIntegrator::Twist() const {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c) {
    double w_sum = 0.0, vw_sum = 0.0;
    for (const auto& src : latest_) {
      const Component& k = src[c];
      if (!k.valid || t_ - k.t > options_.max_sample_age_s) continue;
      const double w = 1.0 / (k.sigma * k.sigma);
      w_sum += w;
      vw_sum += w * k.value;
    }
    v[c] = w_sum > 0.0 ? vw_sum / w_sum : 0.0;
  }
  return v;
}

Eigen::Vector3d MotionIntegrator::FusedSigma() const {
  Eigen::Vector3d sigma(options_.no_motion_sigma_mps, options_.no_motion_sigma_mps, options_.no_motion_sigma_radps);
  for (int c = 0; c < 3; ++c) {
    double w_sum = 0.0;
    for (const auto& src : latest_) {
      const Component& k = src[c];
      if (!k.valid || t_ - k.t > options_.max_sample_age_s) continue;
      w_sum += 1.0 / (k.sigma * k.sigma);
    }
    if (w_sum > 0.0) sigma[c] = 1.0 / std::sqrt(w_sum);
  }
  return sigma;
}

double MotionIntegrator::RadarWeight(int component) const {
  double w_sum = 0.0, w_radar = 0.0;
  for (int source = 0; source < kNumSources; ++source) {
    const Component& k = latest_[source][component];
    if (!k.valid || t_ - k.t > options_.max_sample_age_s) continue;
    const double w = 1.0 / (k.sigma * k.sigma);
    w_sum += w;
    if (source == SourceIndex(MeasurementSource::kRadar)) w_radar = w;
  }
  return w_sum > 0.0 ? w_radar / w_sum : 0.0;
}

void MotionIntegrator::Integrate(double dt_s) {
  if (dt_s <= 0.0) return;
  const Eigen::Vector3d v = Twist();
  radar_yaw_lever_since_mark_m_ += RadarWeight(2) * v[0] * dt_s;
  radar_side_lever_since_mark_m_ += RadarWeight(1) * v[0] * dt_s;
  const Eigen::Vector3d sigma = FusedSigma();
  const SE2 delta = SE2::FromTwist(v[0], v[1], v[2], dt_s);
  // First-order propagation of T_mark_now * delta: J_a = [I, dR/dyaw t_delta; 0 1], J_b = [R 0; 0 1].
  const Eigen::Vector2d rt = T_mark_now_.rotation() * delta.translation();
  Eigen::Matrix3d J_a = Eigen::Matrix3d::Identity();
  J_a(0, 2) = -rt.y();
  J_a(1, 2) = rt.x();
  Eigen::Matrix3d J_b = Eigen::Matrix3d::Identity();
  J_b.topLeftCorner<2, 2>() = T_mark_now_.rotation();
  const Eigen::Matrix3d Q = (sigma.array().square() * options_.correlation_time_s * dt_s).matrix().asDiagonal();
  covariance_since_mark_ = J_a * covariance_since_mark_ * J_a.transpose() + J_b * Q * J_b.transpose();
  T_mark_now_ = T_mark_now_ * delta;
  T_odom_vehicle_ = T_odom_vehicle_ * delta;
}

void MotionIntegrator::AdvanceTo(Timestamp t) {
  if (!started_) {
    started_ = true;
    t_ = t;
    history_.emplace_back(t_, T_odom_vehicle_);
    return;
  }
  if (t <= t_) return;
  Integrate(t - t_);
  t_ = t;
  history_.emplace_back(t_, T_odom_vehicle_);
  while (history_.size() > 2 && t_ - history_.front().first > options_.history_s) history_.pop_front();
}

SE2 MotionIntegrator::OdomPoseAt(Timestamp t) const {
  if (history_.empty()) return T_odom_vehicle_;
  if (t >= t_) {
    const Eigen::Vector3d v = Twist();
    return T_odom_vehicle_ * SE2::FromTwist(v[0], v[1], v[2], t - t_);
  }
  if (t <= history_.front().first) return history_.front().second;
  auto it = std::lower_bound(history_.begin(), history_.end(), t,
                             [](const std::pair<Timestamp, SE2>& h, Timestamp x) { return h.first < x; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = (t - a.first) / std::max(1e-12, b.first - a.first);
  return Interpolate(a.second, b.second, f);
}

void MotionIntegrator::Mark() {
  T_mark_now_ = SE2();
  covariance_since_mark_.setZero();
  radar_yaw_lever_since_mark_m_ = 0.0;
  radar_side_lever_since_mark_m_ = 0.0;
}

}  // namespace rl::slam
