#include "localizer/app/trajectory_drift.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "localizer/eval/svg_text.h"

namespace rl::app {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Index of the last sample with time <= t (samples sorted by time); -1 before the first.
template <typename Sample>
int LastAtOrBefore(const std::vector<Sample>& v, double t) {
  const auto it = std::upper_bound(v.begin(), v.end(), t, [](double x, const Sample& s) { return x < s.t.seconds; });
  return static_cast<int>(it - v.begin()) - 1;
}

bool TrajectoryPoseAt(const std::vector<TimedPose>& trajectory, double t, SE2* pose) {
  if (trajectory.empty() || t < trajectory.front().t.seconds || t > trajectory.back().t.seconds) return false;
  const int i = LastAtOrBefore(trajectory, t);
  if (i + 1 >= static_cast<int>(trajectory.size())) {
    *pose = trajectory.back().T_map_vehicle;
    return true;
  }
  const TimedPose& a = trajectory[i];
  const TimedPose& b = trajectory[i + 1];
  const double span = b.t.seconds - a.t.seconds;
  *pose = Interpolate(a.T_map_vehicle, b.T_map_vehicle, span > 0.0 ? (t - a.t.seconds) / span : 0.0);
  return true;
}

std::string F(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", v);
  return b;
}

}  // namespace

bool ReferencePoseAt(const std::vector<TruthSample>& truth, Timestamp t, SE2* T_map_vehicle) {
  if (truth.empty() || t.seconds < truth.front().t.seconds || t.seconds > truth.back().t.seconds) return false;
  const int i = LastAtOrBefore(truth, t.seconds);
  if (i + 1 >= static_cast<int>(truth.size())) {
    *T_map_vehicle = truth.back().T_map_vehicle;
    return true;
  }
  const double span = truth[i + 1].t.seconds - truth[i].t.seconds;
  *T_map_vehicle = Interpolate(truth[i].T_map_vehicle, truth[i + 1].T_map_vehicle,
                               span > 0.0 ? (t.seconds - truth[i].t.seconds) / span : 0.0);
  return true;
}

std::vector<TimedPose> AlignAtStart(const std::vector<TimedPose>& trajectory, const std::vector<TruthSample>& truth) {
  std::vector<TimedPose> out;
  SE2 T_ref_traj;
  bool aligned = false;
  for (const TimedPose& p : trajectory) {
    SE2 reference;
    if (!ReferencePoseAt(truth, p.t, &reference)) continue;
    if (!aligned) {
      T_ref_traj = reference * p.T_map_vehicle.Inverse();
      aligned = true;
    }
    out.push_back({p.t, T_ref_traj * p.T_map_vehicle});
  }
  return out;
}

std::vector<TimedPose> DeadReckonPoses(const std::vector<OdometrySample>& odometry, const SE2& start, Timestamp from,
                                       const DriftOptions& options) {
  std::vector<TimedPose> path = {{from, start}};
  SE2 T = start;
  for (size_t i = 0; i + 1 < odometry.size(); ++i) {
    if (odometry[i + 1].t <= from) continue;
    const double t0 = std::max(odometry[i].t.seconds, from.seconds);
    const double dt_s = odometry[i + 1].t.seconds - t0;
    if (dt_s <= 0.0 || dt_s > options.max_odometry_gap_s) continue;
    const OdometrySample& o = odometry[i];
    T = T * SE2::FromTwist(o.vx_mps, o.vy_mps, o.yaw_rate_radps, dt_s);
    path.push_back({odometry[i + 1].t, T});
  }
  return path;
}

TrajectoryDrift EvaluateDrift(const std::vector<TruthSample>& truth, const std::vector<TimedPose>& trajectory,
                              const DriftOptions& options) {
  TrajectoryDrift d;
  // Reference times inside the trajectory's span, the estimate at each, the distance travelled.
  std::vector<SE2> ref, est;
  std::vector<double> times, along_m;
  for (const TruthSample& r : truth) {
    SE2 e;
    if (!TrajectoryPoseAt(trajectory, r.t.seconds, &e)) continue;
    along_m.push_back(ref.empty() ? 0.0 : along_m.back() + (r.T_map_vehicle.translation() - ref.back().translation()).norm());
    ref.push_back(r.T_map_vehicle);
    est.push_back(e);
    times.push_back(r.t.seconds);
  }
  d.count = static_cast<int>(ref.size());
  if (ref.empty()) return d;
  double sum_sq = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) {
    const double e = (est[i].translation() - ref[i].translation()).norm();
    sum_sq += e * e;
    if (e > d.max_error_m) {
      d.max_error_m = e;
      d.max_error_at_s = times[i];
    }
  }
  d.start_s = times.front();
  d.end_s = times.back();
  d.length_m = along_m.back();
  d.end_error_m = (est.back().translation() - ref.back().translation()).norm();
  d.end_error_pct = d.length_m > 0.0 ? 100.0 * d.end_error_m / d.length_m : 0.0;
  d.end_yaw_error_deg = std::abs(WrapAngle(est.back().yaw() - ref.back().yaw())) * kRadToDeg;
  d.rms_error_m = std::sqrt(sum_sq / ref.size());

  // Relative pose error over segment lengths (start every segment_step_m, two pointers).
  for (double length_m : options.segment_lengths_m) {
    SegmentDrift s;
    s.length_m = length_m;
    double sum_pct = 0.0, sum_yaw = 0.0, next_start_m = 0.0;
    size_t j = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
      if (along_m[i] < next_start_m) continue;
      next_start_m = along_m[i] + options.segment_step_m;
      j = std::max(j, i);
      while (j < ref.size() && along_m[j] - along_m[i] < length_m) ++j;
      if (j >= ref.size()) break;
      const double travelled_m = along_m[j] - along_m[i];
      const SE2 E = (ref[i].Inverse() * ref[j]).Inverse() * (est[i].Inverse() * est[j]);
      const double pct = 100.0 * E.translation().norm() / travelled_m;
      sum_pct += pct;
      sum_yaw += std::abs(E.yaw()) * kRadToDeg / travelled_m;
      s.max_translation_pct = std::max(s.max_translation_pct, pct);
      ++s.count;
    }
    if (s.count > 0) {
      s.mean_translation_pct = sum_pct / s.count;
      s.mean_yaw_degpm = sum_yaw / s.count;
    }
    d.segments.push_back(s);
  }
  return d;
}

std::string PathsSvg(const std::vector<PlotPath>& paths, const std::string& title) {
  const double W = 720, H = 600, margin = 40, legend_h = 22.0 * paths.size();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const PlotPath& p : paths) {
    for (const Eigen::Vector2d& q : p.points_m) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  if (!std::isfinite(lo.x())) lo = hi = Eigen::Vector2d::Zero();
  const double span_m = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
  const double scale = std::min(W - 2 * margin, H - 2 * margin - legend_h) / span_m;  // px per m.
  const Eigen::Vector2d center = 0.5 * (lo + hi);
  auto X = [&](double e) { return W / 2 + scale * (e - center.x()); };
  auto Y = [&](double n) { return margin + legend_h + (H - 2 * margin - legend_h) / 2 - scale * (n - center.y()); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << eval::SvgEscape(title) << "</text>\n";
  // Scale bar: a round length near a fifth of the plot.
  const double bar_m = std::pow(10.0, std::floor(std::log10(span_m / 5.0)));
  s << "<line x1=\"" << margin << "\" y1=\"" << H - 15 << "\" x2=\"" << F(margin + bar_m * scale) << "\" y2=\""
    << H - 15 << "\" stroke=\"black\" stroke-width=\"2\"/>\n<text x=\"" << F(margin + bar_m * scale + 6) << "\" y=\""
    << H - 11 << "\">" << bar_m << " m</text>\n";
  for (size_t k = 0; k < paths.size(); ++k) {
    const PlotPath& p = paths[k];
    const double ly = 40 + 20.0 * k;
    s << "<line x1=\"" << margin << "\" y1=\"" << ly << "\" x2=\"" << margin + 30 << "\" y2=\"" << ly << "\" stroke=\""
      << p.color << "\" stroke-width=\"3\"/>\n<text x=\"" << margin + 38 << "\" y=\"" << ly + 4 << "\">"
      << eval::SvgEscape(p.label) << "</text>\n";
    if (p.points_m.empty()) continue;
    const size_t step = std::max<size_t>(1, p.points_m.size() / 4000);
    if (p.dots) {
      for (size_t i = 0; i < p.points_m.size(); i += step) {
        s << "<circle cx=\"" << F(X(p.points_m[i].x())) << "\" cy=\"" << F(Y(p.points_m[i].y())) << "\" r=\"1.5\" fill=\""
          << p.color << "\"/>\n";
      }
      continue;
    }
    s << "<polyline fill=\"none\" stroke=\"" << p.color << "\" stroke-width=\"1.5\" points=\"";
    for (size_t i = 0; i < p.points_m.size(); i += step) s << F(X(p.points_m[i].x())) << "," << F(Y(p.points_m[i].y())) << " ";
    s << F(X(p.points_m.back().x())) << "," << F(Y(p.points_m.back().y())) << "\"/>\n";
  }
  if (!paths.empty() && !paths.front().points_m.empty()) {
    const Eigen::Vector2d& a = paths.front().points_m.front();
    s << "<circle cx=\"" << F(X(a.x())) << "\" cy=\"" << F(Y(a.y())) << "\" r=\"5\" fill=\"none\" stroke=\"black\"/>\n";
    s << "<text x=\"" << F(X(a.x()) + 8) << "\" y=\"" << F(Y(a.y()) - 6) << "\">start</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace rl::app
