#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/ids.h"
#include "common/landmark_class.h"
#include "common/status.h"
#include "common/time.h"
#include "mapdb/landmark.h"
#include "mapdb/tiling.h"

namespace rl::mapdb {

// ---- Query and answer types (plain structs; ToProto/FromProto in mapdb/landmark_proto.h) ----

struct LandmarkQuery {
  GeoBox bbox;                          // Landmarks whose geometry bbox intersects it.
  std::vector<LandmarkClass> classes;   // Empty: all classes.
  bool include_inactive = false;        // Also proposed and retired landmarks.
  size_t max_results = 100000;          // More matches set LandmarkList::truncated.
};

struct LandmarkList {
  std::vector<Landmark> landmarks;      // Ordered by id.
  bool truncated = false;
  Revision map_revision;
};

struct TileRef {
  TileId id;
  Revision revision;
};

// A landmark owned by another tile that passes through this one.
struct BorderRef {
  LandmarkId landmark_id;
  TileId master_tile;
  friend bool operator==(const BorderRef& a, const BorderRef& b) {
    return a.landmark_id == b.landmark_id && a.master_tile == b.master_tile;
  }
};

struct Tile {
  TileId id;
  TileCoord coord;
  Revision revision;                    // Last revision that changed anything in the tile.
  GeoBox bounds;
  LatLon frame_origin;                  // Origin of the tile frame (Tiling::FrameDefinition).
  std::string frame_definition;
  std::vector<Landmark> landmarks;      // Active master landmarks, ordered by id.
  std::vector<BorderRef> border_refs;   // Ordered by landmark id.
};

// Applying a TileChanges to the tile at since_revision gives the tile at to_revision
// (ApplyTileChanges below does exactly that).
struct TileChanges {
  TileId tile_id;
  Revision since_revision;
  Revision to_revision;
  std::vector<Landmark> added;          // Not in the tile at since_revision.
  std::vector<Landmark> changed;        // In it then, different now.
  std::vector<LandmarkId> removed_ids;  // In it then, not now (retired or moved away).
  std::vector<BorderRef> border_refs;   // The complete current list.
};

// Updates `tile` (content at changes.since_revision) to changes.to_revision.
void ApplyTileChanges(const TileChanges& changes, Tile* tile);

enum class ChangeOp { kAdd = 0, kModify = 1, kRetire = 2 };
const char* ChangeOpName(ChangeOp op);

// One entry of the change history: what one revision did to one landmark.
struct ChangeRecord {
  Revision revision;
  LandmarkId landmark_id;
  std::string source_id;
  ChangeOp op = ChangeOp::kAdd;
  TileId old_master_tile;               // 0 when the landmark was not active before.
  TileId new_master_tile;               // 0 when it is not active after.
  UnixTime time;
  std::string author;
};

struct RevisionInfo {
  Revision revision;
  UnixTime time;
  std::string author;
  std::string comment;
  int64_t num_changes = 0;
};

struct MapInfo {
  Revision revision;                    // 0 for an empty map.
  std::optional<GeoBox> bounds;         // Of the active landmarks.
  std::array<int64_t, kNumLandmarkClasses> active_per_class{};  // Indexed by LandmarkClass.
  int64_t landmark_count = 0;           // Active.
  int64_t total_landmark_rows = 0;      // All states.
  int64_t tile_count = 0;               // Tiles that hold or held content.
  int tile_level = Tiling::kDefaultLevel;
  int schema_version = 0;
  int64_t db_size_bytes = 0;
};

// One write transaction. All or nothing; commits as one new global revision, or changes nothing
// (and keeps the revision) when every upsert equals the stored content.
struct EditBatch {
  // Inserted, or updated when a landmark with the same provenance.source_id exists. id,
  // master_tile, revision and geometry_in_tile_m are ignored (the store sets them).
  std::vector<Landmark> upserts;
  std::vector<LandmarkId> retirements;  // Sets the state to kRetired.
  std::string author;                   // "mapctl import", an operator name.
  std::string comment;
  // Progress of a long batch (a bulk import): called with the number of upserts written into
  // the open transaction, after every `progress_every_upserts` of them and never for the last
  // one (the batch is not committed yet; Apply returning is the end). Null: no calls.
  std::function<void(int64_t upserts_written)> progress;
  int64_t progress_every_upserts = 100000;
};

struct EditResult {
  Revision revision;                    // The new revision, or the current one if no change.
  int64_t added = 0;
  int64_t modified = 0;
  int64_t unchanged = 0;
  int64_t retired = 0;
  std::vector<LandmarkId> upsert_ids;   // One per upsert, in order.
};

// ---- The interface ----

// The read path. Every method is const, never writes to the database, and is safe to call from
// many threads at once on one object (implementations document how).
class MapReader {
 public:
  virtual ~MapReader() = default;

  virtual const Tiling& tiling() const = 0;
  virtual StatusOr<Revision> GetRevision() const = 0;
  virtual StatusOr<MapInfo> GetMapInfo() const = 0;

  // NotFound for an unknown id / source id. Returns landmarks of every state.
  virtual StatusOr<Landmark> GetLandmark(LandmarkId id) const = 0;
  virtual StatusOr<Landmark> GetLandmarkBySourceId(std::string_view source_id) const = 0;
  virtual StatusOr<LandmarkList> QueryLandmarks(const LandmarkQuery& query) const = 0;

  // InvalidArgument for a malformed id or one of another level; NotFound for a tile that never
  // held content.
  virtual StatusOr<Tile> GetTile(TileId id) const = 0;
  virtual StatusOr<TileRef> GetTileRef(TileId id) const = 0;
  // Tiles that hold or held content covering an area, ordered by id. ResourceExhausted when the
  // area needs more than max_tiles grid cells.
  virtual StatusOr<std::vector<TileRef>> TilesInBox(const GeoBox& box, size_t max_tiles) const = 0;
  virtual StatusOr<std::vector<TileRef>> TilesInCircle(const LatLon& centre, double radius_m,
                                                       size_t max_tiles) const = 0;
  // What changed in a tile after `since` (a revision the caller held the tile at). since may be
  // 0 (everything is added) or any revision up to the current one; OutOfRange above it.
  virtual StatusOr<TileChanges> GetTileChanges(TileId id, Revision since) const = 0;

  // History of one landmark, oldest first.
  virtual StatusOr<std::vector<ChangeRecord>> GetLandmarkHistory(LandmarkId id) const = 0;
  // Revisions after `since`, oldest first, at most `max_revisions`.
  virtual StatusOr<std::vector<RevisionInfo>> GetRevisionsSince(Revision since,
                                                                size_t max_revisions) const = 0;
};

// The read/write store. Writers are serialised by the implementation; reads may run while a
// write is in progress and see the last committed revision.
class MapStore : public MapReader {
 public:
  virtual StatusOr<EditResult> Apply(const EditBatch& batch) = 0;
  virtual int SchemaVersion() const = 0;
};

struct MapStoreOptions {
  // Tile level of a new map (Tiling). An existing map keeps the level it was created with
  // (tile ids must not change); tiling() tells which.
  int tile_level = Tiling::kDefaultLevel;
  // Open without ever writing: no migration, no WAL switch, Apply() fails. A map that needs a
  // migration is FailedPrecondition. Use for servers that only serve.
  bool read_only = false;
  bool create_if_missing = true;
  // Readers kept open for concurrent const calls (more threads wait for a free one).
  int max_read_connections = 8;
  // Page size of a new map file, bytes (a power of two, 512..65536; an existing file keeps its
  // own). Larger pages make bulk imports cheaper (fewer pages to allocate, log and split) and a
  // tile fewer pages to read; smaller ones make a small edit write less to the WAL.
  int page_size_bytes = 8192;
  // SQLite page cache of the write connection, MiB (bulk imports like more).
  int cache_size_mib = 64;
  // Page caches and memory-mapped windows of all read connections together, MiB, shared out
  // evenly (at least 256 KiB of cache each). Their sum bounds what reads add to the process's
  // memory: every connection maps the file on its own, and a mapped page counts in the resident
  // set of each mapping that touched it. Serving random tiles of a 2 GB map with 16 connections
  // of 16 MiB cache + 64 MiB window each took mapserver to 649 MiB (mapdb/README.md, "Figures").
  // A tile is a few adjacent pages (schema version 4), so small caches cost little.
  int read_cache_total_mib = 64;
  int read_mmap_total_mib = 64;
};

// Opens a map store by location: "sqlite:PATH" or a plain PATH (SQLite). The only
// implementation today is SqliteMapStore; a "postgresql://..." one can be added here without
// touching callers.
StatusOr<std::unique_ptr<MapStore>> OpenMapStore(const std::string& location,
                                                 const MapStoreOptions& options = {});

}  // namespace rl::mapdb
