#include "localizer/eval/localization_eval_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "localizer/eval/svg_text.h"

namespace rl::eval {
namespace {

std::string F(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", v);
  return b;
}

std::string ErrorColor(double e, double max_e) {
  const double f = std::clamp(e / max_e, 0.0, 1.0);
  // Green -> yellow -> red.
  const int r = static_cast<int>(255 * std::min(1.0, 2.0 * f));
  const int g = static_cast<int>(255 * std::min(1.0, 2.0 * (1.0 - f)));
  char b[16];
  std::snprintf(b, sizeof(b), "#%02x%02x30", r, g);
  return b;
}

}  // namespace

std::string ErrorCdfSvg(const LocalizationEval& eval, const std::string& title) {
  const double W = 640, H = 420, L = 60, R = 20, T = 40, B = 50;
  std::vector<std::pair<std::string, std::vector<double>>> curves = {{"absolute", {}}, {"lateral", {}}, {"longitudinal", {}}};
  for (const PoseError& e : eval.errors) {
    curves[0].second.push_back(e.absolute_m);
    curves[1].second.push_back(std::abs(e.lateral_m));
    curves[2].second.push_back(std::abs(e.longitudinal_m));
  }
  double x_max = 0.5;
  for (auto& c : curves) {
    std::sort(c.second.begin(), c.second.end());
    if (!c.second.empty()) x_max = std::max(x_max, AbsPercentile(c.second, 0.99) * 1.1);
  }
  x_max = std::min(x_max, std::max(2.0, x_max));
  auto X = [&](double v) { return L + (W - L - R) * std::min(v, x_max) / x_max; };
  auto Y = [&](double p) { return H - B - (H - T - B) * p; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << SvgEscape(title) << "</text>\n";
  for (int i = 0; i <= 5; ++i) {
    const double p = i / 5.0, v = x_max * i / 5.0;
    s << "<line x1=\"" << L << "\" y1=\"" << F(Y(p)) << "\" x2=\"" << W - R << "\" y2=\"" << F(Y(p)) << "\" stroke=\"#ddd\"/>\n";
    s << "<text x=\"" << L - 6 << "\" y=\"" << F(Y(p) + 4) << "\" text-anchor=\"end\">" << F(p) << "</text>\n";
    s << "<text x=\"" << F(X(v)) << "\" y=\"" << H - B + 18 << "\" text-anchor=\"middle\">" << F(v) << "</text>\n";
  }
  for (double p : {0.682, 0.954}) {
    s << "<line x1=\"" << L << "\" y1=\"" << F(Y(p)) << "\" x2=\"" << W - R << "\" y2=\"" << F(Y(p))
      << "\" stroke=\"#999\" stroke-dasharray=\"4,3\"/>\n";
  }
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">error (m)</text>\n";
  s << "<text x=\"16\" y=\"" << (T + H - B) / 2 << "\" transform=\"rotate(-90 16 " << (T + H - B) / 2
    << ")\" text-anchor=\"middle\">fraction of reference times</text>\n";
  const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c"};
  for (size_t c = 0; c < curves.size(); ++c) {
    const auto& v = curves[c].second;
    if (v.empty()) continue;
    s << "<polyline fill=\"none\" stroke=\"" << colors[c] << "\" stroke-width=\"2\" points=\"";
    s << F(X(0)) << "," << F(Y(0)) << " ";
    const size_t step = std::max<size_t>(1, v.size() / 800);
    for (size_t i = 0; i < v.size(); i += step) s << F(X(v[i])) << "," << F(Y((i + 1.0) / v.size())) << " ";
    s << F(X(v.back())) << "," << F(Y(1.0)) << "\"/>\n";
    s << "<text x=\"" << W - R - 150 << "\" y=\"" << H - B - 60 + 16 * c << "\" fill=\"" << colors[c] << "\">"
      << curves[c].first << " 1s " << F(AbsPercentile(v, 0.682)) << " / 2s " << F(AbsPercentile(v, 0.954))
      << " m</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string ErrorPathSvg(const LocalizationEval& eval, const std::vector<Eigen::Vector2d>& estimate,
                         const std::vector<Eigen::Vector2d>& odometry, const std::string& title,
                         double max_color_error_m) {
  Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  auto grow = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& e : eval.errors) grow(e.reference_position);
  for (const auto& p : estimate) grow(p);
  if (eval.errors.empty() && estimate.empty()) {
    lo = Eigen::Vector2d(0, 0);
    hi = Eigen::Vector2d(1, 1);
  }
  const Eigen::Vector2d pad = 0.05 * (hi - lo) + Eigen::Vector2d(5, 5);
  lo -= pad;
  hi += pad;
  const double W = 800, T = 40;
  const double scale = (W - 40) / std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double H = T + 60 + scale * (hi.y() - lo.y());
  auto X = [&](const Eigen::Vector2d& p) { return 20 + scale * (p.x() - lo.x()); };
  auto Y = [&](const Eigen::Vector2d& p) { return T + scale * (hi.y() - p.y()); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << F(H) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << SvgEscape(title) << "</text>\n";
  auto polyline = [&](const std::vector<Eigen::Vector2d>& pts, const char* color, double width) {
    if (pts.size() < 2) return;
    s << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"" << width << "\" points=\"";
    const size_t step = std::max<size_t>(1, pts.size() / 5000);
    for (size_t i = 0; i < pts.size(); i += step) s << F(X(pts[i])) << "," << F(Y(pts[i])) << " ";
    s << "\"/>\n";
  };
  polyline(odometry, "#1f77b4", 1.5);
  polyline(estimate, "#888888", 0.8);
  const size_t step = std::max<size_t>(1, eval.errors.size() / 6000);
  for (size_t i = 0; i < eval.errors.size(); i += step) {
    const PoseError& e = eval.errors[i];
    s << "<circle cx=\"" << F(X(e.reference_position)) << "\" cy=\"" << F(Y(e.reference_position))
      << "\" r=\"2\" fill=\"" << ErrorColor(e.absolute_m, max_color_error_m) << "\"/>\n";
  }
  // Legend and scale bar.
  const double ly = H - 30;
  for (int i = 0; i <= 10; ++i) {
    s << "<rect x=\"" << 20 + 14 * i << "\" y=\"" << F(ly) << "\" width=\"14\" height=\"10\" fill=\""
      << ErrorColor(max_color_error_m * i / 10.0, max_color_error_m) << "\"/>\n";
  }
  s << "<text x=\"20\" y=\"" << F(ly + 24) << "\">abs. error 0 .. " << F(max_color_error_m)
    << " m; blue: radar odometry; grey: estimate</text>\n";
  const double bar_m = std::pow(10.0, std::floor(std::log10((hi.x() - lo.x()) / 4.0)));
  s << "<line x1=\"" << W - 20 - scale * bar_m << "\" y1=\"" << F(ly + 5) << "\" x2=\"" << W - 20 << "\" y2=\"" << F(ly + 5)
    << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
  s << "<text x=\"" << W - 20 << "\" y=\"" << F(ly + 20) << "\" text-anchor=\"end\">" << F(bar_m) << " m</text>\n";
  s << "</svg>\n";
  return s.str();
}

}  // namespace rl::eval
