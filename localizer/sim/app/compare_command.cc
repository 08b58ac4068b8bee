// drivesim compare: the realism statistics of a simulated drive beside real drives, as a
// Markdown table (stdout) and an SVG plot of the range and azimuth histograms.
//   drivesim compare --sim /tmp/sim_city --real ../shared/data/drives/radarscenes_seq105,
//       ../shared/data/drives/radarscenes_seq108 --svg compare.svg

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common/flags.h"
#include "localizer/io/drive_log.h"
#include "localizer/sim/app/commands.h"
#include "localizer/sim/app/svg_plot.h"
#include "localizer/sim/realism.h"

namespace rl::sim {
namespace {

StatusOr<RealismStats> StatsOf(const std::string& dir, const RealismOptions& options) {
  RL_ASSIGN_OR_RETURN(io::DriveLog log, io::DriveLog::Open(dir));
  if (!log.Has(io::Stream::kRadar)) return NotFoundError(dir + ": no radar.csv");
  if (!log.Has(io::Stream::kTruth)) return NotFoundError(dir + ": no truth.csv (needed for the Doppler residuals)");
  RL_ASSIGN_OR_RETURN(std::vector<RadarScan> scans, log.ReadAllRadar());
  RL_ASSIGN_OR_RETURN(std::vector<TruthSample> truth, log.ReadAllTruth());
  std::stable_sort(scans.begin(), scans.end(), [](const RadarScan& a, const RadarScan& b) { return a.t < b.t; });
  std::string name = dir;
  while (!name.empty() && name.back() == '/') name.pop_back();
  name = name.substr(name.find_last_of('/') + 1);
  return ComputeRealism(name, log.info(), scans, truth, options);
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// The sim value over the mean of the real ones, as "x1.23".
std::string Ratio(double sim, const std::vector<double>& real) {
  double mean = 0.0;
  for (double r : real) mean += r / real.size();
  if (real.empty() || mean == 0.0) return "-";
  return "x" + Fixed(sim / mean, 2);
}

}  // namespace

int RunCompareCommand(int argc, const char* const* argv) {
  std::string sim, real_list, svg;
  FlagParser flags("drivesim compare",
                   "Puts a simulated drive beside real drives (rl-drive/1 folders with radar.csv and truth.csv): "
                   "detections per scan and sensor, range and azimuth histograms, static fraction, Doppler residual "
                   "spread of static detections under the reference motion (drive.json mountings), points per "
                   "pole-like cluster of 400 ms of static detections. Prints a Markdown table.");
  flags.AddString("sim", &sim, "simulated drive folder", true);
  flags.AddString("real", &real_list, "real drive folders (comma separated, or several words after --real)", true);
  flags.AddString("svg", &svg, "write the histograms as an SVG plot to this file");
  // `--real A B C` is accepted as well as `--real A,B,C`: join the words after --real.
  std::vector<std::string> words;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (!words.empty() && words.back().rfind("--real", 0) != 0 && i > 1 && std::string(argv[i - 1]) != "--real" &&
        a.rfind("--", 0) != 0 && words.size() >= 2 && words[words.size() - 2] == "--real") {
      words.back() += "," + a;
      continue;
    }
    words.push_back(a);
  }
  std::vector<const char*> args;
  for (const auto& w : words) args.push_back(w.c_str());
  bool help = false;
  if (Status s = flags.Parse(static_cast<int>(args.size()), args.data(), &help); !s.ok()) {
    std::cerr << "drivesim compare: " << s.message() << "\n\n" << flags.Usage();
    return 2;
  }
  if (help) {
    std::cout << flags.Usage();
    return 0;
  }
  const RealismOptions options;
  std::vector<RealismStats> stats;
  std::vector<std::string> dirs = {sim};
  for (const auto& d : SplitList(real_list)) dirs.push_back(d);
  for (const auto& d : dirs) {
    auto s = StatsOf(d, options);
    if (!s.ok()) {
      std::cerr << "drivesim compare: " << s.status().message() << "\n";
      return 1;
    }
    stats.push_back(*s);
  }
  struct Row {
    std::string name;
    double (*get)(const RealismStats&);
    int digits;
  };
  const std::vector<Row> rows = {
      {"sensors", [](const RealismStats& s) { return static_cast<double>(s.sensors); }, 0},
      {"duration (s)", [](const RealismStats& s) { return s.duration_s; }, 1},
      {"mean ego speed (m/s)", [](const RealismStats& s) { return s.mean_speed_mps; }, 1},
      {"scan rate per sensor (Hz)", [](const RealismStats& s) {
         double r = 0.0;
         for (const auto& p : s.per_sensor) r += p.scan_rate_hz / s.per_sensor.size();
         return r; }, 1},
      {"detections per scan and sensor", [](const RealismStats& s) { return s.detections_per_scan; }, 1},
      {"median range (m)", [](const RealismStats& s) { return s.range_median_m; }, 1},
      {"static fraction (label)", [](const RealismStats& s) { return s.static_fraction; }, 3},
      {"Doppler residual robust std, static (m/s)", [](const RealismStats& s) { return s.residual_robust_std_mps; }, 3},
      {"static with abs(residual) > 0.5 m/s", [](const RealismStats& s) { return s.residual_outlier_fraction; }, 3},
      {"points per pole-like cluster (median)", [](const RealismStats& s) { return s.points_per_pole_cluster; }, 1},
      {"pole-like clusters per 400 ms", [](const RealismStats& s) { return s.pole_clusters_per_window; }, 1},
  };
  std::cout << "| statistic |";
  for (const auto& s : stats) std::cout << " " << s.name << " |";
  std::cout << " sim / mean(real) |\n|---|";
  for (size_t i = 0; i <= stats.size(); ++i) std::cout << "---|";
  std::cout << "\n";
  for (const auto& r : rows) {
    std::cout << "| " << r.name << " |";
    std::vector<double> real;
    for (size_t i = 0; i < stats.size(); ++i) {
      std::cout << " " << Fixed(r.get(stats[i]), r.digits) << " |";
      if (i > 0) real.push_back(r.get(stats[i]));
    }
    std::cout << " " << Ratio(r.get(stats[0]), real) << " |\n";
  }
  // Histogram distance: total variation between sim and each real drive.
  for (size_t i = 1; i < stats.size(); ++i) {
    double tv_r = 0.0, tv_a = 0.0;
    for (size_t k = 0; k < stats[0].range_histogram.size(); ++k) tv_r += 0.5 * std::abs(stats[0].range_histogram[k] - stats[i].range_histogram[k]);
    for (size_t k = 0; k < stats[0].azimuth_histogram.size(); ++k) tv_a += 0.5 * std::abs(stats[0].azimuth_histogram[k] - stats[i].azimuth_histogram[k]);
    std::cout << "\nTotal-variation distance sim vs " << stats[i].name << ": range histogram " << Fixed(tv_r, 3)
              << ", azimuth histogram " << Fixed(tv_a, 3);
  }
  std::cout << "\n\nPer sensor (detections per scan / scan rate Hz / residual median, robust std m/s):\n";
  for (const auto& s : stats) {
    std::cout << "- " << s.name << ":";
    for (const auto& p : s.per_sensor) {
      std::cout << " [" << p.sensor.value() << "] " << Fixed(p.detections_per_scan, 0) << " / " << Fixed(p.scan_rate_hz, 1)
                << " / " << Fixed(p.residual_median_mps, 3) << ", " << Fixed(p.residual_robust_std_mps, 3) << ";";
    }
    std::cout << "\n";
  }
  if (!svg.empty()) {
    if (Status s = WriteComparisonSvg(svg, stats, options); !s.ok()) {
      std::cerr << "drivesim compare: " << s.message() << "\n";
      return 1;
    }
    std::cerr << "drivesim compare: wrote " << svg << "\n";
  }
  return 0;
}

}  // namespace rl::sim
