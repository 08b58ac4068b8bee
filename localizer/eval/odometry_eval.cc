#include "localizer/eval/odometry_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

namespace rl::eval {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

ResidualStats Stats(std::vector<double> r) {
  ResidualStats s;
  s.count = static_cast<int>(r.size());
  if (r.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (double v : r) {
    sum += v;
    sq += v * v;
  }
  s.mean = sum / r.size();
  s.rms = std::sqrt(sq / r.size());
  double var = 0.0;
  for (double v : r) var += (v - s.mean) * (v - s.mean);
  s.std = r.size() > 1 ? std::sqrt(var / (r.size() - 1)) : 0.0;
  for (double& v : r) v = std::abs(v);
  const size_t k = std::min(r.size() - 1, static_cast<size_t>(0.95 * r.size()));
  std::nth_element(r.begin(), r.begin() + k, r.end());
  s.p95_abs = r[k];
  return s;
}

json::Value StatsToJson(const ResidualStats& s) {
  json::Value v = json::Value::MakeObject();
  v["count"] = s.count;
  v["mean"] = s.mean;
  v["std"] = s.std;
  v["rms"] = s.rms;
  v["p95_abs"] = s.p95_abs;
  return v;
}

}  // namespace

std::optional<Eigen::Vector3d> InterpolateTruthMotion(const std::vector<TruthSample>& truth,
                                                      Timestamp t) {
  if (truth.empty() || t < truth.front().t || t > truth.back().t) return std::nullopt;
  auto it = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const TruthSample& s, Timestamp v) { return s.t < v; });
  if (it == truth.end()) return std::nullopt;
  auto motion = [](const TruthSample& s) -> std::optional<Eigen::Vector3d> {
    if (!s.vx_mps || !s.yaw_rate_radps) return std::nullopt;
    return Eigen::Vector3d(*s.yaw_rate_radps, *s.vx_mps, s.vy_mps.value_or(0.0));
  };
  const auto b = motion(*it);
  if (it == truth.begin() || it->t == t) return b;
  const auto a = motion(*(it - 1));
  if (!a || !b) return std::nullopt;
  const double span = it->t - (it - 1)->t;
  const double f = span > 0.0 ? (t - (it - 1)->t) / span : 0.0;
  return Eigen::Vector3d(*a + f * (*b - *a));
}

std::optional<Eigen::Vector3d> InterpolateOdometry(const std::vector<OdometrySample>& odometry,
                                                   Timestamp t) {
  auto it = std::lower_bound(odometry.begin(), odometry.end(), t,
                             [](const OdometrySample& a, Timestamp v) { return a.t < v; });
  if (it == odometry.begin() || it == odometry.end()) return std::nullopt;
  const OdometrySample& a = *(it - 1);
  const OdometrySample& b = *it;
  if (a.status != OdometryStatus::kOk || b.status != OdometryStatus::kOk) return std::nullopt;
  const double f = (t - a.t) / std::max(1e-9, b.t - a.t);
  return Eigen::Vector3d(a.yaw_rate_radps + f * (b.yaw_rate_radps - a.yaw_rate_radps),
                         a.vx_mps + f * (b.vx_mps - a.vx_mps), a.vy_mps + f * (b.vy_mps - a.vy_mps));
}

OdometryEvaluation EvaluateOdometry(const std::vector<OdometrySample>& odometry,
                                    const std::vector<TruthSample>& truth) {
  OdometryEvaluation e;
  std::vector<double> rvx, rvy, rw, rvx_ok, rw_ok;
  for (const auto& o : odometry) {
    ++e.cycles;
    const OdometryStatus st = o.status.value_or(OdometryStatus::kOk);
    if (st == OdometryStatus::kFailed) {
      ++e.failed;
      continue;
    }
    (st == OdometryStatus::kOk ? e.ok : e.predicted)++;
    const auto ref = InterpolateTruthMotion(truth, o.t);
    if (!ref) {
      ++e.outside_truth;
      continue;
    }
    rvx.push_back(o.vx_mps - (*ref)[1]);
    rvy.push_back(o.vy_mps - (*ref)[2]);
    rw.push_back((o.yaw_rate_radps - (*ref)[0]) * kRadToDeg);
    if (st == OdometryStatus::kOk) {
      rvx_ok.push_back(rvx.back());
      rw_ok.push_back(rw.back());
    }
  }
  e.vx_mps = Stats(rvx);
  e.vy_mps = Stats(rvy);
  e.yaw_rate_degps = Stats(rw);
  e.vx_ok_mps = Stats(rvx_ok);
  e.yaw_rate_ok_degps = Stats(rw_ok);
  return e;
}

json::Value OdometryEvaluationToJson(const OdometryEvaluation& e) {
  json::Value v = json::Value::MakeObject();
  v["cycles"] = e.cycles;
  v["ok"] = e.ok;
  v["predicted"] = e.predicted;
  v["failed"] = e.failed;
  v["outside_truth"] = e.outside_truth;
  v["truth_interpolation"] = "linear in time between the two truth samples around each cycle";
  v["residual_vx_mps"] = StatsToJson(e.vx_mps);
  v["residual_vy_mps"] = StatsToJson(e.vy_mps);
  v["residual_yaw_rate_degps"] = StatsToJson(e.yaw_rate_degps);
  v["residual_vx_ok_only_mps"] = StatsToJson(e.vx_ok_mps);
  v["residual_yaw_rate_ok_only_degps"] = StatsToJson(e.yaw_rate_ok_degps);
  return v;
}

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

}  // namespace

std::string OdometryPlotSvg(const std::vector<OdometrySample>& odometry,
                            const std::vector<RawOdometrySample>& raw,
                            const std::vector<TruthSample>& truth, const std::string& title) {
  const double width = 900, panel_h = 220, left = 70, right = 20, top = 40, gap = 40;
  const double height = top + 3 * panel_h + 2 * gap + 40;
  double t0 = 1e300, t1 = -1e300;
  for (const auto& o : odometry) {
    t0 = std::min(t0, o.t.seconds);
    t1 = std::max(t1, o.t.seconds);
  }
  if (!(t1 > t0)) {
    t0 = 0.0;
    t1 = 1.0;
  }
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(width) +
                    "\" height=\"" + Num(height) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + Num(width / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"15\">" +
         title + "</text>\n";
  struct Panel {
    const char* label;
    int index;
    double scale;
  };
  const Panel panels[3] = {{"yaw rate (deg/s)", 0, kRadToDeg}, {"v_x (m/s)", 1, 1.0},
                           {"v_y (m/s)", 2, 1.0}};
  for (int p = 0; p < 3; ++p) {
    const double y_top = top + p * (panel_h + gap);
    const int k = panels[p].index;
    const double sc = panels[p].scale;
    // Value range from truth and filtered output (raw outliers may leave the panel: clipped).
    double lo = 1e300, hi = -1e300;
    auto widen = [&](double v) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    };
    for (const auto& o : odometry) {
      if (o.status == OdometryStatus::kFailed) continue;
      widen(sc * (k == 0 ? o.yaw_rate_radps : k == 1 ? o.vx_mps : o.vy_mps));
    }
    for (const auto& s : truth) {
      if (s.t.seconds < t0 || s.t.seconds > t1) continue;
      const auto m = InterpolateTruthMotion(truth, s.t);
      if (m) widen(sc * (*m)[k]);
    }
    if (!(hi > lo)) {
      lo -= 1.0;
      hi += 1.0;
    }
    const double pad = 0.1 * (hi - lo);
    lo -= pad;
    hi += pad;
    auto X = [&](double t) { return left + (t - t0) / (t1 - t0) * (width - left - right); };
    auto Y = [&](double v) {
      v = std::clamp(v, lo, hi);
      return y_top + panel_h - (v - lo) / (hi - lo) * panel_h;
    };
    svg += "<rect x=\"" + Num(left) + "\" y=\"" + Num(y_top) + "\" width=\"" +
           Num(width - left - right) + "\" height=\"" + Num(panel_h) +
           "\" fill=\"none\" stroke=\"#888\"/>\n";
    svg += "<text x=\"" + Num(left - 8) + "\" y=\"" + Num(y_top + 12) + "\" text-anchor=\"end\">" +
           Num(hi) + "</text>\n";
    svg += "<text x=\"" + Num(left - 8) + "\" y=\"" + Num(y_top + panel_h) +
           "\" text-anchor=\"end\">" + Num(lo) + "</text>\n";
    svg += "<text x=\"" + Num(left + 6) + "\" y=\"" + Num(y_top + 14) + "\">" + panels[p].label +
           "</text>\n";
    auto polyline = [&](const std::vector<std::pair<double, double>>& pts, const char* color,
                        double w) {
      if (pts.empty()) return;
      svg += "<polyline fill=\"none\" stroke=\"" + std::string(color) + "\" stroke-width=\"" +
             Num(w) + "\" points=\"";
      for (const auto& [t, v] : pts) svg += Num(X(t)) + "," + Num(Y(v)) + " ";
      svg += "\"/>\n";
    };
    std::vector<std::pair<double, double>> pts;
    for (const auto& s : truth) {
      if (s.t.seconds < t0 || s.t.seconds > t1) continue;
      const auto m = InterpolateTruthMotion(truth, s.t);
      if (m) pts.push_back({s.t.seconds, sc * (*m)[k]});
    }
    polyline(pts, "#222", 2.0);
    pts.clear();
    for (const auto& r : raw) {
      if (r.valid) pts.push_back({r.t.seconds, sc * r.motion[k]});
    }
    polyline(pts, "#e08020", 1.0);
    pts.clear();
    for (const auto& o : odometry) {
      if (o.status == OdometryStatus::kFailed) continue;
      pts.push_back({o.t.seconds, sc * (k == 0 ? o.yaw_rate_radps : k == 1 ? o.vx_mps : o.vy_mps)});
    }
    polyline(pts, "#1060d0", 1.5);
    for (const auto& o : odometry) {
      const double v = sc * (k == 0 ? o.yaw_rate_radps : k == 1 ? o.vx_mps : o.vy_mps);
      if (o.status == OdometryStatus::kPredicted) {
        svg += "<circle cx=\"" + Num(X(o.t.seconds)) + "\" cy=\"" + Num(Y(v)) +
               "\" r=\"3.5\" fill=\"none\" stroke=\"#d02020\" stroke-width=\"1.5\"/>\n";
      } else if (o.status == OdometryStatus::kFailed) {
        svg += "<line x1=\"" + Num(X(o.t.seconds)) + "\" x2=\"" + Num(X(o.t.seconds)) + "\" y1=\"" +
               Num(y_top) + "\" y2=\"" + Num(y_top + panel_h) + "\" stroke=\"#d02020\" opacity=\"0.3\"/>\n";
      }
    }
  }
  const double ly = height - 15;
  svg += "<text x=\"" + Num(left) + "\" y=\"" + Num(ly) + "\">time (s) " + Num(t0) + " .. " +
         Num(t1) + "</text>\n";
  auto legend = [&](double x, const char* color, const char* text) {
    svg += "<line x1=\"" + Num(x) + "\" x2=\"" + Num(x + 25) + "\" y1=\"" + Num(ly - 4) + "\" y2=\"" +
           Num(ly - 4) + "\" stroke=\"" + color + "\" stroke-width=\"2\"/>\n";
    svg += "<text x=\"" + Num(x + 30) + "\" y=\"" + Num(ly) + "\">" + text + "</text>\n";
  };
  legend(260, "#222", "reference");
  legend(370, "#e08020", "radar raw");
  legend(480, "#1060d0", "radar filtered");
  svg += "<circle cx=\"" + Num(612) + "\" cy=\"" + Num(ly - 4) +
         "\" r=\"3.5\" fill=\"none\" stroke=\"#d02020\" stroke-width=\"1.5\"/>\n";
  svg += "<text x=\"" + Num(620) + "\" y=\"" + Num(ly) + "\">predicted (Step 4a)</text>\n";
  svg += "</svg>\n";
  return svg;
}

}  // namespace rl::eval
