#include "localizer/sim/realism.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/se2.h"
#include "common/statistics.h"
#include "localizer/sim/spatial_index.h"

namespace rl::sim {
namespace {

double RobustStd(const std::vector<double>& v) {
  const double m = Median(v);
  std::vector<double> dev;
  dev.reserve(v.size());
  for (double x : v) dev.push_back(std::abs(x - m));
  return 1.4826 * Median(dev);
}

// Reference motion at t by linear interpolation of the truth.
struct Motion {
  SE2 pose;
  double vx = 0.0, vy = 0.0, w = 0.0;
};

Motion MotionAt(const std::vector<TruthSample>& truth, double t) {
  auto it = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const TruthSample& s, double x) { return s.t.seconds < x; });
  if (it == truth.begin()) it = truth.begin() + 1;
  if (it == truth.end()) it = truth.end() - 1;
  const TruthSample& a = *(it - 1);
  const TruthSample& b = *it;
  const double span = b.t.seconds - a.t.seconds;
  const double f = span > 0 ? std::clamp((t - a.t.seconds) / span, 0.0, 1.0) : 0.0;
  auto lerp = [f](std::optional<double> x, std::optional<double> y) {
    return x.value_or(0.0) + f * (y.value_or(0.0) - x.value_or(0.0));
  };
  return {Interpolate(a.T_map_vehicle, b.T_map_vehicle, f), lerp(a.vx_mps, b.vx_mps), lerp(a.vy_mps, b.vy_mps),
          lerp(a.yaw_rate_radps, b.yaw_rate_radps)};
}

}  // namespace

std::vector<std::vector<int>> Dbscan(const std::vector<Eigen::Vector2d>& points, double eps_m, int min_points) {
  PointGrid grid(eps_m);
  grid.Build(points);
  std::vector<int> label(points.size(), -2);  // -2 unvisited, -1 noise.
  std::vector<std::vector<int>> clusters;
  std::vector<int> near, inner;
  for (size_t i = 0; i < points.size(); ++i) {
    if (label[i] != -2) continue;
    grid.Query(points[i], eps_m, &near);
    if (static_cast<int>(near.size()) < min_points) {
      label[i] = -1;
      continue;
    }
    const int c = static_cast<int>(clusters.size());
    clusters.emplace_back();
    std::vector<int> queue(near.begin(), near.end());
    label[i] = c;
    clusters[c].push_back(static_cast<int>(i));
    for (size_t q = 0; q < queue.size(); ++q) {
      const int j = queue[q];
      if (label[j] == -1) {
        label[j] = c;
        clusters[c].push_back(j);
      }
      if (label[j] != -2) continue;
      label[j] = c;
      clusters[c].push_back(j);
      grid.Query(points[j], eps_m, &inner);
      if (static_cast<int>(inner.size()) >= min_points) queue.insert(queue.end(), inner.begin(), inner.end());
    }
  }
  return clusters;
}

RealismStats ComputeRealism(const std::string& name, const DriveInfo& info, const std::vector<RadarScan>& scans,
                            const std::vector<TruthSample>& truth, const RealismOptions& o) {
  RealismStats st;
  st.name = name;
  const int nr = static_cast<int>(std::ceil(o.max_range_m / o.range_bin_m));
  const int na = static_cast<int>(std::ceil(2.0 * o.max_azimuth_rad / o.azimuth_bin_rad));
  st.range_histogram.assign(nr, 0.0);
  st.azimuth_histogram.assign(na, 0.0);
  if (scans.empty() || truth.size() < 2) return st;
  std::map<int, SensorRealism> per;
  std::map<int, std::vector<double>> residuals;
  std::map<int, std::pair<double, double>> span;
  long labelled = 0, labelled_static = 0, outliers = 0, static_count = 0;
  std::vector<double> ranges;
  double speed_sum = 0.0;
  for (const auto& scan : scans) {
    const int id = scan.sensor.value();
    const SensorInfo* sensor = info.FindSensor(scan.sensor);
    if (sensor == nullptr) continue;
    SensorRealism& sr = per[id];
    sr.sensor = scan.sensor;
    ++sr.scans;
    sr.detections_per_scan += static_cast<double>(scan.detections.size());
    auto& sp = span.try_emplace(id, scan.t.seconds, scan.t.seconds).first->second;
    sp.first = std::min(sp.first, scan.t.seconds);
    sp.second = std::max(sp.second, scan.t.seconds);
    const Motion m = MotionAt(truth, scan.t.seconds);
    speed_sum += std::abs(m.vx);
    const SE2& mount = sensor->T_vehicle_sensor;
    const Eigen::Vector2d v = Rotation2(-mount.yaw()) * Eigen::Vector2d(m.vx - m.w * mount.y(), m.vy + m.w * mount.x());
    for (const auto& d : scan.detections) {
      ++st.detections;
      ranges.push_back(d.range_m);
      const int rb = static_cast<int>(d.range_m / o.range_bin_m);
      if (rb >= 0 && rb < nr) st.range_histogram[rb] += 1.0;
      const int ab = static_cast<int>((d.azimuth_rad + o.max_azimuth_rad) / o.azimuth_bin_rad);
      if (ab >= 0 && ab < na) st.azimuth_histogram[ab] += 1.0;
      if (d.label == RadarDetection::Label::kUnknown) continue;
      ++labelled;
      if (d.label != RadarDetection::Label::kStatic) continue;
      ++labelled_static;
      if (std::abs(m.vx) < o.min_speed_mps) continue;
      const double r = d.doppler_mps + v.x() * std::cos(d.azimuth_rad) + v.y() * std::sin(d.azimuth_rad);
      residuals[id].push_back(r);
      ++static_count;
      outliers += std::abs(r) > 0.5 ? 1 : 0;
    }
  }
  st.scans = static_cast<int>(scans.size());
  st.sensors = static_cast<int>(per.size());
  st.duration_s = truth.back().t.seconds - truth.front().t.seconds;
  st.mean_speed_mps = speed_sum / scans.size();
  st.detections_per_scan = static_cast<double>(st.detections) / scans.size();
  st.static_fraction = labelled > 0 ? static_cast<double>(labelled_static) / labelled : 0.0;
  st.residual_outlier_fraction = static_count > 0 ? static_cast<double>(outliers) / static_count : 0.0;
  st.range_median_m = Median(ranges);
  for (auto& h : st.range_histogram) h /= std::max<long>(1, st.detections);
  for (auto& h : st.azimuth_histogram) h /= std::max<long>(1, st.detections);
  std::vector<double> sensor_spreads;
  for (auto& [id, sr] : per) {
    sr.detections_per_scan /= std::max(1, sr.scans);
    const auto& sp = span[id];
    sr.scan_rate_hz = sp.second > sp.first ? (sr.scans - 1) / (sp.second - sp.first) : 0.0;
    sr.residual_count = static_cast<int>(residuals[id].size());
    sr.residual_median_mps = Median(residuals[id]);
    sr.residual_robust_std_mps = RobustStd(residuals[id]);
    if (sr.residual_count > 50) sensor_spreads.push_back(sr.residual_robust_std_mps);
    st.per_sensor.push_back(sr);
  }
  st.residual_robust_std_mps = Median(sensor_spreads);

  // Points per pole-like cluster: static detections of 400 ms windows in the map frame.
  const double t0 = scans.front().t.seconds, t1 = scans.back().t.seconds;
  const int windows = std::max(1, static_cast<int>((t1 - t0) / o.window_s));
  const int stride = std::max(1, windows / o.max_windows);
  std::vector<double> sizes;
  int used_windows = 0, pole_clusters = 0;
  size_t cursor = 0;
  for (int wi = 0; wi < windows; wi += stride) {
    const double ws = t0 + wi * o.window_s, we = ws + o.window_s;
    while (cursor < scans.size() && scans[cursor].t.seconds < ws) ++cursor;
    std::vector<Eigen::Vector2d> pts;
    for (size_t k = cursor; k < scans.size() && scans[k].t.seconds < we; ++k) {
      const SensorInfo* sensor = info.FindSensor(scans[k].sensor);
      if (sensor == nullptr) continue;
      const Motion m = MotionAt(truth, scans[k].t.seconds);
      const SE2 T_map_sensor = m.pose * sensor->T_vehicle_sensor;
      const SE2& mount = sensor->T_vehicle_sensor;
      const Eigen::Vector2d v = Rotation2(-mount.yaw()) * Eigen::Vector2d(m.vx - m.w * mount.y(), m.vy + m.w * mount.x());
      for (const auto& d : scans[k].detections) {
        const double r = d.doppler_mps + v.x() * std::cos(d.azimuth_rad) + v.y() * std::sin(d.azimuth_rad);
        if (std::abs(r) > o.static_residual_mps) continue;
        pts.push_back(T_map_sensor * Eigen::Vector2d(d.range_m * std::cos(d.azimuth_rad), d.range_m * std::sin(d.azimuth_rad)));
      }
    }
    if (pts.empty()) continue;
    ++used_windows;
    for (const auto& c : Dbscan(pts, o.cluster_eps_m, o.cluster_min_points)) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (int i : c) mean += pts[i];
      mean /= static_cast<double>(c.size());
      double extent = 0.0;
      for (int i : c) extent = std::max(extent, (pts[i] - mean).norm());
      if (extent > o.pole_max_extent_m) continue;
      sizes.push_back(static_cast<double>(c.size()));
      ++pole_clusters;
    }
  }
  st.points_per_pole_cluster = Median(sizes);
  st.pole_clusters_per_window = used_windows > 0 ? static_cast<double>(pole_clusters) / used_windows : 0.0;
  return st;
}

}  // namespace rl::sim
