#include "localizer/sim/spatial_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rl::sim {
namespace {

// Bounding grid of a set of points, with one cell of margin.
void GridFrame(const std::vector<Eigen::Vector2d>& pts, double cell_m, Eigen::Vector2d* min,
               int* nx, int* ny) {
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  if (!pts.empty()) {
    lo = hi = pts.front();
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  *min = lo - Eigen::Vector2d(cell_m, cell_m);
  *nx = static_cast<int>(std::ceil((hi.x() - min->x()) / cell_m)) + 2;
  *ny = static_cast<int>(std::ceil((hi.y() - min->y()) / cell_m)) + 2;
}

}  // namespace

double RaySegmentDistance(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                          const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double denom = direction.x() * e.y() - direction.y() * e.x();
  if (std::abs(denom) < 1e-12) return -1.0;  // Parallel: a grazing ray sees nothing of it.
  const Eigen::Vector2d w = a - origin;
  const double s = (w.x() * e.y() - w.y() * e.x()) / denom;
  const double u = (w.x() * direction.y() - w.y() * direction.x()) / denom;
  if (u < 0.0 || u > 1.0 || s <= 0.0) return -1.0;
  return s;
}

int SegmentGrid::Add(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int tag) {
  a_.push_back(a);
  b_.push_back(b);
  tag_.push_back(tag);
  return static_cast<int>(a_.size()) - 1;
}

void SegmentGrid::Build() {
  std::vector<Eigen::Vector2d> ends = a_;
  ends.insert(ends.end(), b_.begin(), b_.end());
  GridFrame(ends, cell_m_, &min_, &nx_, &ny_);
  std::vector<std::vector<int>> cells(static_cast<size_t>(nx_) * ny_);
  for (int i = 0; i < size(); ++i) {
    // Conservative rasterisation: every cell of the segment's bounding box that the segment's
    // thickened line passes near.
    const Eigen::Vector2d lo = a_[i].cwiseMin(b_[i]) - min_;
    const Eigen::Vector2d hi = a_[i].cwiseMax(b_[i]) - min_;
    const int x0 = static_cast<int>(lo.x() / cell_m_), x1 = static_cast<int>(hi.x() / cell_m_);
    const int y0 = static_cast<int>(lo.y() / cell_m_), y1 = static_cast<int>(hi.y() / cell_m_);
    const Eigen::Vector2d d = b_[i] - a_[i];
    const double len = d.norm();
    const Eigen::Vector2d n = len > 0 ? Eigen::Vector2d(-d.y() / len, d.x() / len) : Eigen::Vector2d(0, 0);
    const double half_diag = 0.7072 * cell_m_;
    for (int cx = x0; cx <= x1; ++cx) {
      for (int cy = y0; cy <= y1; ++cy) {
        const Eigen::Vector2d centre = min_ + Eigen::Vector2d((cx + 0.5) * cell_m_, (cy + 0.5) * cell_m_);
        if (len > 0 && std::abs(n.dot(centre - a_[i])) > half_diag) continue;
        cells[static_cast<size_t>(cy) * nx_ + cx].push_back(i);
      }
    }
  }
  cell_start_.assign(cells.size() + 1, 0);
  items_.clear();
  for (size_t c = 0; c < cells.size(); ++c) {
    cell_start_[c] = static_cast<int>(items_.size());
    items_.insert(items_.end(), cells[c].begin(), cells[c].end());
  }
  cell_start_[cells.size()] = static_cast<int>(items_.size());
  visit_stamp_.assign(a_.size(), 0);
  stamp_ = 0;
}

bool SegmentGrid::Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                       double max_m, Hit* hit, int ignore_tag) const {
  if (a_.empty()) return false;
  if (++stamp_ == 0) {
    std::fill(visit_stamp_.begin(), visit_stamp_.end(), 0);
    stamp_ = 1;
  }
  const Eigen::Vector2d p = (origin - min_) / cell_m_;
  int cx = static_cast<int>(std::floor(p.x())), cy = static_cast<int>(std::floor(p.y()));
  const int step_x = direction.x() >= 0 ? 1 : -1, step_y = direction.y() >= 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dx = std::abs(direction.x()) > 1e-12 ? cell_m_ / std::abs(direction.x()) : inf;
  const double dy = std::abs(direction.y()) > 1e-12 ? cell_m_ / std::abs(direction.y()) : inf;
  double tx = std::abs(direction.x()) > 1e-12
                  ? ((step_x > 0 ? (cx + 1 - p.x()) : (p.x() - cx)) * cell_m_) / std::abs(direction.x())
                  : inf;
  double ty = std::abs(direction.y()) > 1e-12
                  ? ((step_y > 0 ? (cy + 1 - p.y()) : (p.y() - cy)) * cell_m_) / std::abs(direction.y())
                  : inf;
  double best = max_m;
  int best_segment = -1;
  double t_cell_start = 0.0;
  while (t_cell_start <= best) {
    if (cx >= 0 && cy >= 0 && cx < nx_ && cy < ny_) {
      const size_t c = static_cast<size_t>(cy) * nx_ + cx;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int i = items_[k];
        if (visit_stamp_[i] == stamp_) continue;
        visit_stamp_[i] = stamp_;
        if (tag_[i] == ignore_tag && ignore_tag >= 0) continue;
        const double s = RaySegmentDistance(origin, direction, a_[i], b_[i]);
        if (s > 0.0 && s < best) {
          best = s;
          best_segment = i;
        }
      }
    } else if ((cx < 0 && step_x < 0) || (cy < 0 && step_y < 0) || (cx >= nx_ && step_x > 0) ||
               (cy >= ny_ && step_y > 0)) {
      break;  // Left the grid for good.
    }
    if (tx < ty) {
      t_cell_start = tx;
      tx += dx;
      cx += step_x;
    } else {
      t_cell_start = ty;
      ty += dy;
      cy += step_y;
    }
  }
  if (best_segment < 0) return false;
  hit->distance_m = best;
  hit->segment = best_segment;
  hit->tag = tag_[best_segment];
  return true;
}

void PointGrid::Build(const std::vector<Eigen::Vector2d>& points) {
  points_ = points;
  GridFrame(points_, cell_m_, &min_, &nx_, &ny_);
  std::vector<int> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
  std::vector<int> cell_of(points_.size());
  for (size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector2d q = (points_[i] - min_) / cell_m_;
    cell_of[i] = static_cast<int>(q.y()) * nx_ + static_cast<int>(q.x());
    ++count[cell_of[i] + 1];
  }
  for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  cell_start_ = count;
  items_.assign(points_.size(), 0);
  std::vector<int> fill = count;
  for (size_t i = 0; i < points_.size(); ++i) items_[fill[cell_of[i]]++] = static_cast<int>(i);
}

void PointGrid::Query(const Eigen::Vector2d& centre, double radius_m, std::vector<int>* out) const {
  out->clear();
  if (points_.empty()) return;
  const Eigen::Vector2d lo = (centre - min_) / cell_m_ - Eigen::Vector2d::Constant(radius_m / cell_m_);
  const Eigen::Vector2d hi = (centre - min_) / cell_m_ + Eigen::Vector2d::Constant(radius_m / cell_m_);
  const int x0 = std::max(0, static_cast<int>(std::floor(lo.x())));
  const int y0 = std::max(0, static_cast<int>(std::floor(lo.y())));
  const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor(hi.x())));
  const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor(hi.y())));
  const double r2 = radius_m * radius_m;
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const size_t c = static_cast<size_t>(cy) * nx_ + cx;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        if ((points_[items_[k]] - centre).squaredNorm() <= r2) out->push_back(items_[k]);
      }
    }
  }
  std::sort(out->begin(), out->end());
}

}  // namespace rl::sim
