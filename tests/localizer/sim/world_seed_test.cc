// drivesim --world-seed: drives with one world seed and different seeds share the world and the
// prior map (world.geojson, map.geojson) and differ in route and noise; without --world-seed the
// world follows --seed as before (the fleet experiment, deploy/experiments/fleet.sh).

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/helpers/sim_scenes.h"
#include "tests/helpers/test_paths.h"

namespace rl::sim {
namespace {

using testing::ReadFileBytes;
using testing::RunDrivesim;

std::string Generate(const std::vector<std::string>& seed_args) {
  const std::string dir = rl::testing::MakeTempDir("rl_world_seed") + "/drive";
  std::vector<std::string> args = {"--scenario", "city", "--vehicle", "car", "--duration", "4", "--out", dir};
  args.insert(args.end(), seed_args.begin(), seed_args.end());
  std::string output;
  const int rc = RunDrivesim(args, &output);
  EXPECT_EQ(rc, 0) << output;
  return dir;
}

TEST(DrivesimWorldSeed, OneWorldSeedSharesWorldAndPriorMapAcrossRoutes) {
  const std::string a = Generate({"--seed", "11", "--world-seed", "5"});
  const std::string b = Generate({"--seed", "12", "--world-seed", "5"});
  for (const std::string f : {"map.geojson", "world.geojson"}) {
    const std::string fa = ReadFileBytes(a + "/" + f);
    ASSERT_FALSE(fa.empty()) << f;
    EXPECT_TRUE(fa == ReadFileBytes(b + "/" + f)) << f << " differs between two drives of world seed 5";
  }
  for (const std::string f : {"truth.csv", "radar.csv", "gnss.csv"}) {
    EXPECT_NE(ReadFileBytes(a + "/" + f), ReadFileBytes(b + "/" + f)) << f;
  }
  EXPECT_NE(ReadFileBytes(a + "/sim.json").find("\"world_seed\": 5"), std::string::npos);
}

TEST(DrivesimWorldSeed, WithoutWorldSeedTheWorldFollowsTheSeed) {
  const std::string plain = Generate({"--seed", "5"});
  const std::string same_world = Generate({"--seed", "11", "--world-seed", "5"});
  const std::string other_world = Generate({"--seed", "11"});
  // --seed 5 alone makes the world of --world-seed 5.
  EXPECT_TRUE(ReadFileBytes(plain + "/map.geojson") == ReadFileBytes(same_world + "/map.geojson"));
  EXPECT_TRUE(ReadFileBytes(plain + "/world.geojson") == ReadFileBytes(same_world + "/world.geojson"));
  EXPECT_NE(ReadFileBytes(other_world + "/map.geojson"), ReadFileBytes(same_world + "/map.geojson"));
  // The route follows --seed only.
  EXPECT_TRUE(ReadFileBytes(other_world + "/truth.csv") != ReadFileBytes(plain + "/truth.csv"));
  EXPECT_EQ(ReadFileBytes(plain + "/sim.json").find("world_seed"), std::string::npos);
}

TEST(DrivesimWorldSeed, NegativeWorldSeedIsAnError) {
  std::string output;
  EXPECT_EQ(RunDrivesim({"--scenario", "city", "--seed", "1", "--world-seed", "-3", "--duration", "2", "--out",
                         rl::testing::MakeTempDir("rl_world_seed") + "/drive"},
                        &output),
            2);
  EXPECT_NE(output.find("--world-seed"), std::string::npos) << output;
}

}  // namespace
}  // namespace rl::sim
