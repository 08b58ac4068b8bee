#include "localizer/radar/optics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <memory>
#include <string>

#include "localizer/radar/features_cell_grid.h"
#include "localizer/radar/optics_neighbourhoods.h"

namespace rl::radar {

namespace {

// numpy.around(x, 15): scikit-learn rounds core and reachability distances so; doing the same
// makes ties (and hence the ordering) agree.
double Around15(double x) {
  if (!std::isfinite(x)) return x;
  const double scaled = x * 1e15;
  // For 0 <= scaled < 2^52, adding and subtracting 2^52 rounds to the nearest integer (ties to
  // even) exactly as nearbyint does in the default rounding mode, without the library call.
  constexpr double kTwo52 = 4503599627370496.0;
  if (scaled >= 0.0 && scaled < kTwo52) return ((scaled + kTwo52) - kTwo52) / 1e15;
  return std::nearbyint(scaled) / 1e15;
}

}  // namespace

namespace optics_internal {

// The epsilon-neighbourhoods from a grid of cells of side radius_m / 2: the points of one cell
// have all their neighbours in the 5 x 5 cells around it, i.e. in five contiguous row ranges of
// the cell-sorted points, which each point of the cell filters by its exact distance. (A CGAL
// Kd_tree with one box query per cell gave the same neighbourhoods; building the tree was about
// 30 % of the instructions of a whole feature extraction, localizer/radar/README.md; it remains
// as OpticsOptions::NeighbourIndex::kCgalKdTree, optics_kd_tree.cc.)
Neighbourhoods GridNeighbourhoods(const std::vector<Eigen::Vector2d>& points, double radius_m) {
  const int n = static_cast<int>(points.size());
  // The cells are a hair larger than radius_m / 2 so that rounding in floor(x / cell) cannot put
  // a neighbour at exactly radius_m three cells away.
  const FeatureCellGrid grid(points, nullptr, 0.5 * radius_m * (1.0 + 1e-9));
  const std::vector<int>& order = grid.order();
  // Coordinates in grid order: the candidate ranges are contiguous.
  std::vector<double> xs(n), ys(n);
  for (int k = 0; k < n; ++k) {
    xs[k] = points[order[k]].x();
    ys[k] = points[order[k]].y();
  }

  Neighbourhoods nb;
  nb.begin.assign(n, 0);
  nb.end.assign(n, 0);
  const double radius2 = radius_m * radius_m;
  // Per occupied cell: its range in grid order and the five row ranges of its candidates. The
  // cells are visited in key order, so the row ranges only move forward: one pair of cursors per
  // row offset instead of binary searches.
  struct CellRows {
    int begin = 0, end = 0;
    int row_begin[5] = {0, 0, 0, 0, 0}, row_end[5] = {0, 0, 0, 0, 0};
  };
  std::vector<CellRows> cells;
  const std::vector<uint64_t>& keys = grid.keys();
  int cursor_begin[5] = {0, 0, 0, 0, 0}, cursor_end[5] = {0, 0, 0, 0, 0};
  size_t num_candidates = 0;  // Sum over the points of their candidates.
  for (int g = 0; g < n;) {
    CellRows c;
    c.begin = g;
    c.end = g;
    while (c.end < n && keys[c.end] == keys[g]) ++c.end;
    const FeatureCellGrid::Cell cell = grid.CellAt(g);
    for (int r = 0; r < 5; ++r) {
      uint64_t first = 0, last = 0;
      if (!FeatureCellGrid::RowKeys(cell.x - 2, cell.x + 2, cell.y + r - 2, &first, &last)) continue;
      while (cursor_begin[r] < n && keys[cursor_begin[r]] < first) ++cursor_begin[r];
      cursor_end[r] = std::max(cursor_end[r], cursor_begin[r]);
      while (cursor_end[r] < n && keys[cursor_end[r]] <= last) ++cursor_end[r];
      c.row_begin[r] = cursor_begin[r];
      c.row_end[r] = cursor_end[r];
      num_candidates += static_cast<size_t>(c.end - c.begin) * (cursor_end[r] - cursor_begin[r]);
    }
    cells.push_back(c);
    g = c.end;
  }
  nb.index.reset(new int[num_candidates]);
  nb.distance2_m2.reset(new double[num_candidates]);
  int* index_out = nb.index.get();
  double* distance_out = nb.distance2_m2.get();
  size_t used = 0;
  for (const CellRows& c : cells) {
    for (int m = c.begin; m < c.end; ++m) {
      const int i = order[m];
      const double px = xs[m], py = ys[m];
      // Branch-free filter: every candidate is written, the end advances only for neighbours.
      nb.begin[i] = static_cast<int>(used);
      for (int r = 0; r < 5; ++r) {
        for (int k = c.row_begin[r]; k < c.row_end[r]; ++k) {
          // The same expression as (points[j] - points[i]).squaredNorm(), so that distances are
          // bit-identical to a direct computation.
          const double dx = xs[k] - px, dy = ys[k] - py;
          const double d2 = dx * dx + dy * dy;
          index_out[used] = order[k];
          distance_out[used] = d2;
          used += d2 <= radius2 ? 1 : 0;
        }
      }
      nb.end[i] = static_cast<int>(used);
    }
  }
  nb.num_pairs = static_cast<int>(used);
  return nb;
}

}  // namespace optics_internal

namespace {

// The OPTICS seed list: a binary min-heap of point indices ordered by (key[i], i), with each
// point's heap position so that a lowered key moves its entry up instead of adding a new one (the
// heap never holds more than n entries).
class SeedHeap {
 public:
  explicit SeedHeap(int n) : position_(n, -1) { heap_.reserve(n); }
  bool empty() const { return heap_.empty(); }
  // Inserts i, or restores the heap order after key[i] was lowered.
  void InsertOrDecrease(int i, const std::vector<double>& key) {
    if (position_[i] < 0) {
      position_[i] = static_cast<int>(heap_.size());
      heap_.push_back(i);
    }
    SiftUp(position_[i], key);
  }
  int PopMin(const std::vector<double>& key) {
    const int top = heap_.front();
    position_[top] = -1;
    const int last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      heap_[0] = last;
      position_[last] = 0;
      SiftDown(0, key);
    }
    return top;
  }

 private:
  static bool Less(int a, int b, const std::vector<double>& key) {
    return key[a] < key[b] || (key[a] == key[b] && a < b);
  }
  void Place(int slot, int i) {
    heap_[slot] = i;
    position_[i] = slot;
  }
  void SiftUp(int slot, const std::vector<double>& key) {
    const int i = heap_[slot];
    while (slot > 0) {
      const int parent = (slot - 1) / 2;
      if (!Less(i, heap_[parent], key)) break;
      Place(slot, heap_[parent]);
      slot = parent;
    }
    Place(slot, i);
  }
  void SiftDown(int slot, const std::vector<double>& key) {
    const int i = heap_[slot];
    const int size = static_cast<int>(heap_.size());
    while (true) {
      int child = 2 * slot + 1;
      if (child >= size) break;
      if (child + 1 < size && Less(heap_[child + 1], heap_[child], key)) ++child;
      if (!Less(heap_[child], i, key)) break;
      Place(slot, heap_[child]);
      slot = child;
    }
    Place(slot, i);
  }

  std::vector<int> heap_;
  std::vector<int> position_;
};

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

  const optics_internal::Neighbourhoods nb =
      options.neighbour_index == OpticsOptions::NeighbourIndex::kCgalKdTree
          ? optics_internal::KdTreeNeighbourhoods(points, options.max_eps_m)
          : optics_internal::GridNeighbourhoods(points, options.max_eps_m);
  result.num_neighbour_pairs = nb.num_pairs;

  // Core distances: the min_samples-th smallest distance of the eps-neighbourhood (the point
  // itself counts), infinite when the neighbourhood is smaller than min_samples.
  // (sqrt is monotonic, so the k-th smallest squared distance gives the k-th smallest distance.)
  // The min_samples smallest are kept sorted in `smallest` (insertion; a row's distances are
  // mostly rejected by one comparison with the largest kept).
  const int k_core = options.min_samples;
  std::vector<double> smallest(k_core);
  for (int i = 0; i < n; ++i) {
    const int begin = nb.begin[i], end = nb.end[i];
    if (end - begin < k_core) continue;
    const double* d2 = nb.distance2_m2.get();
    int kept = 0;
    for (int k = begin; k < end; ++k) {
      const double v = d2[k];
      if (kept == k_core && !(v < smallest[k_core - 1])) continue;
      int slot = kept == k_core ? k_core - 1 : kept++;
      while (slot > 0 && smallest[slot - 1] > v) {
        smallest[slot] = smallest[slot - 1];
        --slot;
      }
      smallest[slot] = v;
    }
    result.core_distance_m[i] = Around15(std::sqrt(smallest[k_core - 1]));
  }

  // Main loop (Ankerst et al., Fig. 5 ExpandClusterOrder / Fig. 7 OrderSeeds::update). The seed
  // list is an indexed heap ordered by (reachability, index): its minimum is the unprocessed point
  // of smallest reachability, smallest index first. When it is empty, the next start point is the
  // smallest unprocessed index.
  SeedHeap seeds(n);
  std::vector<char> processed(n, 0);
  int next_start = 0;
  std::vector<double>& reach = result.reachability_m;
  for (int step = 0; step < n; ++step) {
    int p = seeds.empty() ? -1 : seeds.PopMin(reach);
    if (p < 0) {
      while (processed[next_start]) ++next_start;
      p = next_start;
    }
    processed[p] = 1;
    result.ordering.push_back(p);
    const double core = result.core_distance_m[p];
    if (core == kInfiniteDistance) continue;
    for (int k = nb.begin[p]; k < nb.end[p]; ++k) {
      const int q = nb.index[k];
      // The reachability from p is at least core: nothing to do for a point reached as well.
      if (processed[q] || reach[q] <= core) continue;
      // reachability-distance max(d, core); core is rounded already (Around15 is idempotent).
      const double d = std::sqrt(nb.distance2_m2[k]);
      const double r = d > core ? Around15(d) : core;
      if (r < reach[q]) {
        reach[q] = r;
        result.predecessor[q] = p;
        seeds.InsertOrDecrease(q, reach);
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
