#include "localizer/sim/prior_map.h"

#include <cmath>

#include "localizer/sim/rng.h"

namespace rl::sim {

Status MapErrorOptions::Validate() const {
  for (double r : {missing_rate, gone_rate, moved_rate}) {
    if (!(r >= 0.0 && r <= 0.5)) return InvalidArgumentError("map errors: rates must be in [0, 0.5]");
  }
  if (!(sigma_m > 0.0 && sigma_m < 5.0)) return InvalidArgumentError("map errors: sigma_m must be in (0, 5)");
  if (!(moved_min_m >= 0.0 && moved_max_m >= moved_min_m)) return InvalidArgumentError("map errors: bad moved range");
  return Status::Ok();
}

PriorMapResult ApplyMapErrors(World* world, const MapErrorOptions& o, uint64_t seed) {
  Rng rng(seed, 0x6d617073ull);
  PriorMapResult result;
  auto noisy = [&](std::vector<Eigen::Vector2d> pts) {
    // A surveyed landmark is shifted as a whole, plus a little shape noise per vertex.
    const Eigen::Vector2d shift(rng.Normal(0.0, o.sigma_m), rng.Normal(0.0, o.sigma_m));
    for (auto& p : pts) p += shift + Eigen::Vector2d(rng.Normal(0.0, 0.2 * o.sigma_m), rng.Normal(0.0, 0.2 * o.sigma_m));
    return pts;
  };
  auto moved_offset = [&]() {
    const double d = rng.Uniform(o.moved_min_m, o.moved_max_m), a = rng.Uniform(-M_PI, M_PI);
    return Eigen::Vector2d(d * std::cos(a), d * std::sin(a));
  };
  // Decide per landmark: 0 normal, 1 missing from map, 2 gone from world, 3 moved in world.
  // Buildings do not move or vanish: walls and corners only get noise or go missing.
  auto decide = [&](LandmarkClass c) {
    const double u = rng.Uniform();
    if (c == LandmarkClass::kCorner || c == LandmarkClass::kWall || c == LandmarkClass::kLaneMarking ||
        c == LandmarkClass::kCurb) {
      return u < o.missing_rate ? 1 : 0;
    }
    if (u < o.missing_rate) return 1;
    if (u < o.missing_rate + o.gone_rate) return 2;
    if (u < o.missing_rate + o.gone_rate + o.moved_rate) return 3;
    return 0;
  };
  std::vector<PointLandmark> points;
  for (auto& p : world->points) {
    const int d = decide(p.landmark_class);
    PriorLandmark m{p.id, p.landmark_class, noisy({p.position_m}), o.sigma_m, d == 2};
    if (d != 1) result.map.push_back(m);
    if (d == 2) {
      result.gone.push_back(m);
      continue;
    }
    if (d == 3) p.position_m += moved_offset();
    points.push_back(p);
    result.status.push_back({p.id, d != 1, d == 3});
  }
  world->points = std::move(points);
  std::vector<LineLandmark> lines;
  for (auto& l : world->lines) {
    if (l.landmark_class == LandmarkClass::kLaneMarking && !o.include_lane_markings) {
      lines.push_back(l);
      result.status.push_back({l.id, false, false});
      continue;
    }
    const int d = decide(l.landmark_class);
    PriorLandmark m{l.id, l.landmark_class, noisy(l.points_m), o.sigma_m, d == 2};
    if (d != 1) result.map.push_back(m);
    if (d == 2) {
      result.gone.push_back(m);
      continue;
    }
    if (d == 3) {
      const Eigen::Vector2d off = moved_offset();
      for (auto& p : l.points_m) p += off;
    }
    lines.push_back(l);
    result.status.push_back({l.id, d != 1, d == 3});
  }
  world->lines = std::move(lines);
  return result;
}

}  // namespace rl::sim
