#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "common/status.h"

namespace rl {

// A WGS84 geographic position in degrees.
struct LatLon {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

// Checks that a WGS84 position is finite and in range (|lat| <= 90, |lon| <= 180).
Status ValidateLatLon(const LatLon& p);

// A projection between WGS84 and a metric east/north frame, computed by PROJ.
// Not thread-safe: one instance per thread (each owns its PROJ context).
class Projection {
 public:
  // The local map frame `m` of a drive (drive-log spec, "Frames and units"):
  // +proj=tmerc +lat_0=<lat> +lon_0=<lon> +k_0=1 +x_0=0 +y_0=0 +ellps=WGS84.
  static StatusOr<std::unique_ptr<Projection>> LocalTransverseMercator(const LatLon& origin);
  // UTM in the given zone (1-60), northern or southern hemisphere, on WGS84 (EPSG:326zz/327zz).
  static StatusOr<std::unique_ptr<Projection>> Utm(int zone, bool north);
  // The UTM zone that holds a position (standard 6-degree zones; no Norway/Svalbard exceptions).
  static int UtmZoneFor(const LatLon& p);
  // Any PROJ pipeline definition from geographic lon/lat degrees to a projected frame.
  static StatusOr<std::unique_ptr<Projection>> FromProjString(const std::string& proj_string);

  ~Projection();
  Projection(const Projection&) = delete;
  Projection& operator=(const Projection&) = delete;

  // WGS84 -> metric (east_m, north_m).
  StatusOr<Eigen::Vector2d> Forward(const LatLon& p) const;
  // Metric (east_m, north_m) -> WGS84.
  StatusOr<LatLon> Inverse(const Eigen::Vector2d& east_north_m) const;

  const std::string& definition() const { return definition_; }

 private:
  struct Impl;
  explicit Projection(std::unique_ptr<Impl> impl, std::string definition);
  std::unique_ptr<Impl> impl_;
  std::string definition_;
};

// The PROJ string of a drive's local frame (for documentation, logs and the cs2cs test).
std::string LocalTransverseMercatorDefinition(const LatLon& origin);

}  // namespace rl
