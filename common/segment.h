#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace rl {

// A 2D line segment from `a` to `b`, in whatever frame its owner names.
struct Segment2 {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();

  double Length() const { return (b - a).norm(); }
  Eigen::Vector2d Direction() const {
    const Eigen::Vector2d d = b - a;
    const double n = d.norm();
    return n > 0.0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d(1.0, 0.0);
  }
  // Unit normal, the direction rotated +90 degrees.
  Eigen::Vector2d Normal() const {
    const Eigen::Vector2d d = Direction();
    return {-d.y(), d.x()};
  }
  // Line angle in [0, pi): segments are undirected for association.
  double UndirectedAngle() const {
    double ang = std::atan2(b.y() - a.y(), b.x() - a.x());
    if (ang < 0.0) ang += M_PI;
    if (ang >= M_PI) ang -= M_PI;
    return ang;
  }
  // Closest point of the segment to p.
  Eigen::Vector2d ClosestPoint(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = b - a;
    const double len2 = d.squaredNorm();
    if (len2 <= 0.0) return a;
    const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
    return a + t * d;
  }
  double DistanceTo(const Eigen::Vector2d& p) const { return (p - ClosestPoint(p)).norm(); }
  // Signed distance of p to the infinite line through the segment (positive on the normal side).
  double SignedLineDistance(const Eigen::Vector2d& p) const { return Normal().dot(p - a); }
};

// Smallest difference between two undirected line angles, in [0, pi/2].
inline double UndirectedAngleDifference(double a_rad, double b_rad) {
  double d = std::fmod(std::abs(a_rad - b_rad), M_PI);
  return std::min(d, M_PI - d);
}

}  // namespace rl
