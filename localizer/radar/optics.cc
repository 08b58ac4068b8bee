#include "localizer/radar/optics.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <queue>
#include <string>

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

namespace rl::radar {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalPoint = Kernel::Point_2;
using BaseTraits = CGAL::Search_traits_2<Kernel>;
// The tree stores point indices; the property map looks their coordinates up.
using PointMap = CGAL::Pointer_property_map<CgalPoint>::type;
using Traits = CGAL::Search_traits_adapter<int, PointMap, BaseTraits>;
using Tree = CGAL::Kd_tree<Traits>;
using Sphere = CGAL::Fuzzy_sphere<Traits>;

// numpy.around(x, 15): scikit-learn rounds core and reachability distances so; doing the same
// makes ties (and hence the ordering) agree.
double Around15(double x) {
  if (!std::isfinite(x)) return x;
  return std::nearbyint(x * 1e15) / 1e15;
}

// Epsilon-neighbourhoods of all points in compressed rows: neighbours of i are
// index[offset[i] .. offset[i+1]) with their distances (the point itself included).
struct Neighbourhoods {
  std::vector<int> offset;
  std::vector<int> index;
  std::vector<double> distance_m;
};

// An output iterator for Kd_tree::search that appends (index, distance) to the rows.
struct NeighbourSink {
  const std::vector<Eigen::Vector2d>* points;
  const Eigen::Vector2d* center;
  double radius2;
  Neighbourhoods* nb;
  NeighbourSink& operator*() { return *this; }
  NeighbourSink& operator++() { return *this; }
  NeighbourSink operator++(int) { return *this; }
  NeighbourSink& operator=(int j) {
    const double d2 = ((*points)[j] - *center).squaredNorm();
    if (d2 <= radius2) {  // Guard against rounding in the tree's test.
      nb->index.push_back(j);
      nb->distance_m.push_back(std::sqrt(d2));
    }
    return *this;
  }
};

Neighbourhoods RangeQueries(const std::vector<Eigen::Vector2d>& points, double radius_m) {
  const int n = static_cast<int>(points.size());
  std::vector<CgalPoint> cgal_points;
  cgal_points.reserve(n);
  for (const auto& p : points) cgal_points.emplace_back(p.x(), p.y());
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[i] = i;
  const PointMap point_map = CGAL::make_property_map(cgal_points);
  Tree tree(ids.begin(), ids.end(), Tree::Splitter(), Traits(point_map));
  tree.build();

  Neighbourhoods nb;
  nb.offset.reserve(n + 1);
  nb.offset.push_back(0);
  nb.index.reserve(16 * static_cast<size_t>(n));
  nb.distance_m.reserve(16 * static_cast<size_t>(n));
  const double radius2 = radius_m * radius_m;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& center = points[i];
    // Fuzziness 0: exactly the points within radius_m (boundary ties aside). The output
    // iterator files each reported point with its distance directly.
    tree.search(NeighbourSink{&points, &center, radius2, &nb},
                Sphere(cgal_points[i], radius_m, 0.0, Traits(point_map)));
    nb.offset.push_back(static_cast<int>(nb.index.size()));
  }
  return nb;
}

}  // namespace

Status OpticsOptions::Validate() const {
  if (min_samples < 2) {
    return InvalidArgumentError("optics min_samples must be >= 2, got " + std::to_string(min_samples));
  }
  if (!(max_eps_m > 0.0) || !std::isfinite(max_eps_m)) {
    return InvalidArgumentError("optics max_eps_m must be positive and finite");
  }
  return Status::Ok();
}

Status XiOptions::Validate() const {
  if (!(xi > 0.0 && xi < 1.0)) return InvalidArgumentError("xi must be in (0, 1)");
  if (min_samples < 2) return InvalidArgumentError("xi min_samples must be >= 2");
  if (min_cluster_size < 2) return InvalidArgumentError("xi min_cluster_size must be >= 2");
  return Status::Ok();
}

OpticsResult ComputeOptics(const std::vector<Eigen::Vector2d>& points, const OpticsOptions& options) {
  RL_CHECK(options.Validate().ok());
  const int n = static_cast<int>(points.size());
  OpticsResult result;
  result.reachability_m.assign(n, kInfiniteDistance);
  result.core_distance_m.assign(n, kInfiniteDistance);
  result.predecessor.assign(n, -1);
  result.ordering.reserve(n);
  if (n == 0) return result;

  const Neighbourhoods nb = RangeQueries(points, options.max_eps_m);
  result.num_neighbour_pairs = static_cast<int>(nb.index.size());

  // Core distances: the min_samples-th smallest distance of the eps-neighbourhood (the point
  // itself counts), infinite when the neighbourhood is smaller than min_samples.
  std::vector<double> scratch;
  for (int i = 0; i < n; ++i) {
    const int begin = nb.offset[i], end = nb.offset[i + 1];
    if (end - begin < options.min_samples) continue;
    scratch.assign(nb.distance_m.begin() + begin, nb.distance_m.begin() + end);
    std::nth_element(scratch.begin(), scratch.begin() + (options.min_samples - 1), scratch.end());
    result.core_distance_m[i] = Around15(scratch[options.min_samples - 1]);
  }

  // Main loop (Ankerst et al., Fig. 5 ExpandClusterOrder / Fig. 7 OrderSeeds::update). The seed
  // list is a heap of (reachability, index) with lazy deletion; its minimum is the unprocessed
  // point of smallest reachability, smallest index first. When it is empty, the next start point
  // is the smallest unprocessed index.
  using Seed = std::pair<double, int>;
  std::priority_queue<Seed, std::vector<Seed>, std::greater<Seed>> seeds;
  std::vector<char> processed(n, 0);
  int next_start = 0;
  std::vector<double>& reach = result.reachability_m;
  for (int step = 0; step < n; ++step) {
    int p = -1;
    while (!seeds.empty()) {
      const Seed s = seeds.top();
      seeds.pop();
      if (!processed[s.second] && s.first == reach[s.second]) {
        p = s.second;
        break;
      }
    }
    if (p < 0) {
      while (processed[next_start]) ++next_start;
      p = next_start;
    }
    processed[p] = 1;
    result.ordering.push_back(p);
    const double core = result.core_distance_m[p];
    if (core == kInfiniteDistance) continue;
    for (int k = nb.offset[p]; k < nb.offset[p + 1]; ++k) {
      const int q = nb.index[k];
      if (processed[q]) continue;
      const double r = Around15(std::max(nb.distance_m[k], core));  // reachability-distance
      if (r < reach[q]) {
        reach[q] = r;
        result.predecessor[q] = p;
        seeds.emplace(r, q);
      }
    }
  }
  return result;
}

namespace {

// The reachability plot with an infinite value appended (scikit-learn does the same so that a
// cluster at the end of the plot is found without an upward area after it).
struct Plot {
  std::vector<double> r;  // n + 1 values.
  std::vector<char> steep_up, steep_down, up, down;  // n values: point i against point i + 1.
};

Plot MakePlot(const OpticsResult& optics, double xi) {
  const int n = static_cast<int>(optics.ordering.size());
  Plot plot;
  plot.r.resize(n + 1);
  for (int i = 0; i < n; ++i) plot.r[i] = optics.reachability_m[optics.ordering[i]];
  plot.r[n] = kInfiniteDistance;
  const double xi_complement = 1.0 - xi;
  plot.steep_up.resize(n);
  plot.steep_down.resize(n);
  plot.up.resize(n);
  plot.down.resize(n);
  for (int i = 0; i < n; ++i) {
    // ratio = r(p) / r(p+1); inf/inf and 0/0 are NaN, for which every comparison is false.
    const double ratio = plot.r[i] / plot.r[i + 1];
    plot.steep_up[i] = ratio <= xi_complement;
    plot.steep_down[i] = ratio >= 1.0 / xi_complement;
    plot.down[i] = ratio > 1.0;
    plot.up[i] = ratio < 1.0;
  }
  return plot;
}

// Extends a steep area from `start` while it stays steep, allowing at most min_samples
// consecutive non-steep points that do not go the other way (Definition 9). Returns the last
// steep position.
int ExtendRegion(const std::vector<char>& steep, const std::vector<char>& opposite, int start,
                 int min_samples) {
  const int n = static_cast<int>(steep.size());
  int non_steep = 0;
  int end = start;
  for (int index = start; index < n; ++index) {
    if (steep[index]) {
      non_steep = 0;
      end = index;
    } else if (!opposite[index]) {
      if (++non_steep > min_samples) break;
    } else {
      return end;
    }
  }
  return end;
}

struct SteepDownArea {
  int start = 0;
  int end = 0;
  double mib = 0.0;  // Maximum reachability between the area's end and the current position.
};

// Drops the steep down areas whose start is not steep enough above the maximum in between,
// and raises the others' mib (Fig. 19, "update mib / filter SetOfSteepDownAreas").
void UpdateFilterSdas(double mib, double xi_complement, const Plot& plot,
                      std::vector<SteepDownArea>* sdas) {
  if (std::isinf(mib)) {
    sdas->clear();
    return;
  }
  std::vector<SteepDownArea> kept;
  for (SteepDownArea d : *sdas) {
    if (mib <= plot.r[d.start] * xi_complement) {
      d.mib = std::max(d.mib, mib);
      kept.push_back(d);
    }
  }
  *sdas = std::move(kept);
}

// Schubert & Gertz 2018, Algorithm 2: move the end left until the point at the end was reached
// from a point inside [s, e). Returns false when nothing is left.
bool CorrectPredecessor(const Plot& plot, const OpticsResult& optics, int s, int* e) {
  while (s < *e) {
    if (plot.r[s] > plot.r[*e]) return true;
    const int predecessor_of_end = optics.predecessor[optics.ordering[*e]];
    for (int i = s; i < *e; ++i) {
      if (optics.ordering[i] == predecessor_of_end) return true;
    }
    --*e;
  }
  return false;
}

}  // namespace

XiClustering ExtractXiClusters(const OpticsResult& optics, const XiOptions& options) {
  RL_CHECK(options.Validate().ok());
  const int n = static_cast<int>(optics.ordering.size());
  XiClustering out;
  out.labels.assign(n, -1);
  if (n == 0) return out;
  const Plot plot = MakePlot(optics, options.xi);
  const double xi_complement = 1.0 - options.xi;
  const std::vector<double>& r = plot.r;

  std::vector<SteepDownArea> sdas;
  int index = 0;
  double mib = 0.0;
  for (int steep_index = 0; steep_index < n; ++steep_index) {
    if (!plot.steep_up[steep_index] && !plot.steep_down[steep_index]) continue;
    if (steep_index < index) continue;  // Inside an area found already.
    for (int i = index; i <= steep_index; ++i) mib = std::max(mib, r[i]);

    if (plot.steep_down[steep_index]) {
      UpdateFilterSdas(mib, xi_complement, plot, &sdas);
      const int d_end = ExtendRegion(plot.steep_down, plot.up, steep_index, options.min_samples);
      sdas.push_back({steep_index, d_end, 0.0});
      index = d_end + 1;
      mib = r[index];
      continue;
    }

    // A steep up area [u_start, u_end]: try to close a cluster with every remembered down area.
    UpdateFilterSdas(mib, xi_complement, plot, &sdas);
    const int u_start = steep_index;
    const int u_end = ExtendRegion(plot.steep_up, plot.down, u_start, options.min_samples);
    index = u_end + 1;
    mib = r[index];

    std::vector<XiCluster> u_clusters;
    for (const SteepDownArea& d : sdas) {
      int c_start = d.start;
      int c_end = u_end;
      // Line (**) of Fig. 19 (sc2*).
      if (r[c_end + 1] * xi_complement < d.mib) continue;
      // Definition 11, criterion 4: cut the higher side to the level of the lower one.
      const double d_max = r[d.start];
      if (d_max * xi_complement >= r[c_end + 1]) {
        while (r[c_start + 1] > r[c_end + 1] && c_start < d.end) ++c_start;
      } else if (r[c_end + 1] * xi_complement >= d_max) {
        while (r[c_end - 1] > d_max && c_end > u_start) --c_end;
      }
      if (options.predecessor_correction && !CorrectPredecessor(plot, optics, c_start, &c_end)) {
        continue;
      }
      if (c_end - c_start + 1 < options.min_cluster_size) continue;  // Criterion 3.a.
      if (c_start > d.end) continue;                                  // Criterion 1.
      if (c_end < u_start) continue;                                  // Criterion 2.
      u_clusters.push_back({c_start, c_end});
    }
    // The down areas are in plot order, so the last one gives the smallest cluster: smaller first.
    out.hierarchy.insert(out.hierarchy.end(), u_clusters.rbegin(), u_clusters.rend());
  }

  // Leaf labels: a cluster gets a label unless one of its points has one already.
  std::vector<int> plot_labels(n, -1);
  for (const XiCluster& c : out.hierarchy) {
    bool free = true;
    for (int i = c.start; i <= c.end && free; ++i) free = plot_labels[i] == -1;
    if (!free) continue;
    for (int i = c.start; i <= c.end; ++i) plot_labels[i] = out.num_labels;
    ++out.num_labels;
  }
  for (int i = 0; i < n; ++i) out.labels[optics.ordering[i]] = plot_labels[i];
  return out;
}

}  // namespace rl::radar
