// Read and write throughput of the drive-log I/O on a real drive (default: RadarScenes
// sequence 105, 8.1 MB radar.csv). Set RL_IO_BENCH_DRIVE to another drive folder.
//   build/bin/io_bench --benchmark_counters_tabular=true
// bytes_per_second is file bytes; items_per_second is CSV rows (detections for radar).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <benchmark/benchmark.h>

#include "localizer/io/drive_log.h"

namespace rl::io {
namespace {

std::string DriveDir() {
  if (const char* env = std::getenv("RL_IO_BENCH_DRIVE")) return env;
  return std::string(RL_SHARED_DATA_DIR) + "/drives/radarscenes_seq105";
}

const DriveLog& Log() {
  static const DriveLog log = [] {
    StatusOr<DriveLog> l = DriveLog::Open(DriveDir());
    if (!l.ok()) {
      std::fprintf(stderr, "io_bench: %s\n", l.status().ToString().c_str());
      std::exit(1);
    }
    return std::move(l).value();
  }();
  return log;
}

void SetRates(benchmark::State& state, const std::string& path, int64_t rows) {
  const auto bytes = static_cast<int64_t>(std::filesystem::file_size(path));
  state.SetBytesProcessed(state.iterations() * bytes);
  state.SetItemsProcessed(state.iterations() * rows);
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
}

// RadarScanReader: parse, check and group into scans.
void BM_ReadRadarScans(benchmark::State& state) {
  const DriveLog& log = Log();
  int64_t rows = 0;
  for (auto _ : state) {
    StatusOr<RadarScanReader> reader = log.OpenRadar();
    RadarScan scan;
    rows = 0;
    while (*reader->Next(&scan)) rows += static_cast<int64_t>(scan.detections.size());
    benchmark::DoNotOptimize(rows);
  }
  SetRates(state, log.PathOf(Stream::kRadar), rows);
}
BENCHMARK(BM_ReadRadarScans)->Unit(benchmark::kMillisecond);

// The same file through std::getline + std::stod (what a quick reader would do), as a reference.
void BM_ReadRadarGetlineStod(benchmark::State& state) {
  const std::string path = Log().PathOf(Stream::kRadar);
  int64_t rows = 0;
  for (auto _ : state) {
    std::ifstream in(path);
    std::string line, field;
    std::getline(in, line);
    rows = 0;
    double sum = 0.0;
    while (std::getline(in, line)) {
      size_t start = 0;
      for (int i = 0; i < 6; ++i) {
        const size_t comma = line.find(',', start);
        sum += std::stod(line.substr(start, comma - start));
        start = comma + 1;
      }
      ++rows;
    }
    benchmark::DoNotOptimize(sum);
  }
  SetRates(state, path, rows);
}
BENCHMARK(BM_ReadRadarGetlineStod)->Unit(benchmark::kMillisecond);

void BM_ReadTruth(benchmark::State& state) {
  const DriveLog& log = Log();
  int64_t rows = 0;
  for (auto _ : state) {
    rows = static_cast<int64_t>(log.ReadAllTruth()->size());
    benchmark::DoNotOptimize(rows);
  }
  SetRates(state, log.PathOf(Stream::kTruth), rows);
}
BENCHMARK(BM_ReadTruth)->Unit(benchmark::kMillisecond);

// RadarScanWriter: shortest round-trip doubles (std::to_chars), to a temporary file.
void BM_WriteRadarScans(benchmark::State& state) {
  const std::vector<RadarScan> scans = *Log().ReadAllRadar();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("io_bench_radar_" + std::to_string(getpid()) +
                                                 ".csv")).string();
  int64_t rows = 0;
  for (auto _ : state) {
    RadarScanWriter writer = std::move(RadarScanWriter::Open(path)).value();
    for (const RadarScan& scan : scans) (void)writer.Write(scan);
    (void)writer.Close();
    rows = writer.rows_written();
  }
  SetRates(state, path, rows);
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteRadarScans)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rl::io

BENCHMARK_MAIN();
