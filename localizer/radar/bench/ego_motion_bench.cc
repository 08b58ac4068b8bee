// One odometry cycle (Steps 1-3a + 4a) with 6 radars and 100-200 detections each, 20 % movers,
// unsynchronised scans, as the paper's car sees them. Run with
//   radar_odometry_bench --benchmark_repetitions=30 --benchmark_report_aggregates_only=true
// and read the median; the counters give the median and p99 of one cycle's CPU time of this
// thread (median_ms, p99_ms: not inflated by other processes on a shared machine) and the p99 of
// its wall time (p99_wall_ms).

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

#include <benchmark/benchmark.h>

#include "localizer/radar/ego_motion_tracker.h"
#include "tests/helpers/radar_scene.h"

namespace {

using rl::radar::RadarOdometry;

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}
using rl::radar::RadarOdometryOptions;

struct Fixture {
  rl::testing::SyntheticDrive drive;
  std::vector<rl::radar::RadarSensor> sensors;
  explicit Fixture(int detections, RadarOdometryOptions::Method method) {
    sensors = rl::testing::StandardCarRadars(6);
    rl::testing::SceneMotion motion;
    motion.motion0 = Eigen::Vector3d(0.2, 12.0, 0.1);
    motion.rate = Eigen::Vector3d(0.2, 1.0, 0.0);
    rl::testing::RadarSceneOptions scene;
    scene.detections_per_scan = detections;
    scene.outlier_ratio = 0.2;
    drive = rl::testing::MakeSyntheticDrive(sensors, sensors, motion, scene, 0.0, 6.0);
    options.method = method;
  }
  RadarOdometryOptions options;
};

// Runs the odometry over a 6 s scene; each iteration is one cycle (scans added + computed).
void RunCycles(benchmark::State& state, RadarOdometryOptions::Method method) {
  Fixture f(static_cast<int>(state.range(0)), method);
  std::vector<double> cpu_ms, wall_ms;
  RadarOdometry odometry(f.sensors, f.options);
  size_t next = 0;
  double t_end = f.drive.scans.front().t.seconds + f.options.window_s;
  const double t_last = f.drive.scans.back().t.seconds;
  for (auto _ : state) {
    if (t_end > t_last) {  // Wrap around: a fresh odometry (restart not timed).
      state.PauseTiming();
      odometry = RadarOdometry(f.sensors, f.options);
      next = 0;
      t_end = f.drive.scans.front().t.seconds + f.options.window_s;
      state.ResumeTiming();
    }
    const auto start = std::chrono::steady_clock::now();
    const double start_cpu_ms = ThreadCpuMs();
    while (next < f.drive.scans.size() && f.drive.scans[next].t.seconds <= t_end) {
      benchmark::DoNotOptimize(odometry.AddScan(f.drive.scans[next]));
      ++next;
    }
    auto cycle = odometry.ComputeCycle(rl::Timestamp(t_end));
    benchmark::DoNotOptimize(cycle.motion);
    cpu_ms.push_back(ThreadCpuMs() - start_cpu_ms);
    wall_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    t_end += 1.0 / f.options.output_rate_hz;
  }
  state.counters["median_ms"] = Quantile(cpu_ms, 0.5);
  state.counters["p99_ms"] = Quantile(cpu_ms, 0.99);
  state.counters["p99_wall_ms"] = Quantile(wall_ms, 0.99);
}

void BM_KellnerCycle(benchmark::State& state) { RunCycles(state, RadarOdometryOptions::Method::kKellner); }
void BM_NaiveCycle(benchmark::State& state) { RunCycles(state, RadarOdometryOptions::Method::kNaive); }

BENCHMARK(BM_KellnerCycle)->Arg(100)->Arg(150)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NaiveCycle)->Arg(150)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
