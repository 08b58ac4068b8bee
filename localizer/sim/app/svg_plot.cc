#include "localizer/sim/app/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "localizer/io/drive_info_io.h"

namespace rl::sim {
namespace {

const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

// One panel: x from x0 to x1 (bin centres), y from 0 to y_max; polylines per drive.
std::string Panel(double left, double top, double width, double height, const std::string& title,
                  const std::string& x_label, double x0, double x1, const std::vector<std::vector<double>>& series,
                  const std::vector<double>& x_centres) {
  double y_max = 0.0;
  for (const auto& s : series) {
    for (double v : s) y_max = std::max(y_max, v);
  }
  y_max = std::max(0.05, std::ceil(y_max * 20.0) / 20.0);
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * width; };
  auto py = [&](double y) { return top + height - y / y_max * height; };
  std::string out;
  out += "<text x='" + Num(left + width / 2) + "' y='" + Num(top - 10) + "' text-anchor='middle' font-size='14'>" + title + "</text>\n";
  out += "<rect x='" + Num(left) + "' y='" + Num(top) + "' width='" + Num(width) + "' height='" + Num(height) +
         "' fill='none' stroke='#444'/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double y = y_max * k / 4.0;
    out += "<line x1='" + Num(left) + "' y1='" + Num(py(y)) + "' x2='" + Num(left + width) + "' y2='" + Num(py(y)) +
           "' stroke='#ddd'/>\n";
    out += "<text x='" + Num(left - 6) + "' y='" + Num(py(y) + 4) + "' text-anchor='end' font-size='11'>" + Num(100.0 * y) + "%</text>\n";
  }
  for (int k = 0; k <= 4; ++k) {
    const double x = x0 + (x1 - x0) * k / 4.0;
    out += "<text x='" + Num(px(x)) + "' y='" + Num(top + height + 16) + "' text-anchor='middle' font-size='11'>" + Num(x) + "</text>\n";
  }
  out += "<text x='" + Num(left + width / 2) + "' y='" + Num(top + height + 34) + "' text-anchor='middle' font-size='12'>" + x_label + "</text>\n";
  for (size_t s = 0; s < series.size(); ++s) {
    std::string pts;
    for (size_t k = 0; k < series[s].size(); ++k) pts += Num(px(x_centres[k])) + "," + Num(py(series[s][k])) + " ";
    out += "<polyline fill='none' stroke-width='" + std::string(s == 0 ? "3" : "2") + "' stroke='" + kColours[s % 5] +
           "' points='" + pts + "'/>\n";
  }
  return out;
}

}  // namespace

std::string ComparisonSvg(const std::vector<RealismStats>& stats, const RealismOptions& o) {
  const double w = 900, h = 380;
  std::string out = "<svg xmlns='http://www.w3.org/2000/svg' width='900' height='380' viewBox='0 0 900 380' font-family='sans-serif'>\n";
  out += "<rect width='" + Num(w) + "' height='" + Num(h) + "' fill='white'/>\n";
  std::vector<std::vector<double>> range, azimuth;
  for (const auto& s : stats) {
    range.push_back(s.range_histogram);
    azimuth.push_back(s.azimuth_histogram);
  }
  std::vector<double> rc, ac;
  for (size_t k = 0; k < (stats.empty() ? 0 : stats[0].range_histogram.size()); ++k) rc.push_back((k + 0.5) * o.range_bin_m);
  for (size_t k = 0; k < (stats.empty() ? 0 : stats[0].azimuth_histogram.size()); ++k) {
    ac.push_back((-o.max_azimuth_rad + (k + 0.5) * o.azimuth_bin_rad) * 180.0 / M_PI);
  }
  out += Panel(70, 50, 330, 230, "Range histogram (share of detections)", "range (m)", 0.0, o.max_range_m, range, rc);
  out += Panel(520, 50, 330, 230, "Azimuth histogram (share of detections)", "azimuth (deg)", -o.max_azimuth_rad * 180.0 / M_PI,
               o.max_azimuth_rad * 180.0 / M_PI, azimuth, ac);
  for (size_t s = 0; s < stats.size(); ++s) {
    const double y = 345 + 0.0, x = 70 + 260.0 * s;
    out += "<line x1='" + Num(x) + "' y1='" + Num(y) + "' x2='" + Num(x + 30) + "' y2='" + Num(y) + "' stroke-width='3' stroke='" +
           kColours[s % 5] + "'/>\n";
    out += "<text x='" + Num(x + 36) + "' y='" + Num(y + 4) + "' font-size='12'>" + stats[s].name + (s == 0 ? " (simulated)" : "") + "</text>\n";
  }
  out += "</svg>\n";
  return out;
}

Status WriteComparisonSvg(const std::string& path, const std::vector<RealismStats>& stats, const RealismOptions& o) {
  return io::WriteTextFile(path, ComparisonSvg(stats, o));
}

}  // namespace rl::sim
