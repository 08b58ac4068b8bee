// The OPTICS epsilon-neighbourhoods on a CGAL Kd_tree (OpticsOptions::NeighbourIndex::
// kCgalKdTree): the spatial index of the paper's Sec. III-C step 2 as first written here, kept as
// an option beside the sorted cell grid, which gives the same neighbourhoods at lower cost
// (localizer/radar/README.md).

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <CGAL/Fuzzy_iso_box.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include "localizer/radar/optics_neighbourhoods.h"

namespace rl::radar::optics_internal {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalPoint = Kernel::Point_2;
using BaseTraits = CGAL::Search_traits_2<Kernel>;
// The tree stores point indices; the property map looks their coordinates up.
using PointMap = CGAL::Pointer_property_map<CgalPoint>::type;
using Traits = CGAL::Search_traits_adapter<int, PointMap, BaseTraits>;
using Tree = CGAL::Kd_tree<Traits>;
using Box = CGAL::Fuzzy_iso_box<Traits>;

// An output iterator for Kd_tree::search that collects the reported point indices.
struct IndexSink {
  std::vector<int>* out;
  IndexSink& operator*() { return *this; }
  IndexSink& operator++() { return *this; }
  IndexSink operator++(int) { return *this; }
  IndexSink& operator=(int j) {
    out->push_back(j);
    return *this;
  }
};

}  // namespace

Neighbourhoods KdTreeNeighbourhoods(const std::vector<Eigen::Vector2d>& points, double radius_m) {
  const int n = static_cast<int>(points.size());
  std::vector<CgalPoint> cgal_points;
  cgal_points.reserve(n);
  for (const auto& p : points) cgal_points.emplace_back(p.x(), p.y());
  // Points with a non-finite coordinate stay out of the tree (they are nobody's neighbour, as in
  // the grid, where their distances are NaN or infinite).
  std::vector<int> ids;
  ids.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(points[i].x()) && std::isfinite(points[i].y())) ids.push_back(i);
  }
  const PointMap point_map = CGAL::make_property_map(cgal_points);
  Tree tree(ids.begin(), ids.end(), Tree::Splitter(), Traits(point_map));
  tree.build();

  // The finite points grouped by cell of side radius_m / 2.
  const double cell_m = 0.5 * radius_m;
  std::vector<std::pair<std::pair<double, double>, int>> by_cell;
  by_cell.reserve(ids.size());
  for (int i : ids) by_cell.push_back({{std::floor(points[i].y() / cell_m), std::floor(points[i].x() / cell_m)}, i});
  std::sort(by_cell.begin(), by_cell.end());

  Neighbourhoods nb;
  nb.begin.assign(n, 0);
  nb.end.assign(n, 0);
  std::vector<int> index;
  std::vector<double> distance2;
  const double radius2 = radius_m * radius_m;
  // The box is grown a little beyond radius_m so that rounding in the tree's box test cannot
  // lose a point at exactly radius_m; the exact test below decides.
  const double grow_m = radius_m * (1.0 + 1e-9);
  std::vector<int> candidates;
  for (size_t g = 0; g < by_cell.size();) {
    size_t g_end = g;
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    while (g_end < by_cell.size() && by_cell[g_end].first == by_cell[g].first) {
      const Eigen::Vector2d& p = points[by_cell[g_end].second];
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
      ++g_end;
    }
    candidates.clear();
    tree.search(IndexSink{&candidates},
                Box(CgalPoint(x0 - grow_m, y0 - grow_m), CgalPoint(x1 + grow_m, y1 + grow_m), 0.0, Traits(point_map)));
    for (size_t m = g; m < g_end; ++m) {
      const int i = by_cell[m].second;
      nb.begin[i] = static_cast<int>(index.size());
      for (int j : candidates) {
        // The same expression as the grid's, so that the distances are bit-identical.
        const double dx = points[j].x() - points[i].x(), dy = points[j].y() - points[i].y();
        const double d2 = dx * dx + dy * dy;
        if (d2 <= radius2) {
          index.push_back(j);
          distance2.push_back(d2);
        }
      }
      nb.end[i] = static_cast<int>(index.size());
    }
    g = g_end;
  }
  nb.num_pairs = static_cast<int>(index.size());
  nb.index.reset(new int[index.size()]);
  nb.distance2_m2.reset(new double[distance2.size()]);
  std::copy(index.begin(), index.end(), nb.index.get());
  std::copy(distance2.begin(), distance2.end(), nb.distance2_m2.get());
  return nb;
}

}  // namespace rl::radar::optics_internal
