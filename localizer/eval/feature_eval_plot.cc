#include "localizer/eval/feature_eval_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "localizer/eval/svg_text.h"

namespace rl::eval {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

class Canvas {
 public:
  Canvas(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int width_px, int top_px)
      : lo_(lo), top_px_(top_px) {
    const Eigen::Vector2d span = (hi - lo).cwiseMax(Eigen::Vector2d(1.0, 1.0));
    scale_ = (width_px - 2 * kMargin) / span.x();
    width_ = width_px;
    height_ = static_cast<int>(span.y() * scale_) + 2 * kMargin + top_px_;
    hi_ = hi;
  }
  int width() const { return width_; }
  int height() const { return height_; }
  double scale() const { return scale_; }
  double X(const Eigen::Vector2d& p) const { return kMargin + (p.x() - lo_.x()) * scale_; }
  double Y(const Eigen::Vector2d& p) const { return top_px_ + kMargin + (hi_.y() - p.y()) * scale_; }
  std::string At(const Eigen::Vector2d& p) const { return Num(X(p)) + "," + Num(Y(p)); }
  bool Inside(const Eigen::Vector2d& p) const {
    return p.x() >= lo_.x() && p.x() <= hi_.x() && p.y() >= lo_.y() && p.y() <= hi_.y();
  }

  static constexpr int kMargin = 50;

 private:
  Eigen::Vector2d lo_, hi_;
  int top_px_;
  double scale_ = 1.0;
  int width_ = 0, height_ = 0;
};

void Extend(const Eigen::Vector2d& p, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = lo->cwiseMin(p);
  *hi = hi->cwiseMax(p);
}

}  // namespace

std::string RenderFeaturePlotSvg(const FeaturePlotData& data, int width_px) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : data.static_points) Extend(p, &lo, &hi);
  for (const auto& p : data.moving_points) Extend(p, &lo, &hi);
  for (const auto& p : data.point_features) Extend(p, &lo, &hi);
  for (const auto& s : data.line_features) {
    Extend(s.a, &lo, &hi);
    Extend(s.b, &lo, &hi);
  }
  for (const auto& p : data.path) Extend(p, &lo, &hi);
  if (lo.x() > hi.x()) {
    lo = Eigen::Vector2d(-10, -10);
    hi = Eigen::Vector2d(10, 10);
  }
  lo -= Eigen::Vector2d(2.0, 2.0);
  hi += Eigen::Vector2d(2.0, 2.0);
  const int top_px = 40 + 18 * static_cast<int>(data.notes.size());
  const Canvas c(lo, hi, width_px, top_px);

  std::string svg;
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(c.width()) +
         "\" height=\"" + std::to_string(c.height()) + "\" font-family=\"sans-serif\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"10\" y=\"24\" font-size=\"18\">" + SvgEscape(data.title) + "</text>\n";
  for (size_t i = 0; i < data.notes.size(); ++i) {
    svg += "<text x=\"10\" y=\"" + std::to_string(44 + 18 * i) + "\" font-size=\"13\">" +
           SvgEscape(data.notes[i]) + "</text>\n";
  }

  // Grid every 10 m (or 50 m for large extents), with labels.
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double step = span > 400 ? 50.0 : span > 150 ? 20.0 : 10.0;
  svg += "<g stroke=\"#e4e4e4\" stroke-width=\"1\" font-size=\"10\" fill=\"#999\">\n";
  for (double x = std::ceil(lo.x() / step) * step; x <= hi.x(); x += step) {
    const Eigen::Vector2d a(x, lo.y()), b(x, hi.y());
    svg += "<line x1=\"" + Num(c.X(a)) + "\" y1=\"" + Num(c.Y(a)) + "\" x2=\"" + Num(c.X(b)) +
           "\" y2=\"" + Num(c.Y(b)) + "\"/><text x=\"" + Num(c.X(a) + 2) + "\" y=\"" +
           Num(c.Y(a) - 2) + "\" stroke=\"none\">" + Num(x) + "</text>\n";
  }
  for (double y = std::ceil(lo.y() / step) * step; y <= hi.y(); y += step) {
    const Eigen::Vector2d a(lo.x(), y), b(hi.x(), y);
    svg += "<line x1=\"" + Num(c.X(a)) + "\" y1=\"" + Num(c.Y(a)) + "\" x2=\"" + Num(c.X(b)) +
           "\" y2=\"" + Num(c.Y(b)) + "\"/><text x=\"" + Num(c.X(a) + 2) + "\" y=\"" +
           Num(c.Y(a) - 2) + "\" stroke=\"none\">" + Num(y) + "</text>\n";
  }
  svg += "</g>\n";

  // True world first (underneath).
  if (!data.world_lines.empty() || !data.world_points.empty()) {
    svg += "<g stroke=\"#2ca02c\" stroke-width=\"3\" stroke-opacity=\"0.5\" fill=\"none\">\n";
    for (const auto& s : data.world_lines) {
      if (!c.Inside(s.a) && !c.Inside(s.b)) continue;
      svg += "<line x1=\"" + Num(c.X(s.a)) + "\" y1=\"" + Num(c.Y(s.a)) + "\" x2=\"" +
             Num(c.X(s.b)) + "\" y2=\"" + Num(c.Y(s.b)) + "\"/>\n";
    }
    for (const auto& p : data.world_points) {
      if (!c.Inside(p)) continue;
      svg += "<rect x=\"" + Num(c.X(p) - 4) + "\" y=\"" + Num(c.Y(p) - 4) +
             "\" width=\"8\" height=\"8\"/>\n";
    }
    svg += "</g>\n";
  }
  if (!data.parked_car_ring_sizes.empty()) {
    svg += "<g stroke=\"#8c564b\" stroke-width=\"1.5\" fill=\"#8c564b\" fill-opacity=\"0.15\">\n";
    size_t k = 0;
    for (int n : data.parked_car_ring_sizes) {
      std::string pts;
      bool inside = false;
      for (int i = 0; i < n && k < data.parked_cars.size(); ++i, ++k) {
        pts += c.At(data.parked_cars[k]) + " ";
        inside = inside || c.Inside(data.parked_cars[k]);
      }
      if (inside) svg += "<polygon points=\"" + pts + "\"/>\n";
    }
    svg += "</g>\n";
  }

  // Path, detections, features.
  if (data.path.size() >= 2) {
    std::string pts;
    for (const auto& p : data.path) pts += c.At(p) + " ";
    svg += "<polyline points=\"" + pts + "\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\n";
  }
  const double dot = std::clamp(0.08 * c.scale(), 0.6, 2.0);
  svg += "<g fill=\"#888\" fill-opacity=\"0.6\">\n";
  for (const auto& p : data.static_points) {
    svg += "<circle cx=\"" + Num(c.X(p)) + "\" cy=\"" + Num(c.Y(p)) + "\" r=\"" + Num(dot) + "\"/>\n";
  }
  svg += "</g>\n<g fill=\"#ff7f0e\" fill-opacity=\"0.8\">\n";
  for (const auto& p : data.moving_points) {
    svg += "<circle cx=\"" + Num(c.X(p)) + "\" cy=\"" + Num(c.Y(p)) + "\" r=\"" + Num(dot) + "\"/>\n";
  }
  svg += "</g>\n<g stroke=\"#1f5fd6\" stroke-width=\"2.5\" stroke-linecap=\"round\">\n";
  for (const auto& s : data.line_features) {
    svg += "<line x1=\"" + Num(c.X(s.a)) + "\" y1=\"" + Num(c.Y(s.a)) + "\" x2=\"" + Num(c.X(s.b)) +
           "\" y2=\"" + Num(c.Y(s.b)) + "\"/>\n";
  }
  svg += "</g>\n<g stroke=\"#d62728\" stroke-width=\"1.8\" fill=\"none\">\n";
  const double ring = std::clamp(0.4 * c.scale(), 3.0, 8.0);
  for (const auto& p : data.point_features) {
    svg += "<circle cx=\"" + Num(c.X(p)) + "\" cy=\"" + Num(c.Y(p)) + "\" r=\"" + Num(ring) + "\"/>\n";
  }
  svg += "</g>\n";

  // Legend.
  const int ly = c.height() - 14;
  svg += "<g font-size=\"12\">"
         "<circle cx=\"20\" cy=\"" + std::to_string(ly - 4) + "\" r=\"3\" fill=\"#888\"/>"
         "<text x=\"28\" y=\"" + std::to_string(ly) + "\">static detections</text>"
         "<circle cx=\"150\" cy=\"" + std::to_string(ly - 4) + "\" r=\"3\" fill=\"#ff7f0e\"/>"
         "<text x=\"158\" y=\"" + std::to_string(ly) + "\">moving (Doppler test)</text>"
         "<circle cx=\"310\" cy=\"" + std::to_string(ly - 4) + "\" r=\"5\" stroke=\"#d62728\" fill=\"none\"/>"
         "<text x=\"320\" y=\"" + std::to_string(ly) + "\">point features</text>"
         "<line x1=\"430\" y1=\"" + std::to_string(ly - 4) + "\" x2=\"450\" y2=\"" + std::to_string(ly - 4) +
         "\" stroke=\"#1f5fd6\" stroke-width=\"3\"/>"
         "<text x=\"456\" y=\"" + std::to_string(ly) + "\">line features</text>"
         "<rect x=\"560\" y=\"" + std::to_string(ly - 8) + "\" width=\"8\" height=\"8\" stroke=\"#2ca02c\" fill=\"none\"/>"
         "<text x=\"574\" y=\"" + std::to_string(ly) + "\">true world (if given)</text>"
         "<text x=\"740\" y=\"" + std::to_string(ly) + "\">" + SvgEscape(data.frame_label) + "; grid " + Num(step) + " m</text>"
         "</g>\n";
  svg += "</svg>\n";
  return svg;
}

}  // namespace rl::eval
