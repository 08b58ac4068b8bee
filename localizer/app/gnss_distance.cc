#include "localizer/app/gnss_distance.h"

#include <algorithm>
#include <cmath>

namespace rl::app {
namespace {

// Percentile by linear interpolation between order statistics (sorted input).
double Percentile(const std::vector<double>& sorted, double fraction) {
  if (sorted.empty()) return 0.0;
  const double pos = fraction * (sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - lo) * (sorted[hi] - sorted[lo]);
}

GnssDistanceStats Stats(const std::vector<double>& d, const std::vector<Timestamp>& t) {
  GnssDistanceStats s;
  s.count = static_cast<int>(d.size());
  if (d.empty()) return s;
  const auto max_it = std::max_element(d.begin(), d.end());
  s.max_m = *max_it;
  s.max_at_s = t[max_it - d.begin()].seconds;
  std::vector<double> sorted = d;
  std::sort(sorted.begin(), sorted.end());
  s.median_m = Percentile(sorted, 0.5);
  s.p68_m = Percentile(sorted, 0.682);
  s.p95_m = Percentile(sorted, 0.954);
  return s;
}

}  // namespace

bool IsGnssSpike(const std::vector<GnssFixInMap>& fixes, size_t k, const GnssDistanceOptions& options) {
  if (k == 0 || k + 1 >= fixes.size()) return false;
  const GnssFixInMap &a = fixes[k - 1], &f = fixes[k], &b = fixes[k + 1];
  const double before_s = f.t.seconds - a.t.seconds, after_s = b.t.seconds - f.t.seconds;
  if (!(before_s > 0.0) || !(after_s > 0.0) || before_s > options.spike_max_neighbour_gap_s ||
      after_s > options.spike_max_neighbour_gap_s) {
    return false;
  }
  const Eigen::Vector2d on_chord = a.position_m + (before_s / (before_s + after_s)) * (b.position_m - a.position_m);
  const double allowed_m = options.spike_min_m + 0.5 * options.spike_max_accel_mps2 * before_s * after_s;
  // Far from both neighbours as well: a good fix next to a spike has a bent chord but lies
  // near its other neighbour.
  return (f.position_m - on_chord).norm() > allowed_m && (f.position_m - a.position_m).norm() > allowed_m &&
         (f.position_m - b.position_m).norm() > allowed_m;
}

GnssDistance EvaluateGnssDistance(const std::vector<TimedPose>& trajectory, const std::vector<GnssFixInMap>& fixes,
                                  const GnssDistanceOptions& options) {
  GnssDistance out;
  std::vector<double> clean_d;
  std::vector<Timestamp> clean_t;
  for (size_t k = 0; k < fixes.size(); ++k) {
    const double t = fixes[k].t.seconds;
    const auto it = std::upper_bound(trajectory.begin(), trajectory.end(), t,
                                     [](double x, const TimedPose& p) { return x < p.t.seconds; });
    if (it == trajectory.begin() || (it == trajectory.end() && t > trajectory.back().t.seconds)) continue;  // Outside.
    const TimedPose& p0 = *(it - 1);
    const TimedPose& p1 = it == trajectory.end() ? trajectory.back() : *it;
    const double span_s = p1.t.seconds - p0.t.seconds;
    if (span_s > options.max_pose_gap_s) continue;
    const SE2 T_map_vehicle =
        Interpolate(p0.T_map_vehicle, p1.T_map_vehicle, span_s > 0.0 ? (t - p0.t.seconds) / span_s : 0.0);
    const double d = (T_map_vehicle * options.antenna_in_vehicle_m - fixes[k].position_m).norm();
    out.distance_m.push_back(d);
    out.times.push_back(fixes[k].t);
    if (IsGnssSpike(fixes, k, options)) {
      out.spikes.push_back(fixes[k].t);
    } else {
      clean_d.push_back(d);
      clean_t.push_back(fixes[k].t);
    }
  }
  out.all = Stats(out.distance_m, out.times);
  out.without_spikes = Stats(clean_d, clean_t);
  return out;
}

}  // namespace rl::app
