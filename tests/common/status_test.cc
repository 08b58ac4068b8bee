#include "common/status.h"

#include <gtest/gtest.h>

namespace rl {
namespace {

StatusOr<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgumentError("value " + std::to_string(v) + " is not positive");
  return v;
}

Status UseIt(int v, int* out) {
  RL_ASSIGN_OR_RETURN(*out, ParsePositive(v));
  return Status::Ok();
}

TEST(Status, CarriesCodeAndMessage) {
  const Status s = NotFoundError("tile 42");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kNotFound);
  EXPECT_EQ(s.ToString(), "NOT_FOUND: tile 42");
  EXPECT_EQ(s.WithContext("GET /api/v1/tiles/42").message(), "GET /api/v1/tiles/42: tile 42");
}

TEST(StatusOr, PropagatesErrorsThroughMacros) {
  int out = 0;
  EXPECT_TRUE(UseIt(3, &out).ok());
  EXPECT_EQ(out, 3);
  const Status s = UseIt(-1, &out);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("-1"), std::string::npos);
}

TEST(StatusOrDeathTest, ValueOfAnErrorAborts) {
  StatusOr<int> bad = InternalError("boom");
  EXPECT_DEATH((void)bad.value(), "boom");
}

}  // namespace
}  // namespace rl
