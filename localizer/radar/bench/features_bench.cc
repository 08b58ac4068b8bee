// Benchmark of the radar feature extraction (paper Sec. III-C, Steps 2-3) on one aggregated
// 400 ms window: OPTICS (with xi clusters), line MSAC and the whole ExtractFeatures, on one core.
// The window is the one with the most static detections of a real drive (default: RadarScenes
// seq. 105 under ../shared/data; RL_FEATURES_BENCH_DRIVE overrides); its points are also written
// to a CSV and timed with scikit-learn's OPTICS (tests/localizer/radar/optics_timing.py, same
// min_samples and max_eps), and the ratio is printed after the Google Benchmark table.
//
//   build/bin/features_bench [--benchmark_filter=...]

#include <chrono>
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

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("Window: %zu static points\n", TheWindow().points.size());
  benchmark::RunSpecifiedBenchmarks();
  CompareWithScikitLearn();
  benchmark::Shutdown();
  return 0;
}
