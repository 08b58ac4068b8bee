#pragma once

// A uniform grid of square cells over 2D points, stored as the point indices sorted by cell
// (row-major: y cell, then x cell) with no per-cell allocation. The neighbourhood queries of the
// feature extraction (OPTICS epsilon-neighbourhoods, line-hypothesis pairs, the isolation ring)
// read the cells around a position; a row of adjacent cells is one contiguous range.
//
// The order is stable (a cell lists its points in the order of the input indices) and the cells
// are those of floor(coordinate / cell_m), shifted by the grid's minimum: results that depend on
// the order within a cell are reproducible. Cell indices are clamped to [0, 2^31) relative to
// the minimum; clamping never moves two points further apart in cells, so a query over the cells
// around a point still sees all its neighbours (far outliers merely share an edge cell).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace rl::radar {

class FeatureCellGrid {
 public:
  // Cell (x, y) relative to the grid's minimum cell.
  struct Cell {
    int64_t x = 0;
    int64_t y = 0;
  };

  // The points points[indices[k]] (all points when `indices` is null).
  FeatureCellGrid(const std::vector<Eigen::Vector2d>& points, const std::vector<int>* indices, double cell_m)
      : cell_m_(cell_m) {
    const size_t n = indices != nullptr ? indices->size() : points.size();
    auto index_at = [&](size_t k) { return indices != nullptr ? (*indices)[k] : static_cast<int>(k); };
    min_x_ = min_y_ = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& p = points[index_at(k)];
      min_x_ = std::min(min_x_, std::floor(p.x() / cell_m_));
      min_y_ = std::min(min_y_, std::floor(p.y() / cell_m_));
    }
    std::vector<Cell> cells(n);
    int64_t max_x = 0, max_y = 0;
    for (size_t k = 0; k < n; ++k) {
      cells[k] = CellOf(points[index_at(k)]);
      // Finite points lie at or above the minimum; a NaN one joins cell (0, 0).
      cells[k].x = std::max<int64_t>(cells[k].x, 0);
      cells[k].y = std::max<int64_t>(cells[k].y, 0);
      max_x = std::max(max_x, cells[k].x);
      max_y = std::max(max_y, cells[k].y);
    }
    // Sorted by (y, x), the input order kept within a cell: two stable counting sorts (by x, then
    // by y) where the grid spans few cells per point, else a comparison sort of (key, position).
    std::vector<int> by_cell(n);
    const int64_t max_bins = 4 * static_cast<int64_t>(n) + 4096;
    if (max_x < max_bins && max_y < max_bins) {
      std::vector<int> by_x(n);
      CountingSort(n, max_x, [&](int k) { return cells[k].x; }, nullptr, &by_x);
      CountingSort(n, max_y, [&](int k) { return cells[k].y; }, &by_x, &by_cell);
    } else {
      std::vector<std::pair<uint64_t, int>> keyed(n);
      for (size_t k = 0; k < n; ++k) keyed[k] = {Key(cells[k]), static_cast<int>(k)};
      std::sort(keyed.begin(), keyed.end());
      for (size_t k = 0; k < n; ++k) by_cell[k] = keyed[k].second;
    }
    keys_.resize(n);
    order_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      keys_[k] = Key(cells[by_cell[k]]);
      order_[k] = index_at(by_cell[k]);
    }
  }

  // The cell of a position (may lie outside the occupied range; queries clamp).
  Cell CellOf(const Eigen::Vector2d& p) const {
    return {Clamp(std::floor(p.x() / cell_m_) - min_x_), Clamp(std::floor(p.y() / cell_m_) - min_y_)};
  }
  double cell_m() const { return cell_m_; }

  // Point indices sorted by cell; the ranges below are positions in it.
  const std::vector<int>& order() const { return order_; }
  int size() const { return static_cast<int>(order_.size()); }
  Cell CellAt(int k) const { return {static_cast<int64_t>(keys_[k] & kMaxCell), static_cast<int64_t>(keys_[k] >> 31)}; }
  // Sort key of cells x0..x1 of row y as [first, last]; false when the range is empty.
  static bool RowKeys(int64_t x0, int64_t x1, int64_t y, uint64_t* first, uint64_t* last) {
    if (y < 0 || y > kMaxCell) return false;
    x0 = std::max<int64_t>(x0, 0);
    x1 = std::min<int64_t>(x1, kMaxCell);
    if (x0 > x1) return false;
    *first = Key({x0, y});
    *last = Key({x1, y});
    return true;
  }
  const std::vector<uint64_t>& keys() const { return keys_; }

  // Positions [begin, end) in order() of the points of cells x0..x1 of row y (contiguous).
  std::pair<int, int> RowRange(int64_t x0, int64_t x1, int64_t y) const {
    uint64_t first = 0, last = 0;
    if (!RowKeys(x0, x1, y, &first, &last)) return {0, 0};
    const auto lo = std::lower_bound(keys_.begin(), keys_.end(), first);
    const auto hi = std::upper_bound(lo, keys_.end(), last);
    return {static_cast<int>(lo - keys_.begin()), static_cast<int>(hi - keys_.begin())};
  }
  std::pair<int, int> CellRange(Cell c) const { return RowRange(c.x, c.x, c.y); }

 private:
  static constexpr int64_t kMaxCell = (int64_t{1} << 31) - 1;
  // Relative cells below 0 (query positions beside the grid) stay negative, to at most -2^40; a
  // NaN coordinate goes to that lowest cell (and is nobody's neighbour: its distances are NaN).
  static int64_t Clamp(double relative_cell) {
    constexpr double kLowest = -1099511627776.0;
    if (!(relative_cell >= kLowest)) return static_cast<int64_t>(kLowest);
    return static_cast<int64_t>(std::min(relative_cell, static_cast<double>(kMaxCell)));
  }
  // Stable counting sort of the positions `in` (0 .. n-1 when null) by bin(position) in
  // [0, max_bin].
  template <typename Bin>
  static void CountingSort(size_t n, int64_t max_bin, Bin bin, const std::vector<int>* in, std::vector<int>* out) {
    std::vector<int> start(static_cast<size_t>(max_bin) + 2, 0);
    for (size_t k = 0; k < n; ++k) ++start[bin(static_cast<int>(k)) + 1];
    for (size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
    for (size_t k = 0; k < n; ++k) {
      const int position = in != nullptr ? (*in)[k] : static_cast<int>(k);
      (*out)[start[bin(position)]++] = position;
    }
  }
  static uint64_t Key(Cell c) { return (static_cast<uint64_t>(c.y) << 31) | static_cast<uint64_t>(c.x); }

  double cell_m_;
  double min_x_ = 0.0, min_y_ = 0.0;  // Smallest floor(coordinate / cell_m) of the points.
  std::vector<uint64_t> keys_;
  std::vector<int> order_;
};

}  // namespace rl::radar
