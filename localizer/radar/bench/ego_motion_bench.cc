// One odometry cycle (Steps 1-3a + 4a) with 6 radars and 100-200 detections each, 20 % movers,
// unsynchronised scans, as the paper's car sees them. Run with
//   radar_odometry_bench --benchmark_repetitions=30 --benchmark_report_aggregates_only=true
// and read the median; the counters give the median and p99 of one cycle's CPU time of this
// thread (median_ms, p99_ms: not inflated by other processes on a shared machine) and the p99 of
// its wall time (p99_wall_ms).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "localizer/radar/ego_motion_tracker.h"
#include "localizer/radar/scan_registration.h"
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

// The registration of two aggregated windows (scan_registration.h, the reference of Step 3b
// without wheel and gyro): a street of building fronts and poles, 3000 static points per
// window with 0.15 m noise, 7 m apart, the odometry's guess 2 deg and 0.4 m off; the argument
// is ScanRegistrationOptions::max_source_points. Counter: heading error (deg).
void BM_RegisterWindows(benchmark::State& state) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.15);
  std::uniform_real_distribution<double> along(-45.0, 45.0), side(0.0, 1.0);
  std::vector<Eigen::Vector2d> world;
  for (int i = 0; i < 3400; ++i) {
    const double x = along(rng), u = side(rng);
    world.emplace_back(x, u < 0.45 ? 8.0 : (u < 0.9 ? -8.5 : 6.0 * std::copysign(1.0, u - 0.95)));
  }
  const rl::SE2 pose_b(7.0, 0.2, 0.03);
  auto observe = [&](const rl::SE2& pose) {
    std::vector<Eigen::Vector2d> out;
    const rl::SE2 inv = pose.Inverse();
    for (const Eigen::Vector2d& p : world) {
      const Eigen::Vector2d q = inv * p;
      if (q.norm() < 40.0) out.emplace_back(q.x() + noise(rng), q.y() + noise(rng));
    }
    return out;
  };
  const auto a = observe(rl::SE2()), b = observe(pose_b);
  const rl::SE2 initial = pose_b * rl::SE2(0.3, -0.3, -2.0 * M_PI / 180.0);
  rl::radar::ScanRegistrationOptions options;
  options.max_source_points = static_cast<int>(state.range(0));
  rl::radar::PointRegistration r;
  for (auto _ : state) {
    r = rl::radar::RegisterPoints(a, b, initial, options);
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = static_cast<double>(b.size());
  state.counters["yaw_error_deg"] = std::abs(rl::WrapAngle(r.T_a_b.yaw() - pose_b.yaw())) * 180.0 / M_PI;
  state.counters["ok"] = r.ok ? 1.0 : 0.0;
}
BENCHMARK(BM_RegisterWindows)->Arg(600)->Arg(1500)->Arg(4000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
