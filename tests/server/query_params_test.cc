#include "server/query_params.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rl::server {
namespace {

TEST(QueryParams, FiniteDoubleAcceptsDecimalAndRejectsEverythingElse) {
  EXPECT_DOUBLE_EQ(*ParseFiniteDouble("53.5", "lat"), 53.5);
  EXPECT_DOUBLE_EQ(*ParseFiniteDouble("-9.95", "lon"), -9.95);
  EXPECT_DOUBLE_EQ(*ParseFiniteDouble("+1e2", "x"), 100.0);
  for (const char* bad : {"", "abc", "1.5x", " 1", "1 ", "nan", "NaN", "inf", "-inf", "1e999",
                          "0x10", "--1", "+"}) {
    const StatusOr<double> v = ParseFiniteDouble(bad, "lat");
    ASSERT_FALSE(v.ok()) << "'" << bad << "'";
    EXPECT_EQ(v.status().code(), Status::Code::kInvalidArgument);
    EXPECT_NE(v.status().message().find("lat"), std::string::npos) << v.status().message();
  }
}

TEST(QueryParams, IntegersAreStrict) {
  EXPECT_EQ(*ParseInt64("42", "since"), 42);
  EXPECT_EQ(*ParseInt64("-3", "since"), -3);
  EXPECT_EQ(*ParseUint64("18446744073709551615", "id"), 18446744073709551615ull);
  for (const char* bad : {"", "4.2", "1e3", "abc", "99999999999999999999", " 1"}) {
    EXPECT_FALSE(ParseInt64(bad, "since").ok()) << bad;
  }
  EXPECT_FALSE(ParseUint64("-1", "id").ok());
  EXPECT_NE(ParseInt64("4.2", "since").status().message().find("'4.2' is not an integer"),
            std::string::npos);
}

TEST(QueryParams, BboxParsesInGeoJsonOrder) {
  const StatusOr<mapdb::GeoBox> box = ParseBbox("9.94,53.56,9.97,53.59");
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  EXPECT_DOUBLE_EQ(box->min_lon_deg, 9.94);
  EXPECT_DOUBLE_EQ(box->min_lat_deg, 53.56);
  EXPECT_DOUBLE_EQ(box->max_lon_deg, 9.97);
  EXPECT_DOUBLE_EQ(box->max_lat_deg, 53.59);
}

TEST(QueryParams, BadBboxesNameTheFieldAndTheProblem) {
  struct Case {
    const char* text;
    const char* expected;
  };
  for (const Case& c : std::vector<Case>{
           {"1,2,3", "four numbers"},
           {"1,2,3,4,5", "four numbers"},
           {"", "four numbers"},
           {"a,2,3,4", "bbox.minlon: 'a' is not a number"},
           {"1,nan,3,4", "bbox.minlat: 'nan' is not a finite number"},
           {"1,2,inf,4", "bbox.maxlon: 'inf' is not a finite number"},
           {"1,2,3,", "bbox.maxlat: empty value"},
           {"-181,0,1,1", "outside [-180, 180]"},
           {"0,-91,1,1", "outside [-90, 90]"},
           {"10,0,9,1", "antimeridian"},
           {"0,2,1,1", "minlat > maxlat"},
       }) {
    const StatusOr<mapdb::GeoBox> box = ParseBbox(c.text);
    ASSERT_FALSE(box.ok()) << c.text;
    EXPECT_NE(box.status().message().find(c.expected), std::string::npos)
        << c.text << " -> " << box.status().message();
  }
}

TEST(QueryParams, AreaOfAOneKilometreBox) {
  // 0.009 deg latitude is ~1 km; at 60 N a degree of longitude is half as long as at the equator.
  mapdb::GeoBox box{0.0, 59.9955, 0.018, 60.0045};
  EXPECT_NEAR(BoxAreaKm2(box), 1.0, 0.01);
}

TEST(QueryParams, UnknownAndRepeatedKeysAreRejected) {
  Request r;
  r.query = {{"bbox", "1,2,3,4"}, {"format", "json"}};
  EXPECT_TRUE(CheckQueryKeys(r, {"bbox", "format"}).ok());
  r.query.push_back({"bboxx", "1"});
  const Status unknown = CheckQueryKeys(r, {"bbox", "format"});
  EXPECT_NE(unknown.message().find("unknown query parameter 'bboxx'; this endpoint takes bbox, "
                                   "format"),
            std::string::npos)
      << unknown.message();
  r.query = {{"bbox", "1,2,3,4"}, {"bbox", "5,6,7,8"}};
  EXPECT_NE(CheckQueryKeys(r, {"bbox"}).message().find("more than once"), std::string::npos);
}

TEST(QueryParams, LongValuesAreCutInMessages) {
  const std::string huge(5000, '9');
  const StatusOr<double> v = ParseFiniteDouble(huge + "x", "lat");
  ASSERT_FALSE(v.ok());
  EXPECT_LT(v.status().message().size(), 200u);
}

}  // namespace
}  // namespace rl::server
