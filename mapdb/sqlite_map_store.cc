#include "mapdb/sqlite_map_store.h"

#include <algorithm>
#include <map>
#include <sys/stat.h>

#include "mapdb/sqlite_db.h"
#include "mapdb/sqlite_landmark_row.h"
#include "mapdb/sqlite_map_store_internal.h"
#include "mapdb/sqlite_schema.h"

namespace rl::mapdb {

using sqlite::Connection;
using sqlite::Statement;
using sqlite::Transaction;

struct SqliteMapStore::Reader {
  std::unique_ptr<Connection> connection;
  sqlite::TileFrameCache frames;
};

// Returns its reader to the pool when it goes out of scope.
class SqliteMapStore::ReaderLease {
 public:
  ReaderLease(const SqliteMapStore* store, std::unique_ptr<Reader> r)
      : store_(store), reader_(std::move(r)) {}
  ReaderLease(ReaderLease&& o) noexcept : store_(o.store_), reader_(std::move(o.reader_)) {}
  ReaderLease& operator=(ReaderLease&&) = delete;
  ~ReaderLease() {
    if (reader_ == nullptr) return;
    reader_->connection->ResetAll();  // Ends any implicit read transaction.
    store_->ReleaseReader(std::move(reader_));
  }
  Connection* connection() const { return reader_->connection.get(); }
  sqlite::TileFrameCache* frames() const { return &reader_->frames; }

 private:
  const SqliteMapStore* store_;
  std::unique_ptr<Reader> reader_;
};

SqliteMapStore::SqliteMapStore(std::string path, MapStoreOptions options, Tiling tiling,
                               int schema_version)
    : path_(std::move(path)), options_(options), tiling_(tiling), schema_version_(schema_version) {}

SqliteMapStore::~SqliteMapStore() = default;

StatusOr<std::unique_ptr<SqliteMapStore>> SqliteMapStore::Open(const std::string& path,
                                                               const MapStoreOptions& options) {
  if (options.max_read_connections < 1) {
    return InvalidArgumentError("max_read_connections must be >= 1");
  }
  if (options.cache_size_mib < 1 || options.read_cache_total_mib < 1 ||
      options.read_mmap_total_mib < 0) {
    return InvalidArgumentError("cache sizes must be >= 1 MiB (mmap >= 0)");
  }
  const int page = options.page_size_bytes;
  if (page < 512 || page > 65536 || (page & (page - 1)) != 0) {
    return InvalidArgumentError("page_size_bytes must be a power of two in 512..65536, not " +
                                std::to_string(page));
  }
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (!exists && (options.read_only || !options.create_if_missing)) {
    return NotFoundError("map database '" + path + "' does not exist");
  }
  std::unique_ptr<Connection> writer;
  int level = options.tile_level;
  int version = 0;
  if (!options.read_only) {
    RL_ASSIGN_OR_RETURN(writer, Connection::Open(path, /*read_only=*/false, /*create=*/true));
    // Only a file without content takes a page size (before WAL mode writes its header).
    if (!exists) RL_RETURN_IF_ERROR(writer->Exec("PRAGMA page_size = " + std::to_string(page)));
    RL_RETURN_IF_ERROR(writer->Exec("PRAGMA journal_mode = WAL"));
    RL_RETURN_IF_ERROR(writer->Exec("PRAGMA synchronous = NORMAL"));  // Durable at checkpoints.
    RL_RETURN_IF_ERROR(
        writer->Exec("PRAGMA cache_size = -" + std::to_string(options.cache_size_mib * 1024)));
    RL_RETURN_IF_ERROR(writer->Exec("PRAGMA temp_store = MEMORY"));
    Status migrated = sqlite::Migrate(writer.get());
    if (!migrated.ok()) return migrated.WithContext("map database '" + path + "'");
    RL_RETURN_IF_ERROR(Tiling::Create(level).status());
    RL_ASSIGN_OR_RETURN(Statement * s,
                        writer->Prepare("INSERT OR IGNORE INTO meta (key, value) VALUES "
                                        "('tile_level', ?1)"));
    s->Bind(1, std::string_view(std::to_string(level)));
    RL_RETURN_IF_ERROR(s->Run());
  }
  // Read the stored level and version through a read-only connection.
  RL_ASSIGN_OR_RETURN(std::unique_ptr<Connection> probe,
                      Connection::Open(path, /*read_only=*/true, /*create=*/false));
  RL_ASSIGN_OR_RETURN(version, sqlite::ReadSchemaVersion(probe.get()));
  if (version != sqlite::LatestSchemaVersion()) {
    return FailedPreconditionError(
        "map database '" + path + "' has schema version " + std::to_string(version) +
        ", this program needs " + std::to_string(sqlite::LatestSchemaVersion()) +
        (options.read_only ? " (run `mapctl migrate --db FILE` to migrate it)" : ""));
  }
  RL_ASSIGN_OR_RETURN(Statement * s, probe->Prepare("SELECT value FROM meta WHERE key = 'tile_level'"));
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return DataLossError("map database '" + path + "' has no tile_level in meta");
  level = std::atoi(std::string(s->Text(0)).c_str());
  StatusOr<Tiling> tiling = Tiling::Create(level);
  if (!tiling.ok()) return DataLossError("map database '" + path + "': " + tiling.status().message());
  std::unique_ptr<SqliteMapStore> store(
      new SqliteMapStore(path, options, tiling.value(), version));
  store->writer_ = std::move(writer);
  return store;
}

StatusOr<std::unique_ptr<SqliteMapStore::Reader>> SqliteMapStore::OpenReader() const {
  auto reader = std::make_unique<Reader>();
  RL_ASSIGN_OR_RETURN(reader->connection,
                      Connection::Open(path_, /*read_only=*/true, /*create=*/false));
  const int64_t n = options_.max_read_connections;
  const int64_t cache_kib = std::max<int64_t>(256, int64_t{options_.read_cache_total_mib} * 1024 / n);
  const int64_t mmap_bytes = (int64_t{options_.read_mmap_total_mib} << 20) / n;
  RL_RETURN_IF_ERROR(reader->connection->Exec("PRAGMA cache_size = -" + std::to_string(cache_kib)));
  RL_RETURN_IF_ERROR(reader->connection->Exec("PRAGMA mmap_size = " + std::to_string(mmap_bytes)));
  return reader;
}

StatusOr<SqliteMapStore::ReaderLease> SqliteMapStore::AcquireReader() const {
  {
    std::unique_lock<std::mutex> lock(pool_mutex_);
    pool_cv_.wait(lock, [this] {
      return !idle_readers_.empty() || open_readers_ < options_.max_read_connections;
    });
    if (!idle_readers_.empty()) {
      std::unique_ptr<Reader> r = std::move(idle_readers_.back());
      idle_readers_.pop_back();
      return ReaderLease(this, std::move(r));
    }
    ++open_readers_;
  }
  StatusOr<std::unique_ptr<Reader>> r = OpenReader();
  if (!r.ok()) {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    --open_readers_;
    pool_cv_.notify_one();
    return r.status();
  }
  return ReaderLease(this, std::move(r).value());
}

void SqliteMapStore::ReleaseReader(std::unique_ptr<Reader> reader) const {
  std::lock_guard<std::mutex> lock(pool_mutex_);
  idle_readers_.push_back(std::move(reader));
  pool_cv_.notify_one();
}

StatusOr<Revision> SqliteMapStore::GetRevision() const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  return internal::ReadRevision(r.connection());
}

StatusOr<MapInfo> SqliteMapStore::GetMapInfo() const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  Connection* c = r.connection();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  MapInfo info;
  RL_ASSIGN_OR_RETURN(info.revision, internal::ReadRevision(c));
  info.tile_level = tiling_.level();
  info.schema_version = schema_version_;
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT class, state, count FROM class_counts"));
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    const int64_t cls = s->Int(0);
    if (cls < 0 || cls >= kNumLandmarkClasses) return DataLossError("class_counts: bad class");
    info.total_landmark_rows += s->Int(2);
    if (s->Int(1) == static_cast<int>(LandmarkState::kActive)) {
      info.active_per_class[cls] += s->Int(2);
      info.landmark_count += s->Int(2);
    }
  }
  RL_ASSIGN_OR_RETURN(info.bounds, internal::ReadBounds(c));
  RL_ASSIGN_OR_RETURN(s, c->Prepare("SELECT count(*) FROM tiles"));
  RL_ASSIGN_OR_RETURN(bool row, s->Step());
  info.tile_count = row ? s->Int(0) : 0;
  RL_ASSIGN_OR_RETURN(s, c->Prepare("SELECT page_count * page_size FROM pragma_page_count(), "
                                    "pragma_page_size()"));
  RL_ASSIGN_OR_RETURN(row, s->Step());
  info.db_size_bytes = row ? s->Int(0) : 0;
  RL_RETURN_IF_ERROR(tx->Commit());
  return info;
}

StatusOr<Landmark> SqliteMapStore::GetLandmark(LandmarkId id) const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      r.connection()->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumns +
                              " FROM landmarks WHERE id = ?1"));
  s->Bind(1, id.value());
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return NotFoundError("landmark " + std::to_string(id.value()) + " not found");
  RL_ASSIGN_OR_RETURN(Landmark l, sqlite::ReadLandmarkRow(*s));
  RL_RETURN_IF_ERROR(r.frames()->FillTileFrame(tiling_, &l));
  return l;
}

StatusOr<Landmark> SqliteMapStore::GetLandmarkBySourceId(std::string_view source_id) const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      r.connection()->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumns +
                              " FROM landmarks WHERE source_id = ?1"));
  s->Bind(1, source_id);
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return NotFoundError("landmark '" + std::string(source_id) + "' not found");
  RL_ASSIGN_OR_RETURN(Landmark l, sqlite::ReadLandmarkRow(*s));
  RL_RETURN_IF_ERROR(r.frames()->FillTileFrame(tiling_, &l));
  return l;
}

StatusOr<LandmarkList> SqliteMapStore::QueryLandmarks(const LandmarkQuery& q) const {
  RL_RETURN_IF_ERROR(q.bbox.Validate());
  int64_t class_mask = 0;
  for (LandmarkClass c : q.classes) class_mask |= int64_t{1} << static_cast<int>(c);
  if (q.classes.empty()) class_mask = (int64_t{1} << kNumLandmarkClasses) - 1;
  // A point, and a polyline that stays inside its master tile, lies in its master tile: the
  // rows of the tiles covering the box (one key range each). A box of more tiles than this is
  // read as one scan of the whole table instead. The polylines that leave their master tile
  // come from the R*Tree (schema version 5; files written before it also have the others there,
  // and the answer drops the duplicates).
  constexpr size_t kMaxTileRanges = 4096;
  const StatusOr<std::vector<TileId>> covering = tiling_.TilesCovering(q.bbox, kMaxTileRanges);
  if (!covering.ok() && covering.status().code() != Status::Code::kResourceExhausted) {
    return covering.status();
  }
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  Connection* c = r.connection();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  LandmarkList list;
  RL_ASSIGN_OR_RETURN(list.map_revision, internal::ReadRevision(c));
  std::vector<Landmark> found;
  // Reads the matching rows of `s` (kLandmarkColumns); the geometry is tested before the rest of
  // the row is decoded.
  auto collect = [&](Statement* s) -> Status {
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool row, s->Step());
      if (!row) return Status::Ok();
      RL_ASSIGN_OR_RETURN(const std::vector<LatLon> g, sqlite::DecodeGeometry(s->Blob(6)));
      GeoBox b = GeoBox::Empty();
      for (const LatLon& p : g) b.Extend(p);
      if (!b.Intersects(q.bbox)) continue;
      RL_ASSIGN_OR_RETURN(Landmark l, sqlite::ReadLandmarkRow(*s));
      found.push_back(std::move(l));
    }
  };
  const std::string filter =
      " ((1 << l.class) & ?5) != 0 AND (?6 OR l.state = 0)";
  if (covering.ok()) {
    RL_ASSIGN_OR_RETURN(Statement * s,
                        c->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumnsAliased +
                                   " FROM landmarks l WHERE l.master_tile = ?1 AND" + filter));
    for (TileId t : covering.value()) {
      s->Reset().Bind(1, static_cast<int64_t>(t.value())).Bind(5, class_mask);
      s->Bind(6, int64_t{q.include_inactive ? 1 : 0});
      RL_RETURN_IF_ERROR(collect(s));
    }
  } else {
    RL_ASSIGN_OR_RETURN(Statement * s,
                        c->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumnsAliased +
                                   " FROM landmarks l WHERE" + filter));
    s->Bind(5, class_mask).Bind(6, int64_t{q.include_inactive ? 1 : 0});
    RL_RETURN_IF_ERROR(collect(s));
  }
  // Polylines: the R*Tree. It stores float32 boxes rounded outwards: a superset, refined above.
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumnsAliased +
                 " FROM landmark_rtree r JOIN landmarks l ON l.id = r.id"
                 " WHERE r.max_lon >= ?1 AND r.min_lon <= ?3 AND r.max_lat >= ?2 AND"
                 " r.min_lat <= ?4 AND ((1 << l.class) & ?5) != 0 AND (?6 OR l.state = 0)"));
  s->Bind(1, q.bbox.min_lon_deg).Bind(2, q.bbox.min_lat_deg).Bind(3, q.bbox.max_lon_deg);
  s->Bind(4, q.bbox.max_lat_deg).Bind(5, class_mask).Bind(6, int64_t{q.include_inactive ? 1 : 0});
  RL_RETURN_IF_ERROR(collect(s));
  RL_RETURN_IF_ERROR(tx->Commit());
  std::sort(found.begin(), found.end(),
            [](const Landmark& a, const Landmark& b) { return a.id < b.id; });
  found.erase(std::unique(found.begin(), found.end(),
                          [](const Landmark& a, const Landmark& b) { return a.id == b.id; }),
              found.end());
  if (found.size() > q.max_results) {
    found.resize(q.max_results);
    list.truncated = true;
  }
  for (Landmark& l : found) RL_RETURN_IF_ERROR(r.frames()->FillTileFrame(tiling_, &l));
  list.landmarks = std::move(found);
  return list;
}

StatusOr<Tile> SqliteMapStore::GetTile(TileId id) const {
  RL_RETURN_IF_ERROR(tiling_.CheckTileId(id));
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  Connection* c = r.connection();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  Tile t;
  t.id = id;
  RL_ASSIGN_OR_RETURN(t.revision, internal::ReadTileRevision(c, id));
  t.coord = Tiling::Decode(id).value();
  t.bounds = tiling_.Bounds(id);
  t.frame_origin = tiling_.Center(id);
  t.frame_definition = tiling_.FrameDefinition(id);
  RL_ASSIGN_OR_RETURN(t.landmarks, internal::ReadTileLandmarks(c, tiling_, r.frames(), id));
  RL_ASSIGN_OR_RETURN(t.border_refs, internal::ReadBorderRefs(c, id));
  RL_RETURN_IF_ERROR(tx->Commit());
  return t;
}

StatusOr<TileRef> SqliteMapStore::GetTileRef(TileId id) const {
  RL_RETURN_IF_ERROR(tiling_.CheckTileId(id));
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  RL_ASSIGN_OR_RETURN(const Revision rev, internal::ReadTileRevision(r.connection(), id));
  return TileRef{id, rev};
}

StatusOr<std::vector<TileRef>> SqliteMapStore::RefsFor(const std::vector<TileId>& ids) const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  Connection* c = r.connection();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT revision FROM tiles WHERE id = ?1"));
  std::vector<TileRef> out;
  for (TileId id : ids) {
    s->Reset().Bind(1, static_cast<int64_t>(id.value()));
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (row) out.push_back(TileRef{id, Revision(s->Int(0))});
  }
  RL_RETURN_IF_ERROR(tx->Commit());
  return out;
}

StatusOr<std::vector<TileRef>> SqliteMapStore::TilesInBox(const GeoBox& box,
                                                          size_t max_tiles) const {
  RL_ASSIGN_OR_RETURN(const std::vector<TileId> ids, tiling_.TilesCovering(box, max_tiles));
  return RefsFor(ids);
}

StatusOr<std::vector<TileRef>> SqliteMapStore::TilesInCircle(const LatLon& centre,
                                                             double radius_m,
                                                             size_t max_tiles) const {
  RL_ASSIGN_OR_RETURN(const std::vector<TileId> ids,
                      tiling_.TilesCoveringCircle(centre, radius_m, max_tiles));
  return RefsFor(ids);
}

StatusOr<TileChanges> SqliteMapStore::GetTileChanges(TileId id, Revision since) const {
  RL_RETURN_IF_ERROR(tiling_.CheckTileId(id));
  if (since.value() < 0) return InvalidArgumentError("since must be >= 0");
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  Connection* c = r.connection();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  RL_ASSIGN_OR_RETURN(const Revision current, internal::ReadRevision(c));
  if (since > current) {
    return OutOfRangeError("since=" + std::to_string(since.value()) +
                           " is after the map's revision " + std::to_string(current.value()));
  }
  TileChanges out;
  out.tile_id = id;
  out.since_revision = since;
  RL_ASSIGN_OR_RETURN(out.to_revision, internal::ReadTileRevision(c, id));
  // Per landmark: present in the tile before its first change after `since` (old_tile) and
  // after its last one (new_tile). See the change_log and tile_bulk_adds
  // comments in sqlite_schema.cc.
  struct Span {
    int64_t first_revision = INT64_MAX, last_revision = -1;
    bool was_present = false, is_present = false;
  };
  std::map<int64_t, Span> spans;
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare("SELECT landmark_id, revision, old_tile, new_tile FROM landmark_changes"
                 " WHERE new_tile = ?1 AND revision > ?2"
                 " UNION ALL SELECT landmark_id, revision, old_tile, new_tile FROM landmark_changes"
                 " WHERE old_tile = ?1 AND revision > ?2"));
  s->Bind(1, static_cast<int64_t>(id.value())).Bind(2, since.value());
  const int64_t tile = static_cast<int64_t>(id.value());
  auto add_row = [&spans](int64_t landmark_id, int64_t rev, bool old_here, bool new_here) {
    Span& span = spans[landmark_id];
    if (rev < span.first_revision) {
      span.first_revision = rev;
      span.was_present = old_here;
    }
    if (rev > span.last_revision) {
      span.last_revision = rev;
      span.is_present = new_here;
    }
  };
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    add_row(s->Int(0), s->Int(1), !s->IsNull(2) && s->Int(2) == tile,
            !s->IsNull(3) && s->Int(3) == tile);
  }
  // Bulk-load adds (schema version 5): one row per id range, each id an add into this tile.
  RL_ASSIGN_OR_RETURN(s, c->Prepare("SELECT first_id, last_id, revision FROM tile_bulk_adds"
                                    " WHERE tile = ?1 AND revision > ?2"));
  s->Bind(1, tile).Bind(2, since.value());
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    for (int64_t lid = s->Int(0); lid <= s->Int(1); ++lid) add_row(lid, s->Int(2), false, true);
  }
  RL_ASSIGN_OR_RETURN(
      Statement * get,
      c->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumns + " FROM landmarks WHERE id = ?1"));
  for (const auto& [landmark_id, span] : spans) {
    if (!span.is_present) {
      if (span.was_present) out.removed_ids.push_back(LandmarkId(landmark_id));
      continue;
    }
    get->Reset().Bind(1, landmark_id);
    RL_ASSIGN_OR_RETURN(const bool row, get->Step());
    if (!row) return DataLossError("change_log names landmark " + std::to_string(landmark_id) +
                                   " that does not exist");
    RL_ASSIGN_OR_RETURN(Landmark l, sqlite::ReadLandmarkRow(*get));
    RL_RETURN_IF_ERROR(r.frames()->FillTileFrame(tiling_, &l));
    (span.was_present ? out.changed : out.added).push_back(std::move(l));
  }
  RL_ASSIGN_OR_RETURN(out.border_refs, internal::ReadBorderRefs(c, id));
  RL_RETURN_IF_ERROR(tx->Commit());
  return out;
}

StatusOr<std::vector<ChangeRecord>> SqliteMapStore::GetLandmarkHistory(LandmarkId id) const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  Connection* c = r.connection();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT source_id FROM landmarks WHERE id = ?1"));
  s->Bind(1, id.value());
  RL_ASSIGN_OR_RETURN(bool row, s->Step());
  if (!row) return NotFoundError("landmark " + std::to_string(id.value()) + " not found");
  const std::string source_id(s->Text(0));
  // The per-landmark rows, and the bulk-load range that holds the id (schema version 5; ranges
  // do not overlap, so it is the one with the highest first_id <= id, if it reaches the id).
  RL_ASSIGN_OR_RETURN(
      s, c->Prepare("SELECT c.revision, c.op, c.old_tile, c.new_tile, r.time_unix_s, r.author"
                    " FROM landmark_changes c JOIN revisions r ON r.revision = c.revision"
                    " WHERE c.landmark_id = ?1"
                    " UNION ALL SELECT b.revision, 0, NULL, b.tile, r.time_unix_s, r.author"
                    " FROM tile_bulk_adds b JOIN revisions r ON r.revision = b.revision"
                    " WHERE b.first_id = (SELECT max(first_id) FROM tile_bulk_adds"
                    " WHERE first_id <= ?1) AND b.last_id >= ?1"
                    " ORDER BY 1"));
  s->Bind(1, id.value());
  std::vector<ChangeRecord> out;
  while (true) {
    RL_ASSIGN_OR_RETURN(row, s->Step());
    if (!row) break;
    ChangeRecord rec;
    rec.revision = Revision(s->Int(0));
    rec.landmark_id = id;
    rec.source_id = source_id;
    const int64_t op = s->Int(1);
    if (op < 0 || op > 2) return DataLossError("change_log: bad op");
    rec.op = static_cast<ChangeOp>(op);
    rec.old_master_tile = TileId(s->IsNull(2) ? 0 : static_cast<uint64_t>(s->Int(2)));
    rec.new_master_tile = TileId(s->IsNull(3) ? 0 : static_cast<uint64_t>(s->Int(3)));
    rec.time = UnixTime{s->Double(4)};
    rec.author = std::string(s->Text(5));
    out.push_back(std::move(rec));
  }
  RL_RETURN_IF_ERROR(tx->Commit());
  return out;
}

StatusOr<std::vector<RevisionInfo>> SqliteMapStore::GetRevisionsSince(Revision since,
                                                                      size_t max_revisions) const {
  RL_ASSIGN_OR_RETURN(ReaderLease r, AcquireReader());
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      r.connection()->Prepare("SELECT revision, time_unix_s, author, comment, num_changes"
                              " FROM revisions WHERE revision > ?1 ORDER BY revision LIMIT ?2"));
  s->Bind(1, since.value()).Bind(2, static_cast<int64_t>(std::min<size_t>(max_revisions, INT64_MAX)));
  std::vector<RevisionInfo> out;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    out.push_back(RevisionInfo{Revision(s->Int(0)), UnixTime{s->Double(1)},
                               std::string(s->Text(2)), std::string(s->Text(3)), s->Int(4)});
  }
  return out;
}

}  // namespace rl::mapdb
