// The localizer's output depends on its inputs only, not on the heap's state (node_slab.h and
// the residual removal order of SlidingWindowGraph::MarginalizeOldest).

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "localizer/slam/graph_localizer.h"
#include "localizer/slam/node_slab.h"
#include "tests/helpers/slam_scenes.h"

namespace rl::slam {
namespace {

using rl::testing::MakeStadiumScene;
using rl::testing::RunScene;
using rl::testing::SceneRunResult;
using rl::testing::SlamSceneOptions;

SceneRunResult RunOnce(const rl::testing::SlamScene& scene) {
  GraphLocalizerOptions o;
  o.initial_pose = scene.truth.front().T_map_vehicle;
  GraphLocalizer loc(o);
  loc.SetMap(scene.map);
  return RunScene(scene, &loc, /*gnss=*/true, /*observations=*/true, /*twists=*/true);
}

// Allocations of many sizes, every other one freed: later allocations land elsewhere.
std::vector<std::unique_ptr<char[]>> ShuffleTheHeap(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<size_t> size(8, 600);
  std::vector<std::unique_ptr<char[]>> kept;
  for (int i = 0; i < 20000; ++i) {
    auto block = std::make_unique<char[]>(size(rng));
    if (i % 2 == 0) kept.push_back(std::move(block));
  }
  return kept;
}

TEST(Reproducibility, SamePosesWhateverTheHeapLayout) {
  SlamSceneOptions so;
  so.seed = 11;
  so.duration_s = 40.0;
  const auto scene = MakeStadiumScene(so);
  const SceneRunResult a = RunOnce(scene);
  const auto held = ShuffleTheHeap(3);
  const SceneRunResult b = RunOnce(scene);
  ASSERT_FALSE(a.poses.empty());
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i) {
    // Bit for bit: a rounding difference grows through the association decisions.
    const SE2& pa = a.poses[i].T_map_vehicle;
    const SE2& pb = b.poses[i].T_map_vehicle;
    ASSERT_TRUE(pa.x() == pb.x() && pa.y() == pb.y() && pa.yaw() == pb.yaw())
        << "pose " << i << " at t = " << a.poses[i].t.seconds << ": " << pa.x() - pb.x() << ", "
        << pa.y() - pb.y() << ", " << pa.yaw() - pb.yaw();
    ASSERT_EQ(a.poses[i].covariance, b.poses[i].covariance) << "pose " << i;
  }
}

TEST(NodeSlab, AddressesFollowTheSequenceOfCalls) {
  struct Node {
    double x[2];
  };
  NodeSlab<Node> slab(4);
  Node* a = slab.New();
  Node* b = slab.New();
  Node* c = slab.New();
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  slab.Delete(b);
  slab.Delete(a);
  EXPECT_EQ(slab.New(), a);  // Last freed, first reused.
  Node* again = slab.New();
  EXPECT_EQ(again, b);
  EXPECT_EQ(again->x[0], 0.0);  // Value-initialised on reuse.
  Node* d = slab.New();
  EXPECT_EQ(d, c + 1);
  Node* spill = slab.New();  // Beyond the capacity: from the heap.
  EXPECT_EQ(slab.overflowed(), 1u);
  spill->x[1] = 2.0;
  slab.Delete(spill);
  EXPECT_EQ(slab.overflowed(), 0u);
  slab.Clear();
  EXPECT_EQ(slab.New(), a);
}

}  // namespace
}  // namespace rl::slam
