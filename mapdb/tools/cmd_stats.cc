// mapctl stats --db DB

#include <cstdio>

#include "mapdb/map_store.h"
#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {

int RunStatsCommand(int argc, const char* const* argv) {
  std::string db;
  FlagParser flags("mapctl stats",
                   "Prints the map's revision, schema version, tiling, landmark counts per class, "
                   "tiles, bounds and size. Opens the map read-only.");
  flags.AddString("db", &db, "map database file", /*required=*/true);
  int code = 0;
  if (!ParseFlags(&flags, argc, argv, &code)) return code;
  MapStoreOptions options;
  options.read_only = true;
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(db, options);
  if (!store.ok()) {
    std::fprintf(stderr, "error: %s\n", store.status().ToString().c_str());
    return 1;
  }
  StatusOr<MapInfo> info = (*store)->GetMapInfo();
  if (!info.ok()) {
    std::fprintf(stderr, "error: %s\n", info.status().ToString().c_str());
    return 1;
  }
  const MapInfo& m = info.value();
  const Tiling& tiling = (*store)->tiling();
  std::printf("map:            %s\n", db.c_str());
  std::printf("revision:       %lld\n", static_cast<long long>(m.revision.value()));
  std::printf("schema version: %d\n", m.schema_version);
  std::printf("tile level:     %d (%.0f m tiles at the equator)\n", m.tile_level,
              tiling.TileSizeMetersAt(0.0));
  if (m.bounds.has_value()) {
    std::printf("bounds:         %.7f,%.7f,%.7f,%.7f (minlon,minlat,maxlon,maxlat)\n",
                m.bounds->min_lon_deg, m.bounds->min_lat_deg, m.bounds->max_lon_deg, m.bounds->max_lat_deg);
  } else {
    std::printf("bounds:         (empty map)\n");
  }
  std::printf("tiles:          %lld\n", static_cast<long long>(m.tile_count));
  std::printf("%-14s  %10s\n", "class", "active");
  for (LandmarkClass c : AllLandmarkClasses()) {
    std::printf("%-14s  %10lld\n", std::string(LandmarkClassName(c)).c_str(),
                static_cast<long long>(m.active_per_class[static_cast<int>(c)]));
  }
  std::printf("%-14s  %10lld (%lld rows in all states)\n", "total",
              static_cast<long long>(m.landmark_count), static_cast<long long>(m.total_landmark_rows));
  std::printf("file size:      %lld bytes", static_cast<long long>(m.db_size_bytes));
  if (m.total_landmark_rows > 0) {
    std::printf(" (%.0f bytes per landmark)", static_cast<double>(m.db_size_bytes) / m.total_landmark_rows);
  }
  std::printf("\n");
  return 0;
}

}  // namespace rl::mapdb::tools
