#include "common/landmark_class.h"

namespace rl {

std::string_view LandmarkClassName(LandmarkClass c) {
  switch (c) {
    case LandmarkClass::kPole: return "pole";
    case LandmarkClass::kTree: return "tree";
    case LandmarkClass::kCorner: return "corner";
    case LandmarkClass::kWall: return "wall";
    case LandmarkClass::kFence: return "fence";
    case LandmarkClass::kCurb: return "curb";
    case LandmarkClass::kGuardrail: return "guardrail";
    case LandmarkClass::kLaneMarking: return "lane_marking";
  }
  return "unknown";
}

std::optional<LandmarkClass> ParseLandmarkClass(std::string_view name) {
  for (LandmarkClass c : AllLandmarkClasses()) {
    if (LandmarkClassName(c) == name) return c;
  }
  return std::nullopt;
}

const std::vector<LandmarkClass>& AllLandmarkClasses() {
  static const std::vector<LandmarkClass> kAll = {
      LandmarkClass::kPole,  LandmarkClass::kTree,  LandmarkClass::kCorner,
      LandmarkClass::kWall,  LandmarkClass::kFence, LandmarkClass::kCurb,
      LandmarkClass::kGuardrail, LandmarkClass::kLaneMarking};
  return kAll;
}

bool IsLinearClass(LandmarkClass c) {
  switch (c) {
    case LandmarkClass::kPole:
    case LandmarkClass::kTree:
    case LandmarkClass::kCorner:
      return false;
    default:
      return true;
  }
}

}  // namespace rl
