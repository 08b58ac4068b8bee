#pragma once

// Uniform-grid indices for the simulator's geometry queries: ray casting against segments
// (occlusion by buildings, walls and vehicles; wall sampling) and points within a radius.
// A dense grid over the world's bounding box; rays walk it cell by cell (Amanatides & Woo,
// "A fast voxel traversal algorithm", Eurographics 1987).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rl::sim {

class SegmentGrid {
 public:
  explicit SegmentGrid(double cell_m = 8.0) : cell_m_(cell_m) {}

  // Adds a segment with a caller-defined tag (what it belongs to). Call Build() afterwards.
  int Add(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int tag);
  void Build();

  struct Hit {
    double distance_m = 0.0;
    int segment = -1;
    int tag = -1;
  };
  // Nearest segment hit by the ray origin + s * direction (unit), 0 < s <= max_m.
  // Segments whose tag equals ignore_tag are skipped. Not thread-safe (a visit stamp is kept).
  bool Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_m,
            Hit* hit, int ignore_tag = -1) const;

  const Eigen::Vector2d& a(int segment) const { return a_[segment]; }
  const Eigen::Vector2d& b(int segment) const { return b_[segment]; }
  int tag(int segment) const { return tag_[segment]; }
  int size() const { return static_cast<int>(a_.size()); }

 private:
  double cell_m_;
  std::vector<Eigen::Vector2d> a_, b_;
  std::vector<int> tag_;
  Eigen::Vector2d min_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;    // CSR: segments of cell c are items_[cell_start_[c] .. c+1).
  std::vector<int> items_;
  mutable std::vector<uint32_t> visit_stamp_;
  mutable uint32_t stamp_ = 0;
};

// Ray-segment intersection: the ray parameter s (distance along the unit direction) where
// origin + s * direction meets segment a-b, or a negative value when they do not meet.
double RaySegmentDistance(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                          const Eigen::Vector2d& a, const Eigen::Vector2d& b);

class PointGrid {
 public:
  explicit PointGrid(double cell_m = 10.0) : cell_m_(cell_m) {}
  void Build(const std::vector<Eigen::Vector2d>& points);
  // Indices of the points within radius_m of centre, in increasing index order.
  void Query(const Eigen::Vector2d& centre, double radius_m, std::vector<int>* out) const;

 private:
  double cell_m_;
  std::vector<Eigen::Vector2d> points_;
  Eigen::Vector2d min_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;
  std::vector<int> items_;
};

}  // namespace rl::sim
