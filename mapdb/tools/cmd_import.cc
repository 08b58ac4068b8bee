// mapctl import --db DB FILE

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include "mapdb/import.h"
#include "mapdb/map_store.h"
#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {
namespace {

// Skip reasons grouped, most frequent first, with a few example ids each.
void PrintSkipped(const std::vector<SkippedFeature>& skipped) {
  std::map<std::string, std::vector<const SkippedFeature*>> by_reason;
  for (const SkippedFeature& s : skipped) by_reason[s.reason].push_back(&s);
  std::vector<std::pair<std::string, std::vector<const SkippedFeature*>>> sorted(by_reason.begin(),
                                                                                  by_reason.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
  std::printf("skipped %zu features:\n", skipped.size());
  for (const auto& [reason, items] : sorted) {
    std::string examples;
    for (size_t i = 0; i < items.size() && i < 3; ++i) {
      examples += (i > 0 ? ", " : "") + items[i]->source_id;
    }
    if (items.size() > 3) examples += ", ...";
    std::printf("  %6zu  %s  (%s)\n", items.size(), reason.c_str(), examples.c_str());
  }
}

}  // namespace

int RunImportCommand(int argc, const char* const* argv) {
  std::string db, file, format = "auto", skipped_out;
  int64_t batch_size = 100000, tile_level = Tiling::kDefaultLevel;
  bool quiet = false;
  FlagParser flags("mapctl import",
                   "Imports landmarks from FILE into the map DB (created when missing). Formats "
                   "(detected from the content): OSM GeoJSON (osmtogeojson output), Lanelet2 or "
                   "plain OSM XML, the drive-log map GeoJSON. Re-importing a file changes "
                   "nothing; changed features become a new map revision.");
  flags.AddString("db", &db, "map database file (SQLite)", /*required=*/true);
  flags.AddString("format", &format, "auto, osm-geojson, lanelet2, osm-xml or landmark-map");
  flags.AddInt("batch-size", &batch_size, "landmarks per transaction (one revision each) into a map that has"
               " landmarks; into an empty map the import is one transaction");
  flags.AddInt("tile-level", &tile_level, "tile level of a NEW map (16: ~360 m tiles at 54 N)");
  flags.AddString("skipped-out", &skipped_out, "write every skipped feature and why to this file");
  flags.AddBool("quiet", &quiet, "no progress output");
  flags.AddPositional("FILE", &file, "the map file to import");
  int code = 0;
  if (!ParseFlags(&flags, argc, argv, &code)) return code;

  ImportOptions options;
  StatusOr<ImportFormat> f = ParseImportFormat(format);
  if (!f.ok()) {
    std::fprintf(stderr, "error: --format: %s\n", f.status().message().c_str());
    return 2;
  }
  if (batch_size < 1) {
    std::fprintf(stderr, "error: --batch-size must be >= 1\n");
    return 2;
  }
  options.format = f.value();
  options.batch_size = static_cast<size_t>(batch_size);
  MapStoreOptions store_options;
  store_options.tile_level = static_cast<int>(tile_level);
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(db, store_options);
  if (!store.ok()) {
    std::fprintf(stderr, "error: %s\n", store.status().ToString().c_str());
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  if (!quiet) {
    // At most one line a second while a batch is open; every commit gets its line.
    auto last_line_s = std::make_shared<double>(-1.0);
    options.progress = [start, last_line_s](const ImportProgress& p) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!p.committed && *last_line_s >= 0.0 && s - *last_line_s < 1.0) return;
      *last_line_s = s;
      std::fprintf(stderr, "  %lld/%lld landmarks written%s (%.0f%%, %.1f s)\n",
                   static_cast<long long>(p.landmarks_written), static_cast<long long>(p.landmarks_total),
                   p.committed ? ", committed" : "",
                   p.landmarks_total > 0 ? 100.0 * p.landmarks_written / p.landmarks_total : 100.0, s);
    };
  }
  if (!quiet) {
    // Reading the file (GeoJSON or XML): at most one line a second, and the end of each pass.
    auto last_read_line_s = std::make_shared<double>(-1.0);
    options.read_progress = [start, last_read_line_s](const ImportReadProgress& p) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!p.done && *last_read_line_s >= 0.0 && s - *last_read_line_s < 1.0) return;
      *last_read_line_s = s;
      std::fprintf(stderr, "  reading%s: %.1f/%.1f MB, %lld features%s (%.0f%%, %.1f s)\n",
                   p.pass == 2 ? " (pass 2)" : "", p.bytes_read / 1e6, p.bytes_total / 1e6,
                   static_cast<long long>(p.features_read), p.done ? ", done" : "",
                   p.bytes_total > 0 ? 100.0 * p.bytes_read / p.bytes_total : 100.0, s);
    };
    std::fprintf(stderr, "importing %s into %s\n", file.c_str(), db.c_str());
  }
  StatusOr<ImportReport> report = ImportMapFile(file, store->get(), options);
  if (!report.ok()) {
    std::fprintf(stderr, "error: %s\n", report.status().ToString().c_str());
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const ImportReport& r = report.value();
  std::printf("format: %s\n", ImportFormatName(r.format));
  std::printf("%-14s %8s\n", "class", "read");
  int64_t total = 0;
  for (LandmarkClass c : AllLandmarkClasses()) {
    std::printf("%-14s %8lld\n", std::string(LandmarkClassName(c)).c_str(),
                static_cast<long long>(r.per_class[static_cast<int>(c)]));
    total += r.per_class[static_cast<int>(c)];
  }
  std::printf("%-14s %8lld\n", "total", static_cast<long long>(total));
  std::printf("rules:\n");
  for (const auto& [rule, n] : r.rule_counts) std::printf("  %6lld  %s\n", static_cast<long long>(n), rule.c_str());
  std::printf("added %lld, modified %lld, unchanged %lld in %.2f s", static_cast<long long>(r.added),
              static_cast<long long>(r.modified), static_cast<long long>(r.unchanged), seconds);
  if (r.last_revision.value() > 0) {
    std::printf("; map revisions %lld..%lld\n", static_cast<long long>(r.first_revision.value()),
                static_cast<long long>(r.last_revision.value()));
  } else {
    std::printf("; map unchanged\n");
  }
  PrintSkipped(r.skipped);
  if (!skipped_out.empty()) {
    std::ofstream out(skipped_out);
    for (const SkippedFeature& s : r.skipped) out << s.source_id << "\t" << s.reason << "\n";
    if (!out) {
      std::fprintf(stderr, "error: cannot write '%s'\n", skipped_out.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace rl::mapdb::tools
