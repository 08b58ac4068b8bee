#include "localizer/radar/aggregation.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rl::radar {

MotionStream::MotionStream(std::vector<OdometrySample> samples) {
  for (auto& s : samples) {
    if (s.status == OdometryStatus::kFailed) continue;
    if (!s.t.IsFinite() || !std::isfinite(s.vx_mps) || !std::isfinite(s.vy_mps) ||
        !std::isfinite(s.yaw_rate_radps)) {
      continue;
    }
    samples_.push_back(s);
  }
  std::stable_sort(samples_.begin(), samples_.end(),
                   [](const OdometrySample& a, const OdometrySample& b) { return a.t < b.t; });
}

MotionStream MotionStream::FromTruth(const std::vector<TruthSample>& truth) {
  std::vector<OdometrySample> out;
  for (size_t i = 0; i < truth.size(); ++i) {
    const TruthSample& s = truth[i];
    OdometrySample o;
    o.t = s.t;
    if (s.vx_mps && s.yaw_rate_radps) {
      o.vx_mps = *s.vx_mps;
      o.vy_mps = s.vy_mps.value_or(0.0);
      o.yaw_rate_radps = *s.yaw_rate_radps;
    } else {
      // Finite difference to the neighbour (forward, backward at the last row).
      const size_t a = i + 1 < truth.size() ? i : (i > 0 ? i - 1 : i);
      const size_t b = a + 1 < truth.size() ? a + 1 : a;
      const double dt = truth[b].t - truth[a].t;
      if (b == a || dt <= 0.0) continue;
      const SE2 delta = truth[a].T_map_vehicle.Inverse() * truth[b].T_map_vehicle;
      o.vx_mps = delta.x() / dt;
      o.vy_mps = delta.y() / dt;
      o.yaw_rate_radps = delta.yaw() / dt;
    }
    out.push_back(o);
  }
  return MotionStream(std::move(out));
}

bool MotionStream::Covers(Timestamp t, double tolerance_s) const {
  if (samples_.empty()) return false;
  return t.seconds >= samples_.front().t.seconds - tolerance_s &&
         t.seconds <= samples_.back().t.seconds + tolerance_s;
}

Twist MotionStream::At(Timestamp t) const {
  RL_CHECK(!samples_.empty());
  auto twist = [](const OdometrySample& s) { return Twist{s.vx_mps, s.vy_mps, s.yaw_rate_radps}; };
  if (t <= samples_.front().t) return twist(samples_.front());
  if (t >= samples_.back().t) return twist(samples_.back());
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](Timestamp v, const OdometrySample& s) { return v < s.t; });
  const OdometrySample& b = *it;
  const OdometrySample& a = *(it - 1);
  const double span = b.t - a.t;
  const double f = span > 0.0 ? (t - a.t) / span : 0.0;
  return Twist{a.vx_mps + f * (b.vx_mps - a.vx_mps), a.vy_mps + f * (b.vy_mps - a.vy_mps),
               a.yaw_rate_radps + f * (b.yaw_rate_radps - a.yaw_rate_radps)};
}

SE2 MotionStream::Motion(Timestamp from, Timestamp to) const {
  RL_CHECK(!samples_.empty());
  if (to < from) return Motion(to, from).Inverse();
  SE2 T_from_t = SE2::Identity();
  Timestamp t = from;
  auto it = std::upper_bound(samples_.begin(), samples_.end(), from,
                             [](Timestamp v, const OdometrySample& s) { return v < s.t; });
  while (t < to) {
    const Timestamp next = (it != samples_.end() && it->t < to) ? it->t : to;
    if (it != samples_.end() && it->t < to) ++it;
    const double dt = next - t;
    if (dt > 0.0) {
      const Twist w = At(t + 0.5 * dt);
      T_from_t = T_from_t * SE2::FromTwist(w.vx_mps, w.vy_mps, w.yaw_rate_radps, dt);
    }
    t = next;
  }
  return T_from_t;
}

Status AggregationOptions::Validate() const {
  if (!(window_s > 0.0)) return InvalidArgumentError("aggregation window_s must be > 0");
  if (!(stride_s > 0.0)) return InvalidArgumentError("aggregation stride_s must be > 0");
  if (!(doppler_k_sigma > 0.0)) return InvalidArgumentError("doppler_k_sigma must be > 0");
  if (ego_doppler_sigma_mps < 0.0 || ego_yaw_rate_sigma_radps < 0.0) {
    return InvalidArgumentError("ego-motion sigmas must be >= 0");
  }
  if (min_range_m < 0.0) return InvalidArgumentError("min_range_m must be >= 0");
  if (!(default_sigma_range_m > 0.0 && default_sigma_azimuth_rad > 0.0 &&
        default_sigma_doppler_mps > 0.0)) {
    return InvalidArgumentError("default sensor sigmas must be > 0");
  }
  for (const RadarCorrections& c : corrections) {
    if (!(c.alpha_doppler > 0.0 && c.alpha_azimuth > 0.0 && std::isfinite(c.alpha_doppler) &&
          std::isfinite(c.alpha_azimuth))) {
      return InvalidArgumentError("radar " + std::to_string(c.sensor.value()) + ": scale factors must be finite and > 0");
    }
    if (!(std::abs(c.time_offset_s) <= 10.0)) {
      return InvalidArgumentError("radar " + std::to_string(c.sensor.value()) + ": time_offset_s must be within +-10 s");
    }
  }
  return Status::Ok();
}

std::vector<Eigen::Vector2d> AggregatedWindow::StaticPositions(std::vector<int>* index_in_points) const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(num_static);
  if (index_in_points != nullptr) index_in_points->clear();
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].is_static) continue;
    out.push_back(points[i].p_in_vehicle);
    if (index_in_points != nullptr) index_in_points->push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<Timestamp> WindowEnds(Timestamp first_scan, Timestamp last_scan,
                                  const AggregationOptions& options) {
  std::vector<Timestamp> ends;
  // Integer steps from the first end, so that long drives do not accumulate rounding.
  const Timestamp first_end = first_scan + options.window_s;
  for (int64_t k = 0;; ++k) {
    const Timestamp t = first_end + static_cast<double>(k) * options.stride_s;
    if (t > last_scan + 1e-9) break;
    ends.push_back(t);
  }
  return ends;
}

RadarCorrections CorrectionsOf(SensorId sensor, const AggregationOptions& options) {
  RadarCorrections out;
  out.sensor = sensor;
  for (const RadarCorrections& c : options.corrections) {
    if (c.sensor == sensor) out = c;
  }
  return out;
}

std::vector<RadarScan> ScansOfWindow(const std::vector<RadarScan>& scans, Timestamp t_end,
                                     const AggregationOptions& options) {
  double min_offset_s = 0.0, max_offset_s = 0.0;
  for (const RadarCorrections& c : options.corrections) {
    min_offset_s = std::min(min_offset_s, c.time_offset_s);
    max_offset_s = std::max(max_offset_s, c.time_offset_s);
  }
  // Stamps that any radar's offset can bring into the window, then each scan's own test.
  const auto by_time = [](Timestamp t, const RadarScan& s) { return t < s.t; };
  const auto first = std::upper_bound(scans.begin(), scans.end(), t_end - options.window_s - max_offset_s, by_time);
  const auto last = std::upper_bound(first, scans.end(), t_end - min_offset_s, by_time);
  std::vector<RadarScan> out;
  for (auto it = first; it != last; ++it) {
    const Timestamp t = it->t + CorrectionsOf(it->sensor, options).time_offset_s;
    if (t > t_end - options.window_s && t <= t_end) out.push_back(*it);
  }
  return out;
}

AggregatedWindow AggregateWindow(const std::vector<RadarScan>& scans, const DriveInfo& info,
                                 const MotionStream& motion, Timestamp t_end,
                                 const AggregationOptions& options) {
  RL_CHECK(options.Validate().ok());
  AggregatedWindow window;
  window.t_end = t_end;
  const Timestamp t_begin = t_end - options.window_s;
  for (const RadarScan& scan : scans) {
    const RadarCorrections corrections = CorrectionsOf(scan.sensor, options);
    const Timestamp t_scan = scan.t + corrections.time_offset_s;  // Vehicle clock.
    if (!(t_scan > t_begin && t_scan <= t_end)) continue;
    const SensorInfo* sensor = info.FindSensor(scan.sensor);
    if (sensor == nullptr || sensor->type != SensorType::kRadar) continue;
    if (motion.empty() || !motion.Covers(t_scan, options.motion_tolerance_s) ||
        !motion.Covers(t_end, options.motion_tolerance_s)) {
      window.num_without_motion += static_cast<int>(scan.detections.size());
      continue;
    }
    ++window.num_scans;
    const double sigma_range = sensor->sigma_range_m.value_or(options.default_sigma_range_m);
    const double sigma_azimuth = sensor->sigma_azimuth_rad.value_or(options.default_sigma_azimuth_rad);
    const double sigma_doppler = sensor->sigma_doppler_mps.value_or(options.default_sigma_doppler_mps);
    const SE2& T_vehicle_sensor = sensor->T_vehicle_sensor;

    // Sensor velocity at the scan time, in the sensor frame: v + omega x r_mount, rotated.
    const Twist w = motion.At(t_scan);
    const Eigen::Vector2d v_vehicle(w.vx_mps - w.yaw_rate_radps * T_vehicle_sensor.y(),
                                    w.vy_mps + w.yaw_rate_radps * T_vehicle_sensor.x());
    const Eigen::Vector2d v_sensor = T_vehicle_sensor.rotation().transpose() * v_vehicle;
    // Motion compensation (integrated twist from the scan time to the window end).
    const SE2 T_end_scan = motion.Motion(t_scan, t_end).Inverse();
    const SE2 T_end_sensor = T_end_scan * T_vehicle_sensor;
    const double dt_to_end = t_end - t_scan;

    for (const RadarDetection& d : scan.detections) {
      if (d.range_m < options.min_range_m) {
        ++window.num_too_close;
        continue;
      }
      const double azimuth = corrections.alpha_azimuth * d.azimuth_rad;
      const double doppler = corrections.alpha_doppler * d.doppler_mps;
      const double c = std::cos(azimuth), s = std::sin(azimuth);
      AggregatedPoint p;
      p.sensor = scan.sensor;
      p.t = t_scan;
      p.range_m = d.range_m;
      if (d.rcs_dbsm) p.rcs_dbsm = *d.rcs_dbsm;
      p.p_in_vehicle = T_end_sensor * Eigen::Vector2d(d.range_m * c, d.range_m * s);
      p.sensor_in_vehicle = T_end_sensor.translation();
      // Doppler test: the static-world prediction (drive-log spec) and its uncertainty.
      const double predicted = -(v_sensor.x() * c + v_sensor.y() * s);
      const double slope = v_sensor.x() * s - v_sensor.y() * c;  // d(predicted)/d(azimuth).
      const double sigma = std::sqrt(sigma_doppler * sigma_doppler +
                                     std::pow(sigma_azimuth * slope, 2) +
                                     options.ego_doppler_sigma_mps * options.ego_doppler_sigma_mps);
      p.doppler_residual_mps = doppler - predicted;
      p.doppler_threshold_mps = options.doppler_k_sigma * sigma;
      p.is_static = std::abs(p.doppler_residual_mps) <= p.doppler_threshold_mps;
      // Expected scatter of a static point target: range, azimuth, and compensation error.
      const double compensation_m =
          dt_to_end * std::hypot(options.ego_doppler_sigma_mps, options.ego_yaw_rate_sigma_radps * d.range_m);
      p.position_sigma_m = std::sqrt(sigma_range * sigma_range +
                                     std::pow(d.range_m * sigma_azimuth, 2) +
                                     compensation_m * compensation_m);
      (p.is_static ? window.num_static : window.num_moving) += 1;
      window.points.push_back(p);
    }
  }
  return window;
}

}  // namespace rl::radar
