#include "localizer/sim/scene.h"

#include <cmath>

namespace rl::sim {
namespace {

SurfaceInfo LineInfo(const LineLandmark& line, int index) {
  SurfaceInfo s;
  s.kind = SurfaceInfo::Kind::kLandmarkLine;
  s.index = index;
  s.landmark_class = line.landmark_class;
  s.opaque = line.occludes;
  switch (line.landmark_class) {
    case LandmarkClass::kWall: s.reflectivity = 1.0; s.rcs_dbsm = 5.0; break;
    case LandmarkClass::kFence: s.reflectivity = 0.35; s.rcs_dbsm = -5.0; break;
    case LandmarkClass::kGuardrail: s.reflectivity = 0.5; s.rcs_dbsm = 0.0; break;
    case LandmarkClass::kCurb: s.reflectivity = 0.12; s.rcs_dbsm = -12.0; break;
    default: s.reflectivity = 0.0; s.rcs_dbsm = -20.0; break;  // Lane markings: invisible to radar.
  }
  return s;
}

}  // namespace

Scene::Scene(const World& world) : world_(&world), grid_(8.0) {
  for (size_t i = 0; i < world.lines.size(); ++i) {
    const auto& line = world.lines[i];
    if (line.landmark_class == LandmarkClass::kLaneMarking) continue;
    const int tag = static_cast<int>(surfaces_.size());
    surfaces_.push_back(LineInfo(line, static_cast<int>(i)));
    for (size_t k = 1; k < line.points_m.size(); ++k) grid_.Add(line.points_m[k - 1], line.points_m[k], tag);
  }
  for (size_t i = 0; i < world.boxes.size(); ++i) {
    const auto& box = world.boxes[i];
    SurfaceInfo s;
    s.kind = SurfaceInfo::Kind::kStaticBox;
    s.index = static_cast<int>(i);
    s.reflectivity = 0.8;
    s.rcs_dbsm = 10.0;
    const int tag = static_cast<int>(surfaces_.size());
    surfaces_.push_back(s);
    const auto c = BoxCorners(box.T_map_box, box.length_m, box.width_m);
    for (size_t k = 0; k < 4; ++k) grid_.Add(c[k], c[(k + 1) % 4], tag);
  }
  grid_.Build();
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : world.points) pts.push_back(p.position_m);
  point_grid_.Build(pts);
  pts.clear();
  for (const auto& s : world.scatterers) pts.push_back(s.position_m);
  scatterer_grid_.Build(pts);
}

void Scene::SetMovers(const std::vector<MovingBox>& movers) {
  movers_ = movers;
  mover_a_.clear();
  mover_b_.clear();
  mover_of_.clear();
  mover_info_.clear();
  for (size_t i = 0; i < movers.size(); ++i) {
    SurfaceInfo info;
    info.kind = SurfaceInfo::Kind::kMovingBox;
    info.index = static_cast<int>(i);
    info.reflectivity = movers[i].reflectivity;
    info.rcs_dbsm = 10.0;
    mover_info_.push_back(info);
    const auto c = BoxCorners(movers[i].T_map_box, movers[i].length_m, movers[i].width_m);
    for (size_t k = 0; k < 4; ++k) {
      mover_a_.push_back(c[k]);
      mover_b_.push_back(c[(k + 1) % 4]);
      mover_of_.push_back(static_cast<int>(i));
    }
  }
}

bool Scene::CastOnce(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_m,
                     RayHit* hit) const {
  SegmentGrid::Hit h;
  bool found = grid_.Cast(origin, direction, max_m, &h);
  double best = found ? h.distance_m : max_m;
  int best_mover_segment = -1;
  for (size_t k = 0; k < mover_a_.size(); ++k) {
    const double s = RaySegmentDistance(origin, direction, mover_a_[k], mover_b_[k]);
    if (s > 0.0 && s < best) {
      best = s;
      best_mover_segment = static_cast<int>(k);
    }
  }
  Eigen::Vector2d a, b;
  if (best_mover_segment >= 0) {
    hit->surface = -(1 + mover_of_[best_mover_segment]);
    hit->info = &mover_info_[mover_of_[best_mover_segment]];
    a = mover_a_[best_mover_segment];
    b = mover_b_[best_mover_segment];
  } else if (found) {
    hit->surface = h.tag;
    hit->info = &surfaces_[h.tag];
    a = grid_.a(h.segment);
    b = grid_.b(h.segment);
  } else {
    return false;
  }
  hit->distance_m = best;
  hit->point_m = origin + best * direction;
  const Eigen::Vector2d e = (b - a).normalized();
  hit->cos_incidence = std::abs(direction.x() * -e.y() + direction.y() * e.x());
  return true;
}

void Scene::CastThrough(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_m,
                        int max_hits, std::vector<RayHit>* hits) const {
  hits->clear();
  Eigen::Vector2d o = origin;
  double travelled = 0.0;
  while (static_cast<int>(hits->size()) < max_hits) {
    RayHit hit;
    if (!CastOnce(o, direction, max_m - travelled, &hit)) return;
    hit.distance_m += travelled;
    hits->push_back(hit);
    if (hit.info->opaque) return;
    // Continue just beyond the transparent surface.
    travelled = hit.distance_m + 1e-3;
    o = origin + travelled * direction;
  }
}

bool Scene::Occluded(const Eigen::Vector2d& origin, const Eigen::Vector2d& target, double margin_m) const {
  const Eigen::Vector2d d = target - origin;
  const double dist = d.norm();
  if (dist <= margin_m) return false;
  const Eigen::Vector2d u = d / dist;
  Eigen::Vector2d o = origin;
  double travelled = 0.0;
  for (int k = 0; k < 4; ++k) {
    RayHit hit;
    if (!CastOnce(o, u, dist - margin_m - travelled, &hit)) return false;
    if (hit.info->opaque) return true;
    travelled += hit.distance_m + 1e-3;
    o = origin + travelled * u;
  }
  return false;
}

std::vector<Eigen::Vector2d> BoxCorners(const SE2& T_map_box, double length_m, double width_m) {
  const double hl = 0.5 * length_m, hw = 0.5 * width_m;
  return {T_map_box * Eigen::Vector2d(hl, hw), T_map_box * Eigen::Vector2d(-hl, hw),
          T_map_box * Eigen::Vector2d(-hl, -hw), T_map_box * Eigen::Vector2d(hl, -hw)};
}

}  // namespace rl::sim
