#include "localizer/radar/wheel_reference.h"

#include <algorithm>
#include <cmath>

namespace rl::radar {

Status WheelReferenceOptions::Validate() const {
  if (!(standstill_speed_mps >= 0.0) || min_standstill_samples < 1 || !(max_gap_s > 0.0) ||
      !(max_lateral_acceleration_mps2 > 0.0)) {
    return InvalidArgumentError(
        "WheelReferenceOptions: standstill_speed_mps must be >= 0, min_standstill_samples >= 1, max_gap_s > 0, "
        "max_lateral_acceleration_mps2 > 0");
  }
  return Status::Ok();
}

namespace {

// Linear interpolation of the wheel speed at t (samples sorted by time); nullopt outside or in
// a gap longer than max_gap_s.
std::optional<double> SpeedAt(const std::vector<WheelSample>& wheel, double t, double max_gap_s) {
  auto it = std::lower_bound(wheel.begin(), wheel.end(), t,
                             [](const WheelSample& w, double x) { return w.t.seconds < x; });
  if (it == wheel.end()) return std::nullopt;
  if (it->t.seconds == t) return it->speed_mps;
  if (it == wheel.begin()) return std::nullopt;
  const WheelSample& b = *it;
  const WheelSample& a = *(it - 1);
  if (b.t.seconds - a.t.seconds > max_gap_s) return std::nullopt;
  const double f = (t - a.t.seconds) / (b.t.seconds - a.t.seconds);
  return a.speed_mps + f * (b.speed_mps - a.speed_mps);
}

}  // namespace

StatusOr<WheelReference> WheelReference::Make(const std::vector<WheelSample>& wheel_in,
                                              const std::vector<ImuSample>& imu_in,
                                              const WheelReferenceOptions& options) {
  RL_RETURN_IF_ERROR(options.Validate());
  std::vector<WheelSample> wheel;
  for (const WheelSample& w : wheel_in) {
    if (std::isfinite(w.t.seconds) && std::isfinite(w.speed_mps)) wheel.push_back(w);
  }
  std::vector<ImuSample> imu;
  for (const ImuSample& m : imu_in) {
    if (std::isfinite(m.t.seconds) && std::isfinite(m.yaw_rate_radps)) imu.push_back(m);
  }
  if (wheel.size() < 2) return InvalidArgumentError("wheel reference: needs wheel.csv speed samples (has " +
                                                    std::to_string(wheel.size()) + ")");
  auto by_time = [](const auto& a, const auto& b) { return a.t.seconds < b.t.seconds; };
  std::stable_sort(wheel.begin(), wheel.end(), by_time);
  std::stable_sort(imu.begin(), imu.end(), by_time);
  WheelReference ref;
  ref.max_gap_s_ = options.max_gap_s;
  ref.max_lateral_acceleration_mps2_ = options.max_lateral_acceleration_mps2;
  if (imu.size() >= 2) {
    ref.from_gyro_ = true;
    std::vector<double> still;
    for (const ImuSample& m : imu) {
      const auto v = SpeedAt(wheel, m.t.seconds, options.max_gap_s);
      if (v && std::abs(*v) <= options.standstill_speed_mps) still.push_back(m.yaw_rate_radps);
    }
    ref.standstill_samples_ = static_cast<int>(still.size());
    if (ref.standstill_samples_ >= options.min_standstill_samples) {
      std::nth_element(still.begin(), still.begin() + still.size() / 2, still.end());
      ref.gyro_bias_radps_ = still[still.size() / 2];
      ref.bias_removed_ = true;
    }
    for (const ImuSample& m : imu) {
      const auto v = SpeedAt(wheel, m.t.seconds, options.max_gap_s);
      if (!v) continue;
      ref.t_.push_back(m.t.seconds);
      ref.motion_.emplace_back(m.yaw_rate_radps - ref.gyro_bias_radps_, *v, 0.0);
    }
  } else {
    for (const WheelSample& w : wheel) {
      if (!w.yaw_rate_radps || !std::isfinite(*w.yaw_rate_radps)) continue;
      ref.t_.push_back(w.t.seconds);
      ref.motion_.emplace_back(*w.yaw_rate_radps, w.speed_mps, 0.0);
    }
  }
  if (ref.t_.size() < 2) {
    return InvalidArgumentError(
        "wheel reference: needs a yaw rate (imu.csv yaw_rate, or wheel.csv yaw_rate) at the wheel's times");
  }
  return ref;
}

std::optional<Eigen::Vector3d> WheelReference::At(Timestamp t) const {
  const double x = t.seconds;
  if (t_.empty() || !(x >= t_.front() && x <= t_.back())) return std::nullopt;
  const size_t i = static_cast<size_t>(std::lower_bound(t_.begin(), t_.end(), x) - t_.begin());
  Eigen::Vector3d m = motion_[i];
  if (t_[i] != x) {
    const double a = t_[i - 1], b = t_[i];
    if (b - a > max_gap_s_) return std::nullopt;
    const double f = (x - a) / (b - a);
    m = motion_[i - 1] + f * (motion_[i] - motion_[i - 1]);
  }
  if (std::abs(m[0] * m[1]) > max_lateral_acceleration_mps2_) return std::nullopt;
  return m;
}

}  // namespace rl::radar
