#pragma once

// The epsilon-neighbourhood queries of OPTICS (optics.h), shared by its two spatial indexes: a
// sorted cell grid (features_cell_grid.h, the default) and a CGAL Kd_tree (optics_kd_tree.cc).
// Both return the same neighbourhoods (the same neighbour sets with bit-identical squared
// distances; the order within a row may differ and does not change the OPTICS result). Internal
// to optics.cc and optics_kd_tree.cc.

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace rl::radar::optics_internal {

// Epsilon-neighbourhoods of all points: the neighbours of i are index[begin[i] .. end[i]) with
// their squared distances (the point itself included; a point with a non-finite coordinate has
// none). Rows are stored in the order in which the queries ran, not by point index.
struct Neighbourhoods {
  std::vector<int> begin, end;
  // Sized for the candidates (an upper bound of the neighbours) and left uninitialised beyond the
  // rows: the filter writes every candidate before it knows whether it is a neighbour.
  std::unique_ptr<int[]> index;
  std::unique_ptr<double[]> distance2_m2;
  int num_pairs = 0;
};

// Neighbourhoods of radius radius_m (m) from the sorted cell grid.
Neighbourhoods GridNeighbourhoods(const std::vector<Eigen::Vector2d>& points, double radius_m);

// The same from a CGAL Kd_tree (Search_traits_2 over the point indices): one Fuzzy_iso_box query
// per occupied cell of side radius_m / 2, filtered by exact distance per point of the cell.
Neighbourhoods KdTreeNeighbourhoods(const std::vector<Eigen::Vector2d>& points, double radius_m);

}  // namespace rl::radar::optics_internal
