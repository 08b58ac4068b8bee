#include "common/landmark_class.h"

#include <gtest/gtest.h>

namespace rl {
namespace {

TEST(LandmarkClass, NamesRoundTrip) {
  for (LandmarkClass c : AllLandmarkClasses()) {
    const auto parsed = ParseLandmarkClass(LandmarkClassName(c));
    ASSERT_TRUE(parsed.has_value());
    EXPECT_EQ(*parsed, c);
  }
  EXPECT_EQ(AllLandmarkClasses().size(), static_cast<size_t>(kNumLandmarkClasses));
  EXPECT_FALSE(ParseLandmarkClass("lamp").has_value());
}

TEST(LandmarkClass, LinearClassesAreTheLineShapedOnes) {
  EXPECT_FALSE(IsLinearClass(LandmarkClass::kPole));
  EXPECT_FALSE(IsLinearClass(LandmarkClass::kCorner));
  EXPECT_TRUE(IsLinearClass(LandmarkClass::kWall));
  EXPECT_TRUE(IsLinearClass(LandmarkClass::kLaneMarking));
}

}  // namespace
}  // namespace rl
