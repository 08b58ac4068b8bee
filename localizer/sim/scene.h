#pragma once

// The static geometry of a world prepared for the sensor models: a segment grid of every
// surface (building walls, walls, fences, curbs, guard rails, parked boxes) for ray casting,
// and point grids of the point landmarks and scatterers. Moving boxes are added per scan.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/landmark_class.h"
#include "localizer/sim/spatial_index.h"
#include "localizer/sim/traffic.h"
#include "localizer/sim/world.h"

namespace rl::sim {

// What a surface segment belongs to.
struct SurfaceInfo {
  enum class Kind { kLandmarkLine, kStaticBox, kMovingBox };
  Kind kind = Kind::kLandmarkLine;
  int index = -1;                  // Into World::lines, World::boxes or the scan's movers.
  LandmarkClass landmark_class = LandmarkClass::kWall;
  bool opaque = true;              // Stops the ray (fences, curbs, guard rails let it through).
  double reflectivity = 1.0;       // Scales the radar detection probability.
  double rcs_dbsm = 5.0;
};

// One intersection of a ray with a surface.
struct RayHit {
  double distance_m = 0.0;
  Eigen::Vector2d point_m = Eigen::Vector2d::Zero();
  double cos_incidence = 1.0;      // |cos| of the angle between ray and surface normal.
  int surface = -1;                // Index into Scene::surfaces() or, for movers, -(1 + k).
  const SurfaceInfo* info = nullptr;
};

class Scene {
 public:
  explicit Scene(const World& world);

  const World& world() const { return *world_; }
  const std::vector<SurfaceInfo>& surfaces() const { return surfaces_; }
  const PointGrid& point_grid() const { return point_grid_; }
  const PointGrid& scatterer_grid() const { return scatterer_grid_; }

  // Sets the moving boxes of the current time (their edges take part in ray casting).
  void SetMovers(const std::vector<MovingBox>& movers);
  const std::vector<MovingBox>& movers() const { return movers_; }

  // Walks a ray from origin (unit direction) up to max_m: appends the hits on transparent
  // surfaces and ends with the first opaque one. At most max_hits.
  void CastThrough(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_m,
                   int max_hits, std::vector<RayHit>* hits) const;
  // True when an opaque surface or a mover lies on the line of sight to target closer than
  // the target by more than margin_m.
  bool Occluded(const Eigen::Vector2d& origin, const Eigen::Vector2d& target, double margin_m) const;

 private:
  bool CastOnce(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_m,
                RayHit* hit) const;

  const World* world_;
  SegmentGrid grid_;
  std::vector<SurfaceInfo> surfaces_;
  std::vector<MovingBox> movers_;
  std::vector<Eigen::Vector2d> mover_a_, mover_b_;
  std::vector<int> mover_of_;
  std::vector<SurfaceInfo> mover_info_;  // One per mover.
  PointGrid point_grid_;
  PointGrid scatterer_grid_;
};

}  // namespace rl::sim
