// mapctl migrate --db DB

#include <cstdio>

#include "mapdb/map_store.h"
#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {

int RunMigrateCommand(int argc, const char* const* argv) {
  std::string db;
  int64_t tile_level = Tiling::kDefaultLevel;
  FlagParser flags("mapctl migrate",
                   "Creates a map database, or brings an existing one to this program's schema "
                   "version (numbered migrations, each in its own transaction).");
  flags.AddString("db", &db, "map database file", /*required=*/true);
  flags.AddInt("tile-level", &tile_level, "tile level of a NEW map");
  int code = 0;
  if (!ParseFlags(&flags, argc, argv, &code)) return code;
  MapStoreOptions options;
  options.tile_level = static_cast<int>(tile_level);
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(db, options);
  if (!store.ok()) {
    std::fprintf(stderr, "error: %s\n", store.status().ToString().c_str());
    return 1;
  }
  std::printf("%s: schema version %d, tile level %d\n", db.c_str(), (*store)->SchemaVersion(),
              (*store)->tiling().level());
  return 0;
}

}  // namespace rl::mapdb::tools
