#include "common/json.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace rl::json {
namespace {

TEST(Json, ParsesAllValueTypesAndKeepsMemberOrder) {
  auto v = Parse(R"({"b": 1, "a": [true, false, null, -2.5e3, "x\"\u00e9\n"], "c": {}})");
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  ASSERT_TRUE(v->is_object());
  EXPECT_EQ(v->as_object()[0].first, "b");
  EXPECT_EQ(v->as_object()[1].first, "a");
  const Value* a = v->Find("a");
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->size(), 5u);
  EXPECT_TRUE(a->as_array()[0].as_bool());
  EXPECT_TRUE(a->as_array()[2].is_null());
  EXPECT_EQ(a->as_array()[3].as_number(), -2500.0);
  EXPECT_EQ(a->as_array()[4].as_string(), "x\"\xc3\xa9\n");
  EXPECT_EQ(v->Find("missing"), nullptr);
}

TEST(Json, ErrorsNameLineAndColumn) {
  auto v = Parse("{\n  \"a\": 1,\n  \"b\": tru\n}");
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("line 3, column 8"), std::string::npos)
      << v.status().message();
  EXPECT_FALSE(Parse("[1, 2").ok());
  EXPECT_FALSE(Parse("{\"a\" 1}").ok());
  EXPECT_FALSE(Parse("1 2").ok());
  EXPECT_FALSE(Parse("\"abc").ok());
  EXPECT_FALSE(Parse("01x").ok());
  EXPECT_FALSE(Parse("1e999").ok());
  EXPECT_FALSE(Parse("").ok());
}

TEST(Json, RejectsHostileNestingWithoutCrashing) {
  const std::string deep(100000, '[');
  auto v = Parse(deep);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("nesting"), std::string::npos);
}

TEST(Json, NumbersRoundTripExactly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dist(-1e6, 1e6);
  for (int i = 0; i < 1000; ++i) {
    const double d = dist(rng) * std::pow(10.0, static_cast<int>(rng() % 20) - 10);
    auto back = Parse(Serialize(Value(d)));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->as_number(), d);
  }
  EXPECT_EQ(Serialize(Value(std::nan(""))), "null");
  EXPECT_EQ(Serialize(Value(3)), "3");
}

TEST(Json, SerializeThenParseIsIdentity) {
  Value doc = Value::MakeObject();
  doc["name"] = "drive \"1\"";
  doc["list"].push_back(1.5);
  doc["list"].push_back(Value::MakeObject());
  doc["flag"] = true;
  for (int indent : {-1, 2}) {
    auto back = Parse(Serialize(doc, indent));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, doc);
  }
}

TEST(Json, TypedGettersNameTheMember) {
  auto v = Parse(R"({"lat": "x"})");
  ASSERT_TRUE(v.ok());
  auto lat = GetNumber(*v, "lat");
  ASSERT_FALSE(lat.ok());
  EXPECT_NE(lat.status().message().find("'lat'"), std::string::npos);
  EXPECT_FALSE(GetString(*v, "lon").ok());
}

}  // namespace
}  // namespace rl::json
