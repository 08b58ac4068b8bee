#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rl {

// The semantic classes of the one landmark map (drive-log spec, "Landmark map").
enum class LandmarkClass {
  kPole = 0,        // Street lamp, sign post, traffic light, bollard, mast.
  kTree = 1,
  kCorner = 2,      // Building corner.
  kWall = 3,
  kFence = 4,
  kCurb = 5,
  kGuardrail = 6,
  kLaneMarking = 7,
};

inline constexpr int kNumLandmarkClasses = 8;

// "pole", "tree", ..., "lane_marking".
std::string_view LandmarkClassName(LandmarkClass c);
std::optional<LandmarkClass> ParseLandmarkClass(std::string_view name);
const std::vector<LandmarkClass>& AllLandmarkClasses();

// Point classes are stored as a Point; linear classes as a polyline.
bool IsLinearClass(LandmarkClass c);

}  // namespace rl
