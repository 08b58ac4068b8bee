// `localizer eval-features --drive DIR --features FILE [--report DIR]`: precision and recall of
// radar landmark features against the true world of a simulated drive (world.geojson, else the
// drive's map), with position errors and the features that parked cars produce.

#include <filesystem>
#include <iostream>
#include <string>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/eval/feature_eval.h"
#include "localizer/eval/feature_eval_plot.h"
#include "localizer/io/drive_log.h"

namespace rl::app {

int RunEvalFeaturesCommand(int argc, const char* const* argv) {
  std::string drive, features_path, report_dir;
  double recall_range_m = 30.0;
  FlagParser flags("localizer eval-features",
                   "Precision and recall of radar features (features.csv) against the true world of the "
                   "drive (world.geojson, else map.geojson): point features against poles, trees and "
                   "corners (within 0.5 m), line features against walls, fences, curbs and guard rails "
                   "(angle within 5 deg, end points within 0.3 m); recall over the visible landmarks "
                   "within --range; features on parked cars.");
  flags.AddString("drive", &drive, "drive folder with truth.csv and world.geojson/map.geojson", true);
  flags.AddString("features", &features_path, "features.csv to evaluate", true);
  flags.AddString("report", &report_dir, "folder for report.json, report.txt and eval_map.svg");
  flags.AddDouble("range", &recall_range_m, "recall range around the vehicle (m)");
  if (const auto exit_code = ParseCommandFlags(flags, "localizer eval-features", argc, argv)) return *exit_code;
  auto fail = [](const Status& s) {
    std::cerr << "localizer eval-features: " << s.message() << "\n";
    return 1;
  };
  auto log = io::DriveLog::Open(drive);
  if (!log.ok()) return fail(log.status());
  auto truth = log->ReadAllTruth();
  if (!truth.ok()) return fail(truth.status());
  if (truth->empty()) return fail(NotFoundError(drive + ": no truth.csv: cannot place the features"));
  std::string world_path = drive + "/world.geojson";
  if (!std::filesystem::exists(world_path)) {
    const auto map = log->MapPath();
    if (!map) return fail(NotFoundError(drive + ": neither world.geojson nor a map in drive.json"));
    world_path = *map;
    std::cerr << "eval-features: no world.geojson; evaluating against the map " << world_path << "\n";
  }
  auto text = io::ReadTextFile(world_path);
  if (!text.ok()) return fail(text.status());
  auto world = eval::ParseTrueWorld(*text, log->info().origin);
  if (!world.ok()) return fail(world.status().WithContext(world_path));
  auto features = io::ReadAllFeatures(features_path);
  if (!features.ok()) return fail(features.status());
  std::cerr << "eval-features: " << features->size() << " features, world " << world_path << ": "
            << world->points.size() << " point landmarks, " << world->lines.size() << " line edges, "
            << world->objects.size() << " static objects\n";

  eval::FeatureEvalOptions options;
  options.recall_range_m = recall_range_m;
  if (Status s = options.Validate(); !s.ok()) return fail(s);
  const eval::FeatureEvalReport report =
      eval::EvaluateFeatures(*features, *truth, *world, log->info().sensors, options);
  const std::string text_report = report.ToText();
  std::cout << text_report;

  if (!report_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(report_dir, ec);
    if (ec) return fail(UnavailableError(report_dir + ": cannot create: " + ec.message()));
    json::Value doc = report.ToJson();
    doc["drive"] = drive;
    doc["features_file"] = features_path;
    doc["world"] = world_path;
    if (Status s = io::WriteTextFile(report_dir + "/report.json", json::Serialize(doc, 2) + "\n"); !s.ok()) {
      return fail(s);
    }
    if (Status s = io::WriteTextFile(report_dir + "/report.txt", text_report); !s.ok()) return fail(s);
    // Map-frame plot: features placed with truth over the true world.
    eval::FeaturePlotData plot;
    plot.title = log->info().name + ": radar features (placed with truth) over the true world";
    plot.frame_label = "east / north (m)";
    plot.notes.push_back("points: precision " + std::to_string(report.points.precision()).substr(0, 5) +
                         ", recall " + std::to_string(report.points.recall()).substr(0, 5) +
                         "; lines: precision " + std::to_string(report.lines.precision()).substr(0, 5) +
                         "; features on parked cars " + std::to_string(report.num_features_on_parked_cars));
    for (const FeatureRecord& f : *features) {
      const auto pose = eval::InterpolateTruth(*truth, f.t);
      if (!pose) continue;
      if (f.kind == ObservationKind::kPoint) {
        plot.point_features.push_back(*pose * f.p0_in_vehicle);
      } else {
        plot.line_features.push_back({*pose * f.p0_in_vehicle, *pose * f.p1_in_vehicle});
      }
    }
    for (const auto& t : *truth) plot.path.push_back(t.T_map_vehicle.translation());
    for (const auto& p : world->points) plot.world_points.push_back(p.p_m);
    for (const auto& l : world->lines) plot.world_lines.push_back(l.segment_m);
    for (const auto& o : world->objects) {
      plot.parked_cars.insert(plot.parked_cars.end(), o.outline_m.begin(), o.outline_m.end());
      plot.parked_car_ring_sizes.push_back(static_cast<int>(o.outline_m.size()));
    }
    if (Status s = io::WriteTextFile(report_dir + "/eval_map.svg", eval::RenderFeaturePlotSvg(plot)); !s.ok()) {
      return fail(s);
    }
    std::cerr << "eval-features: wrote " << report_dir << "/report.json, report.txt, eval_map.svg\n";
  }
  return 0;
}

}  // namespace rl::app
