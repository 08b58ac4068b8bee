#include "localizer/slam/map_index.h"

#include <algorithm>
#include <map>

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

namespace rl::slam {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point2 = Kernel::Point_2;
// A sample: its position and (landmark index, segment index).
using Sample = std::tuple<Point2, int, int>;
using BaseTraits = CGAL::Search_traits_2<Kernel>;
using Traits = CGAL::Search_traits_adapter<Sample, CGAL::Nth_of_tuple_property_map<0, Sample>, BaseTraits>;
using KdTree = CGAL::Kd_tree<Traits>;
using Sphere = CGAL::Fuzzy_sphere<Traits>;

}  // namespace

struct MapIndex::Tree {
  KdTree tree;
  double max_sample_gap_m = 0.0;  // Half the largest sample spacing: slack added to the radius.
};

MapIndex::MapIndex(std::vector<LocalMapLandmark> landmarks, const MapIndexOptions& options)
    : landmarks_(std::move(landmarks)), options_(options) {
  std::array<std::vector<Sample>, kNumLandmarkClasses> samples;
  std::array<double, kNumLandmarkClasses> gap{};
  for (int i = 0; i < static_cast<int>(landmarks_.size()); ++i) {
    const LocalMapLandmark& lm = landmarks_[i];
    const int c = static_cast<int>(lm.landmark_class);
    if (lm.points_m.size() == 1) {
      samples[c].emplace_back(Point2(lm.points_m[0].x(), lm.points_m[0].y()), i, -1);
      continue;
    }
    for (int k = 0; k + 1 < static_cast<int>(lm.points_m.size()); ++k) {
      const Eigen::Vector2d a = lm.points_m[k], b = lm.points_m[k + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / options_.line_sample_spacing_m)));
      gap[c] = std::max(gap[c], 0.5 * (b - a).norm() / n);
      for (int s = 0; s <= n; ++s) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / n);
        samples[c].emplace_back(Point2(p.x(), p.y()), i, k);
      }
    }
  }
  for (int c = 0; c < kNumLandmarkClasses; ++c) {
    if (samples[c].empty()) continue;
    trees_[c] = std::make_unique<Tree>();
    trees_[c]->tree.insert(samples[c].begin(), samples[c].end());
    trees_[c]->tree.build();
    trees_[c]->max_sample_gap_m = gap[c];
  }
}

MapIndex::~MapIndex() = default;

double MapIndex::SigmaOf(int landmark_index) const {
  const auto& s = landmarks_.at(landmark_index).sigma_m;
  return s.has_value() && *s > 0.0 ? *s : options_.default_sigma_m;
}

Segment2 MapIndex::SegmentOf(const MapCandidate& c) const {
  const LocalMapLandmark& lm = landmarks_.at(c.landmark_index);
  if (c.segment_index < 0) return Segment2{lm.points_m[0], lm.points_m[0]};
  return Segment2{lm.points_m[c.segment_index], lm.points_m[c.segment_index + 1]};
}

int MapIndex::FindById(const std::string& id) const {
  for (int i = 0; i < static_cast<int>(landmarks_.size()); ++i) {
    const LocalMapLandmark& l = landmarks_[i];
    if ((l.sensor_id.empty() ? l.id : l.sensor_id) == id) return i;
  }
  return -1;
}

std::vector<MapCandidate> MapIndex::Query(const Eigen::Vector2d& p, double radius_m,
                                          const std::vector<LandmarkClass>& classes) const {
  std::map<std::pair<int, int>, double> best;
  for (LandmarkClass cls : classes) {
    const auto& tree = trees_[static_cast<int>(cls)];
    if (!tree) continue;
    std::vector<Sample> found;
    const Sphere sphere(Point2(p.x(), p.y()), radius_m + tree->max_sample_gap_m, 0.0);
    tree->tree.search(std::back_inserter(found), sphere);
    for (const Sample& s : found) {
      const MapCandidate c{std::get<1>(s), std::get<2>(s), 0.0};
      const double d = SegmentOf(c).DistanceTo(p);
      if (d > radius_m) continue;
      best.emplace(std::make_pair(c.landmark_index, c.segment_index), d);
    }
  }
  std::vector<MapCandidate> out;
  for (const auto& [key, d] : best) out.push_back({key.first, key.second, d});
  std::sort(out.begin(), out.end(), [](const MapCandidate& a, const MapCandidate& b) {
    return a.distance_m < b.distance_m;
  });
  return out;
}

}  // namespace rl::slam
