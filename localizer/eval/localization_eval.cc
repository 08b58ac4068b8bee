#include "localizer/eval/localization_eval.h"

#include <algorithm>
#include <cmath>

namespace rl::eval {

double AbsPercentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  for (double& v : values) v = std::abs(v);
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

ErrorStats Stats(const std::vector<double>& values) {
  ErrorStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  s.p50 = AbsPercentile(values, 0.5);
  s.sigma1 = AbsPercentile(values, 0.682);
  s.sigma2 = AbsPercentile(values, 0.954);
  double sum = 0.0, sq = 0.0, mx = 0.0;
  for (double v : values) {
    sum += std::abs(v);
    sq += v * v;
    mx = std::max(mx, std::abs(v));
  }
  s.mean = sum / values.size();
  s.rms = std::sqrt(sq / values.size());
  s.max = mx;
  return s;
}

LocalizationEval EvaluateLocalization(const std::vector<TruthSample>& reference,
                                      const std::vector<PoseEstimate>& poses,
                                      const LocalizationEvalOptions& options) {
  LocalizationEval out;
  out.reference_count = static_cast<int>(reference.size());
  std::vector<double> lat, lon, abs, yaw;
  for (const TruthSample& ref : reference) {
    auto it = std::lower_bound(poses.begin(), poses.end(), ref.t,
                               [](const PoseEstimate& p, Timestamp t) { return p.t < t; });
    std::optional<SE2> est;
    if (it != poses.end() && it->t == ref.t) {
      est = it->T_map_vehicle;
    } else if (it != poses.end() && it != poses.begin()) {
      const PoseEstimate& b = *it;
      const PoseEstimate& a = *(it - 1);
      if (b.t - a.t <= options.max_gap_s) est = Interpolate(a.T_map_vehicle, b.T_map_vehicle, (ref.t - a.t) / (b.t - a.t));
    }
    if (!est) {
      out.missing.push_back(ref.t);
      continue;
    }
    PoseError e;
    e.t = ref.t;
    e.reference_position = ref.T_map_vehicle.translation();
    const Eigen::Vector2d d = est->translation() - ref.T_map_vehicle.translation();
    const Eigen::Vector2d along(std::cos(ref.T_map_vehicle.yaw()), std::sin(ref.T_map_vehicle.yaw()));
    e.longitudinal_m = along.dot(d);
    e.lateral_m = along.x() * d.y() - along.y() * d.x();
    e.absolute_m = d.norm();
    e.yaw_rad = WrapAngle(est->yaw() - ref.T_map_vehicle.yaw());
    out.errors.push_back(e);
    lat.push_back(e.lateral_m);
    lon.push_back(e.longitudinal_m);
    abs.push_back(e.absolute_m);
    yaw.push_back(e.yaw_rad);
    if (e.absolute_m > 5.0) ++out.over_5m;
  }
  out.lateral = Stats(lat);
  out.longitudinal = Stats(lon);
  out.absolute = Stats(abs);
  out.yaw = Stats(yaw);
  return out;
}

std::optional<OdometryResiduals> EvaluateOdometry(const std::vector<TruthSample>& reference,
                                                  const std::vector<OdometrySample>& odometry) {
  std::vector<double> rx, ry, rw;
  for (const OdometrySample& o : odometry) {
    if (o.status.has_value() && *o.status == OdometryStatus::kFailed) continue;
    auto it = std::lower_bound(reference.begin(), reference.end(), o.t,
                               [](const TruthSample& s, Timestamp t) { return s.t < t; });
    if (it == reference.end() || it == reference.begin()) continue;
    const TruthSample& b = *it;
    const TruthSample& a = *(it - 1);
    if (!a.vx_mps || !b.vx_mps || !a.yaw_rate_radps || !b.yaw_rate_radps || b.t - a.t > 0.5) continue;
    const double f = (o.t - a.t) / (b.t - a.t);
    auto lerp = [f](double x, double y) { return x + f * (y - x); };
    rx.push_back(o.vx_mps - lerp(*a.vx_mps, *b.vx_mps));
    ry.push_back(o.vy_mps - lerp(a.vy_mps.value_or(0.0), b.vy_mps.value_or(0.0)));
    rw.push_back(o.yaw_rate_radps - lerp(*a.yaw_rate_radps, *b.yaw_rate_radps));
  }
  if (rx.empty()) return std::nullopt;
  auto mean_std = [](const std::vector<double>& v, double* mean, double* sd) {
    double s = 0.0;
    for (double x : v) s += x;
    *mean = s / v.size();
    double q = 0.0;
    for (double x : v) q += (x - *mean) * (x - *mean);
    *sd = v.size() > 1 ? std::sqrt(q / (v.size() - 1)) : 0.0;
  };
  OdometryResiduals r;
  r.count = static_cast<int>(rx.size());
  mean_std(rx, &r.vx_mean_mps, &r.vx_std_mps);
  mean_std(ry, &r.vy_mean_mps, &r.vy_std_mps);
  mean_std(rw, &r.yaw_rate_mean_radps, &r.yaw_rate_std_radps);
  return r;
}

std::vector<Eigen::Vector2d> DeadReckon(const std::vector<OdometrySample>& odometry, const SE2& start,
                                        Timestamp from) {
  std::vector<Eigen::Vector2d> path;
  SE2 T = start;
  path.push_back(T.translation());
  for (size_t i = 0; i + 1 < odometry.size(); ++i) {
    const OdometrySample& o = odometry[i];
    if (odometry[i + 1].t <= from) continue;
    const double t0 = std::max(o.t.seconds, from.seconds);
    const double dt = odometry[i + 1].t.seconds - t0;
    if (dt <= 0.0 || dt > 1.0) continue;
    T = T * SE2::FromTwist(o.vx_mps, o.vy_mps, o.yaw_rate_radps, dt);
    path.push_back(T.translation());
  }
  return path;
}

}  // namespace rl::eval
