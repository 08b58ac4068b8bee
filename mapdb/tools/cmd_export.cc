// mapctl export --db DB --out FILE.geojson [--bbox ...]

#include <cstdio>
#include <fstream>

#include "common/flags.h"
#include "mapdb/export_geojson.h"
#include "mapdb/map_store.h"
#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {

int RunExportCommand(int argc, const char* const* argv) {
  std::string db, out_path, bbox_text, classes_text;
  bool include_inactive = false;
  int64_t indent = -1;
  FlagParser flags("mapctl export",
                   "Writes the active landmarks (in a box, of some classes) as a drive-log map "
                   "GeoJSON FeatureCollection (RFC 7946) that GIS tools open.");
  flags.AddString("db", &db, "map database file", /*required=*/true);
  flags.AddString("out", &out_path, "output GeoJSON file", /*required=*/true);
  flags.AddString("bbox", &bbox_text, "minlon,minlat,maxlon,maxlat (default: everything)");
  flags.AddString("class", &classes_text, "comma-separated classes (default: all)");
  flags.AddBool("include-inactive", &include_inactive, "also proposed and retired landmarks");
  flags.AddInt("indent", &indent, "JSON indent (-1: compact)");
  int code = 0;
  if (!ParseFlags(&flags, argc, argv, &code)) return code;

  LandmarkQuery query;
  query.bbox = GeoBox{-180.0, -90.0, 180.0, 90.0};
  query.max_results = SIZE_MAX;
  query.include_inactive = include_inactive;
  if (!bbox_text.empty()) {
    StatusOr<GeoBox> box = ParseGeoBox(bbox_text);
    if (!box.ok()) {
      std::fprintf(stderr, "error: --bbox: %s\n", box.status().message().c_str());
      return 2;
    }
    query.bbox = box.value();
  }
  for (const std::string& name : SplitList(classes_text)) {
    const auto c = ParseLandmarkClass(name);
    if (!c) {
      std::fprintf(stderr, "error: --class: unknown class '%s'\n", name.c_str());
      return 2;
    }
    query.classes.push_back(*c);
  }
  MapStoreOptions options;
  options.read_only = true;
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(db, options);
  if (!store.ok()) {
    std::fprintf(stderr, "error: %s\n", store.status().ToString().c_str());
    return 1;
  }
  StatusOr<LandmarkList> list = (*store)->QueryLandmarks(query);
  if (!list.ok()) {
    std::fprintf(stderr, "error: %s\n", list.status().ToString().c_str());
    return 1;
  }
  std::ofstream out(out_path, std::ios::binary);
  out << LandmarksToGeoJson(list->landmarks, static_cast<int>(indent)) << "\n";
  out.close();
  if (!out) {
    std::fprintf(stderr, "error: cannot write '%s'\n", out_path.c_str());
    return 1;
  }
  std::printf("wrote %zu landmarks (map revision %lld) to %s\n", list->landmarks.size(),
              static_cast<long long>(list->map_revision.value()), out_path.c_str());
  return 0;
}

}  // namespace rl::mapdb::tools
