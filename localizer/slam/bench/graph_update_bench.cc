// Graph update time at 20 Hz on a synthetic street (poles and walls seen by a radar-like
// sensor, wheel + IMU odometry, prior map), for window lengths of 30 and 50 poses.
// Counters p50_ms / p99_ms are the median and 99th percentile of single updates.

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "localizer/slam/graph_localizer.h"
#include "tests/helpers/slam_scenes.h"

namespace {

using rl::Timestamp;
using rl::slam::GraphLocalizer;
using rl::slam::GraphLocalizerOptions;

void BM_GraphUpdate20Hz(benchmark::State& state) {
  rl::testing::SlamSceneOptions so;
  so.duration_s = 120.0;
  so.observation_rate_hz = 20.0;
  const rl::testing::SlamScene scene = rl::testing::MakeStadiumScene(so);
  GraphLocalizerOptions lo;
  lo.window.max_poses = static_cast<int>(state.range(0));
  lo.initial_pose = scene.truth.front().T_map_vehicle;

  std::unique_ptr<GraphLocalizer> localizer;
  size_t twist_i = 0, batch_i = 0;
  auto reset = [&]() {
    localizer = std::make_unique<GraphLocalizer>(lo);
    localizer->SetMap(scene.map);
    twist_i = 0;
    batch_i = 0;
  };
  reset();
  std::vector<double> times_ms;
  for (auto _ : state) {
    if (batch_i >= scene.observations.size()) {
      state.PauseTiming();
      reset();
      state.ResumeTiming();
    }
    const auto& batch = scene.observations[batch_i++];
    while (twist_i < scene.twists.size() && scene.twists[twist_i].t <= batch.t) {
      localizer->AddTwist(scene.twists[twist_i++]);
    }
    localizer->AddObservations(batch);
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(localizer->Update(batch.t));
    const auto t1 = std::chrono::steady_clock::now();
    // The first two seconds fill the window; they are not the steady state.
    if (batch.t.seconds > 2.0) times_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  if (!times_ms.empty()) {
    std::sort(times_ms.begin(), times_ms.end());
    state.counters["p50_ms"] = times_ms[times_ms.size() / 2];
    state.counters["p99_ms"] = times_ms[static_cast<size_t>(0.99 * (times_ms.size() - 1))];
    state.counters["max_ms"] = times_ms.back();
  }
}
BENCHMARK(BM_GraphUpdate20Hz)->Arg(30)->Arg(40)->Arg(50)->Unit(benchmark::kMillisecond)->Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
