// The mapctl command, run as a child process, with the sqlite3 and ogrinfo tools as oracles.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/helpers/test_paths.h"

namespace rl {
namespace {

struct ShellResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr.
};

ShellResult Shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Mapctl() { return testing::BinaryDir() + "/bin/mapctl"; }

TEST(Mapctl, HelpListsCommandsAndEachCommandHasHelp) {
  const ShellResult top = Shell(Mapctl() + " --help");
  EXPECT_EQ(top.exit_code, 0);
  for (const char* c : {"import", "export", "stats", "migrate", "bench-scale"}) {
    EXPECT_NE(top.output.find(c), std::string::npos) << c;
    const ShellResult sub = Shell(Mapctl() + " " + c + " --help");
    EXPECT_EQ(sub.exit_code, 0) << c;
    EXPECT_NE(sub.output.find("--"), std::string::npos) << c;
  }
  EXPECT_EQ(Shell(Mapctl() + " frobnicate").exit_code, 2);
  EXPECT_EQ(Shell(Mapctl()).exit_code, 2);
  const ShellResult missing = Shell(Mapctl() + " import /nonexistent.geojson");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("db"), std::string::npos);
}

TEST(Mapctl, ImportStatsExportAndOgrinfoReadsTheExport) {
  RL_REQUIRE_SHARED_DATA();
  const std::string dir = testing::MakeTempDir("rl_mapctl");
  const std::string db = dir + "/map.sqlite";
  const std::string osm = testing::SharedDataDir() + "/lanelet2_mapping_example/mapping_example.osm";
  const ShellResult import = Shell(Mapctl() + " import --db " + db + " " + osm);
  ASSERT_EQ(import.exit_code, 0) << import.output;
  EXPECT_NE(import.output.find("format: lanelet2"), std::string::npos);
  EXPECT_NE(import.output.find("added 584"), std::string::npos) << import.output;
  EXPECT_NE(import.output.find("skipped"), std::string::npos);
  const ShellResult again = Shell(Mapctl() + " import --quiet --db " + db + " " + osm);
  EXPECT_NE(again.output.find("added 0, modified 0, unchanged 584"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("map unchanged"), std::string::npos);

  const ShellResult stats = Shell(Mapctl() + " stats --db " + db);
  ASSERT_EQ(stats.exit_code, 0) << stats.output;
  EXPECT_NE(stats.output.find("revision:       1"), std::string::npos) << stats.output;
  EXPECT_NE(stats.output.find("curb                   325"), std::string::npos) << stats.output;

  // The count in the database, seen by the sqlite3 tool.
  EXPECT_EQ(Shell("sqlite3 " + db + " 'SELECT count(*) FROM landmarks WHERE class = 5'").output, "325\n");

  const std::string out = dir + "/export.geojson";
  const ShellResult exp = Shell(Mapctl() + " export --db " + db + " --out " + out);
  ASSERT_EQ(exp.exit_code, 0) << exp.output;
  const ShellResult ogr = Shell("ogrinfo -ro -so -al " + out);
  ASSERT_EQ(ogr.exit_code, 0) << ogr.output;
  EXPECT_NE(ogr.output.find("Feature Count: 584"), std::string::npos) << ogr.output;
  EXPECT_NE(ogr.output.find("class: String"), std::string::npos) << ogr.output;
  // A box around part of the map, and one class.
  const std::string part = dir + "/part.geojson";
  ASSERT_EQ(Shell(Mapctl() + " export --db " + db + " --out " + part +
                  " --bbox 8.41,49.0,8.43,49.02 --class curb").exit_code, 0);
  const ShellResult ogr_part = Shell("ogrinfo -ro -al -q " + part + " -sql \"SELECT count(*) AS n FROM part WHERE class = 'curb'\"");
  EXPECT_NE(ogr_part.output.find("n (Integer) = "), std::string::npos) << ogr_part.output;
  const ShellResult ogr_all = Shell("ogrinfo -ro -so -al " + part);
  EXPECT_EQ(ogr_all.output.find("Feature Count: 584"), std::string::npos);
  EXPECT_NE(ogr_all.output.find("Feature Count: "), std::string::npos);
}

TEST(Mapctl, BadInputGivesAnErrorNotACrash) {
  const std::string dir = testing::MakeTempDir("rl_mapctl");
  const std::string bad = dir + "/bad.geojson";
  std::ofstream(bad) << "{\"type\": \"FeatureCollection\",\n\"features\": [\n{oops}]}\n";
  const ShellResult r = Shell(Mapctl() + " import --db " + dir + "/m.sqlite " + bad);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("line 3"), std::string::npos) << r.output;
  EXPECT_EQ(Shell(Mapctl() + " export --db " + dir + "/m.sqlite --out x --bbox 1,2,3").exit_code, 2);
  const ShellResult stats = Shell(Mapctl() + " stats --db " + dir + "/none.sqlite");
  EXPECT_EQ(stats.exit_code, 1);
  EXPECT_NE(stats.output.find("does not exist"), std::string::npos);
}

}  // namespace
}  // namespace rl
