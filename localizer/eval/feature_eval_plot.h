#pragma once

// SVG plots of radar landmark features over the aggregated detections (written here, no
// plotting library): the detections as dots (static grey, moving orange), point features as red
// circles, line features as blue segments, optionally the true world (green) and the vehicle
// path, in one metric frame (vehicle frame of a window, or the map frame of a whole drive).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/segment.h"

namespace rl::eval {

struct FeaturePlotData {
  std::string title;
  std::string frame_label = "x (m)";        // Axis caption, e.g. "east (m)".
  std::vector<Eigen::Vector2d> static_points;
  std::vector<Eigen::Vector2d> moving_points;
  std::vector<Eigen::Vector2d> point_features;
  std::vector<Segment2> line_features;
  std::vector<Eigen::Vector2d> world_points;  // True/map point landmarks.
  std::vector<Segment2> world_lines;          // True/map linear landmarks (segments).
  std::vector<Eigen::Vector2d> parked_cars;   // Outline vertices of parked cars (closed rings
  std::vector<int> parked_car_ring_sizes;     // of the given sizes, concatenated).
  std::vector<Eigen::Vector2d> path;          // Vehicle positions.
  std::vector<std::string> notes;             // Lines of text under the title.
};

// An SVG document of about width_px pixels; the extent is that of the data (detections,
// features, path), plus a margin; world landmarks outside it are clipped.
std::string RenderFeaturePlotSvg(const FeaturePlotData& data, int width_px = 1400);

}  // namespace rl::eval
