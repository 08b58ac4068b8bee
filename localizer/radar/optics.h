#pragma once

// OPTICS (Ankerst, Breunig, Kriegel, Sander: "OPTICS: Ordering Points To Identify the
// Clustering Structure", SIGMOD 1999) and the xi cluster extraction of the same paper
// (Sec. 4.3, Fig. 19), with the predecessor correction of Schubert & Gertz (LWDA 2018).
// Step 2 of the paper's radar feature detection (Sec. III-C): point-like clusters in the
// aggregated reflection points, whose density varies with range and sensor coverage.
//
// The definitions follow scikit-learn's sklearn.cluster.OPTICS (1.2) so that both give the
// same ordering and reachability distances on the same points: min_samples counts the point
// itself, the core distance is the distance to the min_samples-th nearest point (itself
// included), infinite when that exceeds max_eps; the next point is the unprocessed one with the
// smallest reachability, the smallest index on ties; distances are rounded to 15 decimals as
// numpy.around does there (the rounding only decides ties).

#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/status.h"

namespace rl::radar {

struct OpticsOptions {
  // Points (the point itself included) that make a point a core point. Larger: fewer, denser
  // clusters and less noise in the reachability plot; smaller: small clusters (a pole seen by
  // one radar for two scans) survive.
  int min_samples = 5;
  // Radius of the neighbourhood queries (m). Reachability beyond it is infinite. Larger costs
  // time (more neighbours per query); smaller cuts sparse clusters into noise.
  double max_eps_m = 1.0;
  // Spatial index of the epsilon-neighbourhood queries. Both give the same neighbourhoods and
  // hence the same result (radar_optics_test): kCellGrid, a grid of max_eps/2 cells sorted once
  // (features_cell_grid.h); kCgalKdTree, a CGAL Kd_tree with one box query per cell, whose build
  // alone costs about as much as the grid's queries (localizer/radar/README.md).
  enum class NeighbourIndex { kCellGrid, kCgalKdTree };
  NeighbourIndex neighbour_index = NeighbourIndex::kCellGrid;

  Status Validate() const;
};

inline constexpr double kInfiniteDistance = std::numeric_limits<double>::infinity();

// The cluster ordering. Indexed by point index unless the name says "plot" (ordering position).
struct OpticsResult {
  std::vector<int> ordering;              // Point indices in the OPTICS order.
  std::vector<double> reachability_m;     // Per point; kInfiniteDistance where undefined.
  std::vector<double> core_distance_m;    // Per point; kInfiniteDistance where not core.
  std::vector<int> predecessor;           // Per point: the point it was reached from, or -1.
  int num_neighbour_pairs = 0;            // Sum of neighbourhood sizes (work done).
};

// OPTICS on 2D points (any metric frame). The epsilon-neighbourhood queries run on a sorted grid
// of max_eps/2 cells (features_cell_grid.h): the 5 x 5 cells around a point's cell, filtered by
// exact distance per point (this replaced a CGAL Kd_tree whose build cost more than the queries;
// the neighbourhoods are the same, and the Kd_tree remains as OpticsOptions::neighbour_index). The core distance is the min_samples-th smallest distance of
// the same neighbourhood (the kNN distance whenever it is within max_eps).
OpticsResult ComputeOptics(const std::vector<Eigen::Vector2d>& points, const OpticsOptions& options);

struct XiOptions {
  // Minimum relative steepness of a cluster boundary in the reachability plot: a point is steep
  // upward when r(p) <= r(p+1) (1 - xi). Smaller: more, shallower clusters.
  double xi = 0.05;
  // As OpticsOptions::min_samples: steep areas may hold at most this many consecutive
  // non-steep points.
  int min_samples = 5;
  // Clusters with fewer points are dropped (scikit-learn: min_cluster_size, default
  // min_samples).
  int min_cluster_size = 5;
  // Schubert & Gertz's correction (Algorithm 2): shrinks a cluster's end until its last point
  // was reached from inside the cluster. (scikit-learn 1.2 compares a point index with an
  // ordering position there; this implementation compares point indices, so its clusters equal
  // scikit-learn's with predecessor_correction=False, and may differ with True.)
  bool predecessor_correction = true;

  Status Validate() const;
};

// One xi cluster: an interval [start, end] (inclusive) of ordering positions.
struct XiCluster {
  int start = 0;
  int end = 0;
};

struct XiClustering {
  // All clusters, smaller (nested) before the larger ones that hold them, as scikit-learn's
  // cluster_hierarchy_.
  std::vector<XiCluster> hierarchy;
  // Per point index: the leaf cluster label (0, 1, ...) or -1 for noise, as scikit-learn's
  // labels_ (the first cluster of the hierarchy that does not overlap an earlier one).
  std::vector<int> labels;
  int num_labels = 0;
};

XiClustering ExtractXiClusters(const OpticsResult& optics, const XiOptions& options);

}  // namespace rl::radar
