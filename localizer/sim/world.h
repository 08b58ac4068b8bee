#pragma once

// The true world of a simulated drive, in the local map frame m (east, north metres): the
// landmarks (which the prior map is derived from), the static objects that are not landmarks
// (parked cars and containers, roadside scatterers), and the roads the ego vehicle drives on.
// Moving traffic lives in traffic.h. Plain data; worlds are built by world_osm.h (city),
// world_terminal.h (container terminal) and world_lanelet.h (Karlsruhe, Lanelet2).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/geodesy.h"
#include "common/landmark_class.h"
#include "common/se2.h"

namespace rl::sim {

// A point-like landmark: pole, tree, corner.
struct PointLandmark {
  std::string id;
  LandmarkClass landmark_class = LandmarkClass::kPole;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double radius_m = 0.1;           // Trunk/pole radius: radar and lidar hits lie on its surface.
};

// A linear landmark: wall face, fence, curb, guard rail, lane marking (polyline in frame m).
struct LineLandmark {
  std::string id;
  LandmarkClass landmark_class = LandmarkClass::kWall;
  std::vector<Eigen::Vector2d> points_m;
  bool occludes = true;            // Blocks radar and lidar rays (buildings, walls, containers).
};

// A static box that is not a map landmark (parked car, parked container, parked trailer).
struct StaticBox {
  std::string id;
  std::string kind;                // "parked_car", "parked_container", "parked_trailer".
  SE2 T_map_box;                   // Centre and heading.
  double length_m = 4.5;
  double width_m = 1.8;
};

// A scatterer that is neither a landmark nor an object: kerb stones, bushes, bicycle stands,
// ground returns. It gives weak static radar detections and no lidar landmark.
struct Scatterer {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double strength = 1.0;           // Scales the detection probability (0..1).
};

// A road centreline the route is planned on.
struct Road {
  std::string id;
  std::string highway;             // OSM highway value or "terminal_lane", "lanelet".
  std::vector<Eigen::Vector2d> points_m;
  double width_m = 7.0;            // Kerb to kerb.
  double speed_limit_mps = 13.9;
  bool two_way = true;             // Ego keeps right of the centreline on two-way roads.
  bool lane_markings = false;      // Whether the world carries painted lines along it.
};

struct World {
  std::string name;                // "city", "terminal", "karlsruhe".
  LatLon origin;                   // Origin of frame m (drive.json origin).
  std::vector<PointLandmark> points;
  std::vector<LineLandmark> lines;
  std::vector<StaticBox> boxes;
  std::vector<Scatterer> scatterers;
  std::vector<Road> roads;
  // When true, roads are directed (a lanelet's centreline runs in its driving direction, one
  // way) and a route follows consecutive roads whose ends meet.
  bool directed_roads = false;
};

// The four corners of a box in frame m, counter-clockwise.
std::vector<Eigen::Vector2d> BoxCorners(const SE2& T_map_box, double length_m, double width_m);

}  // namespace rl::sim
