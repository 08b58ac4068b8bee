// Benchmark of the radar feature extraction (paper Sec. III-C, Steps 2-3) on one aggregated
// 400 ms window: OPTICS (with xi clusters), line MSAC and the whole ExtractFeatures, on one core.
// The window is the one with the most static detections of a real drive (default: RadarScenes
// seq. 105 under ../shared/data; RL_FEATURES_BENCH_DRIVE overrides); its points are also written
// to a CSV and timed with scikit-learn's OPTICS (tests/localizer/radar/optics_timing.py, same
// min_samples and max_eps), and the ratio is printed after the Google Benchmark table. Last, every
// window of the drive goes through ExtractFeatures (with RCS, scans and sensors, as the
// `localizer features` command), and the distribution of the thread CPU time per window is
// printed (median, p99, max, best of 3 runs per window).
//
//   build/bin/features_bench [--benchmark_filter=...]

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include <benchmark/benchmark.h>

#include "localizer/io/drive_log.h"
#include "localizer/radar/aggregation.h"
#include "localizer/radar/features.h"
#include "localizer/radar/line_msac.h"
#include "localizer/radar/optics.h"

namespace {

struct Window {
  rl::DriveInfo info;
  std::vector<rl::RadarScan> scans;
  rl::radar::MotionStream motion;
  std::vector<rl::Timestamp> ends;
  std::string drive;
  double t_end = 0.0;
  std::vector<Eigen::Vector2d> points;
  std::vector<double> sigma;
};

Window& TheWindow() {
  static Window w = [] {
    Window out;
    const char* env = std::getenv("RL_FEATURES_BENCH_DRIVE");
    out.drive = env ? env : std::string(RL_SHARED_DATA_DIR) + "/drives/radarscenes_seq105";
    auto log = rl::io::DriveLog::Open(out.drive);
    if (!log.ok()) {
      std::cerr << "features_bench: " << log.status().message() << "\n";
      std::exit(1);
    }
    auto scans = log->ReadAllRadar();
    auto truth = log->ReadAllTruth();
    if (!scans.ok() || !truth.ok() || scans->empty()) {
      std::cerr << "features_bench: cannot read radar.csv/truth.csv of " << out.drive << "\n";
      std::exit(1);
    }
    const rl::radar::MotionStream motion = rl::radar::MotionStream::FromTruth(*truth);
    const rl::radar::AggregationOptions options;
    out.info = log->info();
    out.motion = motion;
    out.ends = rl::radar::WindowEnds(scans->front().t, scans->back().t, options);
    size_t best = 0;
    for (rl::Timestamp t : rl::radar::WindowEnds(scans->front().t, scans->back().t, options)) {
      const auto window = rl::radar::AggregateWindow(*scans, log->info(), motion, t, options);
      if (static_cast<size_t>(window.num_static) <= best) continue;
      best = window.num_static;
      out.t_end = t.seconds;
      std::vector<int> index;
      out.points = window.StaticPositions(&index);
      out.sigma.clear();
      for (int i : index) out.sigma.push_back(window.points[i].position_sigma_m);
    }
    out.scans = std::move(*scans);
    return out;
  }();
  return w;
}

void BM_Optics(benchmark::State& state) {
  const Window& w = TheWindow();
  const rl::radar::OpticsOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(rl::radar::ComputeOptics(w.points, options));
  state.counters["points"] = static_cast<double>(w.points.size());
}
BENCHMARK(BM_Optics)->Unit(benchmark::kMillisecond);

// The same on the CGAL Kd_tree index (OpticsOptions::NeighbourIndex::kCgalKdTree).
void BM_OpticsCgalKdTree(benchmark::State& state) {
  const Window& w = TheWindow();
  rl::radar::OpticsOptions options;
  options.neighbour_index = rl::radar::OpticsOptions::NeighbourIndex::kCgalKdTree;
  for (auto _ : state) benchmark::DoNotOptimize(rl::radar::ComputeOptics(w.points, options));
}
BENCHMARK(BM_OpticsCgalKdTree)->Unit(benchmark::kMillisecond);

void BM_OpticsAndXi(benchmark::State& state) {
  const Window& w = TheWindow();
  const rl::radar::FeatureOptions options;
  for (auto _ : state) {
    const auto optics = rl::radar::ComputeOptics(w.points, options.optics);
    benchmark::DoNotOptimize(rl::radar::ExtractXiClusters(optics, options.xi));
  }
}
BENCHMARK(BM_OpticsAndXi)->Unit(benchmark::kMillisecond);

void BM_LineMsacAllPoints(benchmark::State& state) {
  const Window& w = TheWindow();
  const rl::radar::LineMsacOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(rl::radar::ExtractLines(w.points, {}, options));
}
BENCHMARK(BM_LineMsacAllPoints)->Unit(benchmark::kMillisecond);

void BM_ExtractFeatures(benchmark::State& state) {
  const Window& w = TheWindow();
  const rl::radar::FeatureOptions options;
  rl::radar::FeatureExtraction x;
  for (auto _ : state) {
    x = rl::radar::ExtractFeatures(w.points, w.sigma, options);
    benchmark::DoNotOptimize(x);
  }
  state.counters["point_features"] = x.num_point_features;
  state.counters["line_features"] = x.num_line_features;
}
BENCHMARK(BM_ExtractFeatures)->Unit(benchmark::kMillisecond);

// OPTICS here against scikit-learn's on the same points (best of 5 each).
void CompareWithScikitLearn() {
  const Window& w = TheWindow();
  const rl::radar::OpticsOptions options;
  double best_ms = 1e300;
  for (int k = 0; k < 5; ++k) {
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(rl::radar::ComputeOptics(w.points, options));
    best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  const std::string csv = (std::filesystem::temp_directory_path() / "features_bench_points.csv").string();
  FILE* f = std::fopen(csv.c_str(), "w");
  if (f == nullptr) return;
  std::fprintf(f, "x,y\n");
  for (const auto& p : w.points) std::fprintf(f, "%.17g,%.17g\n", p.x(), p.y());
  std::fclose(f);
  const std::string cmd = "/usr/bin/python3 '" + std::string(RL_SOURCE_DIR) +
                          "/tests/localizer/radar/optics_timing.py' '" + csv + "' " +
                          std::to_string(options.min_samples) + " " + std::to_string(options.max_eps_m);
  FILE* pipe = popen(cmd.c_str(), "r");
  double sklearn_ms = -1.0;
  if (pipe != nullptr) {
    if (std::fscanf(pipe, "%lf", &sklearn_ms) != 1) sklearn_ms = -1.0;
    pclose(pipe);
  }
  std::printf("\nOPTICS on %zu points (window ending t=%.2f s of %s), min_samples %d, max_eps %.1f m:\n",
              w.points.size(), w.t_end, w.drive.c_str(), options.min_samples, options.max_eps_m);
  std::printf("  %-28s %10.2f ms\n", "rl::radar::ComputeOptics", best_ms);
  if (sklearn_ms > 0.0) {
    std::printf("  %-28s %10.2f ms\n", "sklearn.cluster.OPTICS.fit", sklearn_ms);
    std::printf("  %-28s %10.1f x\n", "ratio (sklearn / here)", sklearn_ms / best_ms);
  } else {
    std::printf("  sklearn.cluster.OPTICS: not available (/usr/bin/python3 with python3-sklearn)\n");
  }
  std::remove(csv.c_str());
}

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// ExtractFeatures on every window of the drive: thread CPU time per window (best of 3 runs).
void TimeAllWindows() {
  const Window& w = TheWindow();
  const rl::radar::AggregationOptions aggregation;
  const rl::radar::FeatureOptions options;
  std::vector<std::pair<double, int>> ms_and_points;
  int num_points = 0, num_lines = 0;
  for (rl::Timestamp t : w.ends) {
    const auto window = rl::radar::AggregateWindow(w.scans, w.info, w.motion, t, aggregation);
    if (window.num_static == 0) continue;
    double best_ms = 1e300;
    rl::radar::FeatureExtraction x;
    for (int run = 0; run < 3; ++run) {
      const double start = ThreadCpuMs();
      x = rl::radar::ExtractFeatures(window, options);
      best_ms = std::min(best_ms, ThreadCpuMs() - start);
    }
    num_points += x.num_point_features;
    num_lines += x.num_line_features;
    ms_and_points.emplace_back(best_ms, window.num_static);
  }
  if (ms_and_points.empty()) return;
  std::vector<std::pair<double, int>> sorted = ms_and_points;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double q) { return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()))]; };
  double mean_ms = 0.0;
  for (const auto& [ms, unused] : sorted) mean_ms += ms;
  mean_ms /= sorted.size();
  std::printf("\nExtractFeatures on all %zu windows (thread CPU, best of 3 per window; %d point, %d line features):\n",
              sorted.size(), num_points, num_lines);
  std::printf("  mean %.2f ms, median %.2f ms, p99 %.2f ms, max %.2f ms (%d static points)\n", mean_ms,
              at(0.5).first, at(0.99).first, sorted.back().first, sorted.back().second);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("Window: %zu static points\n", TheWindow().points.size());
  benchmark::RunSpecifiedBenchmarks();
  CompareWithScikitLearn();
  TimeAllWindows();
  benchmark::Shutdown();
  return 0;
}
