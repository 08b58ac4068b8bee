#include "common/flags.h"

#include <gtest/gtest.h>

namespace rl {
namespace {

TEST(FlagParser, ParsesAllKindsAndForms) {
  std::string drive, out = "default";
  double rate = 20.0;
  int64_t seed = 1;
  bool verbose = false;
  std::string file;
  FlagParser p("tool", "does things");
  p.AddString("drive", &drive, "drive folder", true);
  p.AddString("out", &out, "output");
  p.AddDouble("rate", &rate, "Hz");
  p.AddInt("seed", &seed, "seed");
  p.AddBool("verbose", &verbose, "talk");
  p.AddPositional("FILE", &file, "input", false);
  const char* argv[] = {"tool", "--drive", "d1", "--rate=12.5", "--seed", "-3", "--verbose", "f.txt"};
  bool help = false;
  ASSERT_TRUE(p.Parse(8, argv, &help).ok());
  EXPECT_FALSE(help);
  EXPECT_EQ(drive, "d1");
  EXPECT_EQ(out, "default");
  EXPECT_EQ(rate, 12.5);
  EXPECT_EQ(seed, -3);
  EXPECT_TRUE(verbose);
  EXPECT_EQ(file, "f.txt");
  EXPECT_TRUE(p.WasSet("rate"));
  EXPECT_FALSE(p.WasSet("out"));
}

TEST(FlagParser, ReportsBadInputByFlagName) {
  std::string drive;
  double rate = 1.0;
  FlagParser p("tool", "x");
  p.AddString("drive", &drive, "d", true);
  p.AddDouble("rate", &rate, "r");
  bool help = false;
  const char* missing[] = {"tool"};
  EXPECT_NE(p.Parse(1, missing, &help).message().find("--drive"), std::string::npos);
  const char* bad_number[] = {"tool", "--drive", "x", "--rate", "fast"};
  EXPECT_NE(p.Parse(5, bad_number, &help).message().find("'fast'"), std::string::npos);
  const char* nan[] = {"tool", "--drive", "x", "--rate", "nan"};
  EXPECT_FALSE(p.Parse(5, nan, &help).ok());
  const char* unknown[] = {"tool", "--drive", "x", "--bogus"};
  EXPECT_NE(p.Parse(4, unknown, &help).message().find("--bogus"), std::string::npos);
  const char* no_value[] = {"tool", "--drive"};
  EXPECT_FALSE(p.Parse(2, no_value, &help).ok());
}

TEST(FlagParser, HelpShortCircuitsRequiredFlags) {
  std::string drive;
  FlagParser p("tool", "Summary line.");
  p.AddString("drive", &drive, "the drive folder", true);
  const char* argv[] = {"tool", "--help"};
  bool help = false;
  ASSERT_TRUE(p.Parse(2, argv, &help).ok());
  EXPECT_TRUE(help);
  EXPECT_NE(p.Usage().find("--drive"), std::string::npos);
  EXPECT_NE(p.Usage().find("Summary line."), std::string::npos);
}

TEST(ParseNumberList, ChecksCountAndNumbers) {
  auto ok = ParseNumberList("9.9, 53.5,10,53.6", "bbox", 4);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ((*ok)[1], 53.5);
  EXPECT_FALSE(ParseNumberList("1,2,3", "bbox", 4).ok());
  EXPECT_FALSE(ParseNumberList("1,x,3,4", "bbox", 4).ok());
  EXPECT_EQ(SplitList(" a, ,b ,c").size(), 3u);
}

}  // namespace
}  // namespace rl
