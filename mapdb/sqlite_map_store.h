#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mapdb/map_store.h"

namespace rl::mapdb {

namespace sqlite {
class Connection;
}

// MapStore on one SQLite file (schema: mapdb/sqlite_schema.cc, described in mapdb/README.md).
//
// Threading model. One object is shared by all threads of a process:
// - Reads (every const method) check out a connection from a pool of read-only connections
//   (SQLITE_OPEN_READONLY + PRAGMA query_only, at most options.max_read_connections; more callers
//   wait), run in one read transaction (one consistent snapshot per call) and return it. Each
//   pooled connection has its own prepared-statement and tile-frame caches, so readers share
//   nothing but the pool's mutex. A read never writes to the database.
// - Writes (Apply) use one separate read-write connection under a mutex: writers are
//   serialised, and WAL mode lets readers continue on the last committed revision meanwhile.
// Several processes may open the same file (SQLite file locking); one writer at a time.
class SqliteMapStore final : public MapStore {
 public:
  // Opens or creates `path`, migrating it to the latest schema version (unless read_only).
  static StatusOr<std::unique_ptr<SqliteMapStore>> Open(const std::string& path,
                                                        const MapStoreOptions& options = {});
  ~SqliteMapStore() override;

  const Tiling& tiling() const override { return tiling_; }
  StatusOr<Revision> GetRevision() const override;
  StatusOr<MapInfo> GetMapInfo() const override;
  StatusOr<Landmark> GetLandmark(LandmarkId id) const override;
  StatusOr<Landmark> GetLandmarkBySourceId(std::string_view source_id) const override;
  StatusOr<LandmarkList> QueryLandmarks(const LandmarkQuery& query) const override;
  StatusOr<Tile> GetTile(TileId id) const override;
  StatusOr<TileRef> GetTileRef(TileId id) const override;
  StatusOr<std::vector<TileRef>> TilesInBox(const GeoBox& box, size_t max_tiles) const override;
  StatusOr<std::vector<TileRef>> TilesInCircle(const LatLon& centre, double radius_m,
                                               size_t max_tiles) const override;
  StatusOr<TileChanges> GetTileChanges(TileId id, Revision since) const override;
  StatusOr<std::vector<ChangeRecord>> GetLandmarkHistory(LandmarkId id) const override;
  StatusOr<std::vector<RevisionInfo>> GetRevisionsSince(Revision since,
                                                        size_t max_revisions) const override;

  // A batch of at least this many new landmarks written into an empty store is a bulk load:
  // its secondary indexes are built after the rows (sqlite_map_store_write.cc).
  static constexpr size_t kBulkLoadMinLandmarks = 1000;

  StatusOr<EditResult> Apply(const EditBatch& batch) override;
  int SchemaVersion() const override { return schema_version_; }

  const std::string& path() const { return path_; }

 private:
  struct Reader;
  class ReaderLease;
  struct WriteState;

  SqliteMapStore(std::string path, MapStoreOptions options, Tiling tiling, int schema_version);
  StatusOr<ReaderLease> AcquireReader() const;
  void ReleaseReader(std::unique_ptr<Reader> reader) const;
  StatusOr<std::unique_ptr<Reader>> OpenReader() const;
  StatusOr<std::vector<TileRef>> RefsFor(const std::vector<TileId>& ids) const;

  // Write path (sqlite_map_store_write.cc).
  Status ApplyUpsert(const Landmark& in, WriteState* st, LandmarkId* out_id, EditResult* result);
  Status ApplyRetire(LandmarkId id, WriteState* st, EditResult* result);
  Status FlushPendingRows(WriteState* st);  // Bulk load: the rows waiting for their INSERT.
  Status FinishWrite(const EditBatch& batch, WriteState* st);

  std::string path_;
  MapStoreOptions options_;
  Tiling tiling_;
  int schema_version_;

  std::mutex write_mutex_;
  std::unique_ptr<sqlite::Connection> writer_;  // Null when opened read-only.

  mutable std::mutex pool_mutex_;
  mutable std::condition_variable pool_cv_;
  mutable std::vector<std::unique_ptr<Reader>> idle_readers_;
  mutable int open_readers_ = 0;
};

}  // namespace rl::mapdb
