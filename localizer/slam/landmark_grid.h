#pragma once

// A uniform grid over the landmark states (frame m) for local association: a measurement is
// compared only with the landmark states whose geometry lies near it, not with all of them
// (the states of a whole drive stay known for loop closure, so a linear scan grows with the
// drive). Points occupy one cell; lines the cells of their observed extent's bounding box.
// Moving a state updates its cells; a query returns each id once, in ascending order (the
// order of the localizer's std::map, so association results do not depend on the index).

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "localizer/slam/slam_types.h"

namespace rl::slam {

class LandmarkGrid {
 public:
  explicit LandmarkGrid(double cell_m = 10.0) : cell_m_(cell_m) {}

  // The state `id` occupies the cells of the bounding box of a-b (a == b for a point).
  void Set(LandmarkStateId id, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
  void Remove(LandmarkStateId id);
  void Clear();
  // Ids whose cells meet the bounding box of a-b grown by radius_m; a superset of the states
  // within radius_m of the segment a-b.
  std::vector<LandmarkStateId> Query(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius_m) const;
  size_t size() const { return where_.size(); }

 private:
  struct CellRange {
    int64_t x0, y0, x1, y1;
    bool operator==(const CellRange& o) const { return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1; }
  };
  CellRange RangeOf(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  static int64_t Key(int64_t x, int64_t y) { return (x << 32) ^ (y & 0xffffffffLL); }

  double cell_m_;
  std::unordered_map<int64_t, std::vector<LandmarkStateId>> cells_;
  std::unordered_map<LandmarkStateId, CellRange> where_;
};

}  // namespace rl::slam
