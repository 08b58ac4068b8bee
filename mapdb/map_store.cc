#include "mapdb/map_store.h"

#include <algorithm>
#include <map>

#include "mapdb/sqlite_map_store.h"

namespace rl::mapdb {

const char* ChangeOpName(ChangeOp op) {
  switch (op) {
    case ChangeOp::kAdd: return "add";
    case ChangeOp::kModify: return "modify";
    case ChangeOp::kRetire: return "retire";
  }
  return "unknown";
}

void ApplyTileChanges(const TileChanges& changes, Tile* tile) {
  std::map<LandmarkId, Landmark> by_id;
  for (Landmark& l : tile->landmarks) by_id[l.id] = std::move(l);
  for (LandmarkId id : changes.removed_ids) by_id.erase(id);
  for (const Landmark& l : changes.changed) by_id[l.id] = l;
  for (const Landmark& l : changes.added) by_id[l.id] = l;
  tile->landmarks.clear();
  for (auto& [id, l] : by_id) tile->landmarks.push_back(std::move(l));
  tile->border_refs = changes.border_refs;
  tile->revision = changes.to_revision;
}

StatusOr<std::unique_ptr<MapStore>> OpenMapStore(const std::string& location,
                                                 const MapStoreOptions& options) {
  std::string path = location;
  const std::string kSqlite = "sqlite:";
  if (path.rfind(kSqlite, 0) == 0) {
    path = path.substr(kSqlite.size());
  } else if (path.find("://") != std::string::npos) {
    return InvalidArgumentError("map store '" + location +
                                "': unsupported scheme (only SQLite files: PATH or sqlite:PATH)");
  }
  if (path.empty()) return InvalidArgumentError("map store location is empty");
  RL_ASSIGN_OR_RETURN(std::unique_ptr<SqliteMapStore> store, SqliteMapStore::Open(path, options));
  return std::unique_ptr<MapStore>(std::move(store));
}

}  // namespace rl::mapdb
