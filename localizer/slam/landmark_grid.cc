#include "localizer/slam/landmark_grid.h"

#include <algorithm>
#include <cmath>

namespace rl::slam {

LandmarkGrid::CellRange LandmarkGrid::RangeOf(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  return {static_cast<int64_t>(std::floor(lo.x() / cell_m_)), static_cast<int64_t>(std::floor(lo.y() / cell_m_)),
          static_cast<int64_t>(std::floor(hi.x() / cell_m_)), static_cast<int64_t>(std::floor(hi.y() / cell_m_))};
}

void LandmarkGrid::Set(LandmarkStateId id, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const CellRange r = RangeOf(a.cwiseMin(b), a.cwiseMax(b));
  auto it = where_.find(id);
  if (it != where_.end()) {
    if (it->second == r) return;
    Remove(id);
  }
  for (int64_t x = r.x0; x <= r.x1; ++x) {
    for (int64_t y = r.y0; y <= r.y1; ++y) cells_[Key(x, y)].push_back(id);
  }
  where_[id] = r;
}

void LandmarkGrid::Remove(LandmarkStateId id) {
  auto it = where_.find(id);
  if (it == where_.end()) return;
  const CellRange r = it->second;
  for (int64_t x = r.x0; x <= r.x1; ++x) {
    for (int64_t y = r.y0; y <= r.y1; ++y) {
      auto c = cells_.find(Key(x, y));
      if (c == cells_.end()) continue;
      c->second.erase(std::remove(c->second.begin(), c->second.end(), id), c->second.end());
      if (c->second.empty()) cells_.erase(c);
    }
  }
  where_.erase(it);
}

void LandmarkGrid::Clear() {
  cells_.clear();
  where_.clear();
}

std::vector<LandmarkStateId> LandmarkGrid::Query(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                 double radius_m) const {
  const Eigen::Vector2d grow(radius_m, radius_m);
  const CellRange r = RangeOf(a.cwiseMin(b) - grow, a.cwiseMax(b) + grow);
  std::vector<LandmarkStateId> out;
  for (int64_t x = r.x0; x <= r.x1; ++x) {
    for (int64_t y = r.y0; y <= r.y1; ++y) {
      auto c = cells_.find(Key(x, y));
      if (c != cells_.end()) out.insert(out.end(), c->second.begin(), c->second.end());
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace rl::slam
