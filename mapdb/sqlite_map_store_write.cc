// The write path of SqliteMapStore: one EditBatch = one transaction = one revision.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <string_view>
#include <unordered_set>

#include "mapdb/landmark_proto.h"
#include "mapdb/sqlite_db.h"
#include "mapdb/sqlite_landmark_row.h"
#include "mapdb/sqlite_map_store.h"
#include "mapdb/sqlite_map_store_internal.h"

namespace rl::mapdb {

using sqlite::Connection;
using sqlite::Statement;
using sqlite::Transaction;

struct SqliteMapStore::WriteState {
  Revision revision;
  int64_t next_id = 1;                                  // Id of the next new landmark.
  int64_t num_changes = 0;
  std::map<TileId, int64_t> tile_delta;                 // Changed tiles: active-count delta.
  std::map<std::pair<int, int>, int64_t> class_delta;   // (class, state) -> count delta.
  GeoBox added_bounds = GeoBox::Empty();                // Of newly active geometry.
  // The per-landmark statements, looked up in the connection's cache once per batch (building
  // and hashing their SQL text per landmark cost ~10 % of a bulk import).
  Statement* find = nullptr;    // By source id.
  Statement* insert = nullptr;
  Statement* update = nullptr;
  Statement* rtree = nullptr;
  Statement* log = nullptr;
  // Bulk load (schema version 5): the active adds are logged as per-tile id ranges
  // (`tile_bulk_adds`); `range_*` is the range being extended, written when it ends.
  bool bulk = false;
  Statement* bulk_add = nullptr;
  TileId range_tile;
  std::string drives_scratch, geometry_scratch;  // BindLandmark's buffers.
  // Bulk load: new rows wait here and go in kRowsPerInsert at a time (one multi-row INSERT
  // costs the statement's fixed overhead once; ~5 % of a bulk load).
  struct PendingRow {
    const Landmark* landmark = nullptr;
    TileId master;
    uint64_t hash = 0;
    LandmarkId id;
    std::string drives, geometry;
  };
  static constexpr int kRowsPerInsert = 32;
  std::array<PendingRow, kRowsPerInsert> pending;
  int num_pending = 0;
  Statement* insert_many = nullptr;
  int64_t range_first_id = 0, range_last_id = -1;  // Empty while last < first.
  // Bulk load: the master tile of the upsert being applied, from Apply's tile sort, so that
  // ApplyUpsert does not compute it again (TileFor and Anchor were ~6 % of a bulk load).
  bool sorted_master_known = false;
  TileId sorted_master;
};

namespace {

constexpr const char* kLandmarkValues =
    "source_id = ?1, class = ?2, state = ?3, master_tile = ?4, revision = ?5, content_hash = ?6,"
    " geometry = ?7, cov_ee_m2 = ?8, cov_en_m2 = ?9, cov_nn_m2 = ?10, source = ?11,"
    " dataset = ?12, drive_ids = ?13, observation_count = ?14, first_seen_unix_s = ?15,"
    " last_seen_unix_s = ?16, properties = ?17";

constexpr const char* kInsertColumns =
    "INSERT INTO landmarks (source_id, class, state, master_tile, revision, content_hash,"
    " geometry, cov_ee_m2, cov_en_m2, cov_nn_m2, source, dataset, drive_ids, observation_count,"
    " first_seen_unix_s, last_seen_unix_s, properties, id) VALUES ";

// "(?b+1, ..., ?b+18), ..." for `rows` rows.
std::string InsertSql(int rows) {
  std::string sql = kInsertColumns;
  for (int r = 0; r < rows; ++r) {
    sql += r == 0 ? "(" : ", (";
    for (int k = 1; k <= 18; ++k) {
      sql += "?" + std::to_string(18 * r + k) + (k < 18 ? ", " : ")");
    }
  }
  return sql;
}

// Binds without copies: `l`, `*drives` and `*geometry` (scratch buffers that the caller keeps)
// must outlive the statement's step.
// Parameters base + 1 .. base + 17 (base = 18 * row for a row of a multi-row insert).
void BindLandmark(const Landmark& l, TileId master, Revision rev, uint64_t hash, Statement* s,
                  std::string* drives, std::string* geometry, int base = 0) {
  drives->clear();
  for (size_t i = 0; i < l.provenance.drive_ids.size(); ++i) {
    if (i > 0) *drives += '\n';
    *drives += l.provenance.drive_ids[i];
  }
  *geometry = sqlite::EncodeGeometry(l.geometry_wgs84);
  s->BindTextNoCopy(base + 1, l.provenance.source_id)
      .Bind(base + 2, int64_t{static_cast<int>(l.landmark_class)})
      .Bind(base + 3, int64_t{static_cast<int>(l.state)})
      .Bind(base + 4, static_cast<int64_t>(master.value()))
      .Bind(base + 5, rev.value())
      .Bind(base + 6, static_cast<int64_t>(hash))
      .BindBlobNoCopy(base + 7, geometry->data(), geometry->size())
      .Bind(base + 8, l.covariance_en_m2(0, 0))
      .Bind(base + 9, 0.5 * (l.covariance_en_m2(0, 1) + l.covariance_en_m2(1, 0)))
      .Bind(base + 10, l.covariance_en_m2(1, 1))
      .Bind(base + 11, int64_t{static_cast<int>(l.provenance.source)})
      .BindTextNoCopy(base + 12, l.provenance.dataset)
      .BindTextNoCopy(base + 13, *drives)
      .Bind(base + 14, l.evidence.observation_count)
      .Bind(base + 15, l.evidence.first_seen.seconds)
      .Bind(base + 16, l.evidence.last_seen.seconds)
      .BindTextNoCopy(base + 17, l.properties_json);
}

GeoBox BoxOf(const std::vector<LatLon>& g) {
  GeoBox b = GeoBox::Empty();
  for (const LatLon& p : g) b.Extend(p);
  return b;
}

// The R*Tree: the boxes of polylines that reach beyond their master tile (schema version 5).
constexpr const char* kWriteRtree =
    "INSERT OR REPLACE INTO landmark_rtree (id, min_lon, max_lon, min_lat, max_lat)"
    " VALUES (?1, ?2, ?3, ?4, ?5)";

Status WriteRtree(Statement* s, LandmarkId id, const GeoBox& b) {
  s->ResetForRebind().Bind(1, id.value()).Bind(2, b.min_lon_deg).Bind(3, b.max_lon_deg);
  s->Bind(4, b.min_lat_deg).Bind(5, b.max_lat_deg);
  return s->Run();
}

Status DeleteRtree(Connection* c, LandmarkId id) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("DELETE FROM landmark_rtree WHERE id = ?1"));
  s->Bind(1, id.value());
  return s->Run();
}

StatusOr<std::set<TileId>> ReplaceBorderRefs(Connection* c, LandmarkId id,
                                             const std::set<TileId>& refs) {
  std::set<TileId> old;
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("SELECT tile FROM border_refs WHERE landmark_id = ?1"));
  s->Bind(1, id.value());
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    old.insert(TileId(static_cast<uint64_t>(s->Int(0))));
  }
  if (old == refs) return std::set<TileId>();
  RL_ASSIGN_OR_RETURN(s, c->Prepare("DELETE FROM border_refs WHERE landmark_id = ?1"));
  s->Bind(1, id.value());
  RL_RETURN_IF_ERROR(s->Run());
  RL_ASSIGN_OR_RETURN(s, c->Prepare("INSERT INTO border_refs (tile, landmark_id) VALUES (?1, ?2)"));
  for (TileId t : refs) {
    s->Reset().Bind(1, static_cast<int64_t>(t.value())).Bind(2, id.value());
    RL_RETURN_IF_ERROR(s->Run());
  }
  std::set<TileId> changed;  // Symmetric difference: these tiles' reference lists changed.
  for (TileId t : old) if (refs.count(t) == 0) changed.insert(t);
  for (TileId t : refs) if (old.count(t) == 0) changed.insert(t);
  return changed;
}

// Two edits of one landmark in one batch make one history entry: keep the first's "before".
constexpr const char* kLogChange =
    "INSERT INTO landmark_changes (landmark_id, revision, op, old_tile, new_tile, old_content)"
    " VALUES (?1, ?2, ?3, ?4, ?5, ?6)"
    " ON CONFLICT (landmark_id, revision) DO UPDATE SET new_tile = excluded.new_tile,"
    " op = CASE WHEN op = 0 THEN 0 ELSE excluded.op END";

Status LogChange(Statement* s, LandmarkId id, Revision rev, ChangeOp op,
                 std::optional<TileId> old_tile, std::optional<TileId> new_tile,
                 const std::string* old_content) {
  s->ResetForRebind().Bind(1, id.value()).Bind(2, rev.value()).Bind(3, int64_t{static_cast<int>(op)});
  if (old_tile.has_value()) s->Bind(4, static_cast<int64_t>(old_tile->value())); else s->BindNull(4);
  if (new_tile.has_value()) s->Bind(5, static_cast<int64_t>(new_tile->value())); else s->BindNull(5);
  if (old_content != nullptr) s->BindBlob(6, old_content->data(), old_content->size());
  else s->BindNull(6);
  return s->Run();
}

// One bulk-load range: the active landmarks first_id..last_id were added to `tile`.
// Nothing for an empty range (last_id < first_id).
Status WriteBulkRange(Statement* s, TileId tile, Revision rev, int64_t first_id, int64_t last_id) {
  if (last_id < first_id) return Status::Ok();
  s->ResetForRebind().Bind(1, static_cast<int64_t>(tile.value())).Bind(2, rev.value());
  s->Bind(3, first_id).Bind(4, last_id);
  return s->Run();
}

std::string SerializeOld(const Landmark& old) {
  proto::v1::Landmark pb;
  ToProto(old, &pb);
  return pb.SerializeAsString();
}

// The secondary indexes that a bulk load rebuilds: every index of `landmarks` and `landmark_changes`
// except the primary keys. Returns their CREATE statements (as stored in sqlite_master, so the
// rebuilt ones are the migrations' own) after dropping them.
StatusOr<std::vector<std::string>> DropBulkLoadIndexes(Connection* c) {
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("SELECT name, sql FROM sqlite_master WHERE type = 'index' AND"
                                 " tbl_name IN ('landmarks', 'landmark_changes') AND"
                                 " sql IS NOT NULL"
                                 " ORDER BY name"));
  std::vector<std::string> names, sql;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    names.emplace_back(s->Text(0));
    sql.emplace_back(s->Text(1));
  }
  c->ResetAll();  // DROP INDEX fails while a statement of the connection is still on a row.
  for (const std::string& name : names) {
    RL_RETURN_IF_ERROR(c->Exec("DROP INDEX \"" + name + "\""));
  }
  return sql;
}

double NowUnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

StatusOr<EditResult> SqliteMapStore::Apply(const EditBatch& batch) {
  if (writer_ == nullptr) {
    return FailedPreconditionError("map database '" + path_ + "' is open read-only");
  }
  std::lock_guard<std::mutex> lock(write_mutex_);
  Connection* c = writer_.get();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
  RL_ASSIGN_OR_RETURN(const Revision current, internal::ReadRevision(c));
  WriteState st;
  st.revision = Revision(current.value() + 1);
  {
    RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT coalesce(max(id), 0) FROM landmarks"));
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    RL_CHECK(row);
    st.next_id = s->Int(0) + 1;
    s->Reset();
  }
  RL_ASSIGN_OR_RETURN(st.find, c->Prepare(std::string("SELECT content_hash, ") +
                                          sqlite::kLandmarkColumns +
                                          " FROM landmarks WHERE source_id = ?1"));
  RL_ASSIGN_OR_RETURN(st.insert, c->Prepare(InsertSql(1)));
  // Changing master_tile moves the row to its new tile's key range.
  RL_ASSIGN_OR_RETURN(st.update, c->Prepare(std::string("UPDATE landmarks SET ") +
                                            kLandmarkValues + " WHERE master_tile = ?19 AND id = ?18"));
  RL_ASSIGN_OR_RETURN(st.rtree, c->Prepare(kWriteRtree));
  RL_ASSIGN_OR_RETURN(st.log, c->Prepare(kLogChange));
  EditResult result;
  bool unique = true;  // No source id twice in the batch.
  // Write in tile (Morton) order: neighbouring rows land in the same B-tree and R*Tree pages,
  // which makes bulk imports several times faster than random order. Ids still come back in
  // input order. A batch that names a source id twice keeps its order (the last one wins).
  std::vector<size_t> order(batch.upserts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<uint64_t> key(batch.upserts.size(), 0);
  std::vector<bool> key_is_master(batch.upserts.size(), false);  // TileFor succeeded.
  {
    std::unordered_set<std::string_view> seen;
    seen.reserve(batch.upserts.size());
    for (size_t i = 0; i < batch.upserts.size() && unique; ++i) {
      const Landmark& l = batch.upserts[i];
      unique = seen.insert(l.provenance.source_id).second;
      if (!l.geometry_wgs84.empty()) {
        const StatusOr<TileId> t = tiling_.TileFor(Tiling::Anchor(l.geometry_wgs84));
        if (t.ok()) {
          key[i] = t->value();
          key_is_master[i] = true;  // Tiling::MasterTile is TileFor(Anchor(geometry)).
        }
      }
    }
    if (unique) {
      std::stable_sort(order.begin(), order.end(), [&key](size_t a, size_t b) { return key[a] < key[b]; });
    }
  }
  // Bulk load into an empty store (an import into an empty store is one batch): no landmark can
  // exist yet, so the per-landmark source-id lookup is skipped; the secondary indexes of
  // `landmarks` and `landmark_changes` are dropped and rebuilt at the end of the transaction
  // (CREATE INDEX sorts once instead of inserting entries in random key order); and the active
  // adds are logged as one id range per tile (`tile_bulk_adds`, schema version 5). Same
  // transaction: readers never see the store without the indexes, and a failed batch rolls the
  // drop back.
  std::vector<std::string> rebuild;
  const bool bulk = st.next_id == 1 && unique && batch.retirements.empty() &&
                    batch.upserts.size() >= kBulkLoadMinLandmarks;
  if (bulk) {
    RL_ASSIGN_OR_RETURN(rebuild, DropBulkLoadIndexes(c));
    st.find = nullptr;
    st.bulk = true;
    RL_ASSIGN_OR_RETURN(st.insert_many, c->Prepare(InsertSql(WriteState::kRowsPerInsert)));
    RL_ASSIGN_OR_RETURN(st.bulk_add, c->Prepare("INSERT INTO tile_bulk_adds (tile, revision,"
                                                " first_id, last_id) VALUES (?1, ?2, ?3, ?4)"));
  }
  result.upsert_ids.assign(batch.upserts.size(), LandmarkId(0));
  const int64_t progress_every = std::max<int64_t>(1, batch.progress_every_upserts);
  int64_t written = 0;
  for (size_t i : order) {
    st.sorted_master_known = bulk && key_is_master[i];
    if (st.sorted_master_known) st.sorted_master = TileId(key[i]);
    Status s = ApplyUpsert(batch.upserts[i], &st, &result.upsert_ids[i], &result);
    if (!s.ok()) return s.WithContext("upsert " + std::to_string(i));
    ++written;
    if (batch.progress && written % progress_every == 0 &&
        written < static_cast<int64_t>(order.size())) {
      batch.progress(written);
    }
  }
  RL_RETURN_IF_ERROR(FlushPendingRows(&st).WithContext("bulk load"));
  RL_RETURN_IF_ERROR(WriteBulkRange(st.bulk_add, st.range_tile, st.revision, st.range_first_id,
                                    st.range_last_id));
  for (LandmarkId id : batch.retirements) RL_RETURN_IF_ERROR(ApplyRetire(id, &st, &result));
  if (st.num_changes == 0) {
    result.revision = current;  // Nothing changed: the transaction rolls back, no new revision.
    return result;
  }
  for (const std::string& sql : rebuild) {
    RL_RETURN_IF_ERROR(c->Exec(sql).WithContext("rebuilding an index after a bulk load"));
  }
  RL_RETURN_IF_ERROR(FinishWrite(batch, &st));
  RL_RETURN_IF_ERROR(tx->Commit());
  result.revision = st.revision;
  return result;
}

Status SqliteMapStore::ApplyUpsert(const Landmark& in, WriteState* st, LandmarkId* out_id,
                                   EditResult* result) {
  Connection* c = writer_.get();
  RL_RETURN_IF_ERROR(ValidateLandmark(in));
  const uint64_t hash = ContentHash(in);
  Statement* find = st->find;  // Null in a bulk load into an empty store.
  bool exists = false;
  if (find != nullptr) {
    find->Reset().Bind(1, std::string_view(in.provenance.source_id));
    RL_ASSIGN_OR_RETURN(exists, find->Step());
  }
  std::optional<Landmark> old;
  if (exists) {
    if (static_cast<uint64_t>(find->Int(0)) == hash) {
      *out_id = LandmarkId(find->Int(1));
      ++result->unchanged;
      return Status::Ok();
    }
    RL_ASSIGN_OR_RETURN(old, sqlite::ReadLandmarkRow(*find, 1));
  }
  TileId master;
  if (st->sorted_master_known) {
    master = st->sorted_master;
  } else {
    RL_ASSIGN_OR_RETURN(master, tiling_.MasterTile(in.geometry_wgs84));
  }
  const bool active = in.state == LandmarkState::kActive;
  std::set<TileId> refs;       // Border references (active polylines only).
  bool leaves_master = false;  // A polyline that reaches into tiles besides its master tile.
  // Bulk load: a polyline whose vertices all lie in its master tile touches no other tile (a
  // tile is a square in the tile coordinates in which TilesTouched walks the segments, and a
  // square is convex), which most do (~96 % at 1e4), so the walk is skipped for them.
  bool inside_master = st->bulk && in.geometry_wgs84.size() > 1;
  for (size_t v = 0; inside_master && v < in.geometry_wgs84.size(); ++v) {
    const StatusOr<TileId> t = tiling_.TileFor(in.geometry_wgs84[v]);
    inside_master = t.ok() && *t == master;
  }
  if (in.geometry_wgs84.size() > 1 && !inside_master) {
    RL_ASSIGN_OR_RETURN(const std::vector<TileId> touched, tiling_.TilesTouched(in.geometry_wgs84));
    for (TileId t : touched) {
      if (t == master) continue;
      leaves_master = true;
      if (active) refs.insert(t);
    }
  }
  LandmarkId id;
  if (old.has_value()) {
    id = old->id;
    Statement* s = st->update;
    s->ResetForRebind();
    BindLandmark(in, master, st->revision, hash, s, &st->drives_scratch, &st->geometry_scratch);
    s->Bind(18, id.value()).Bind(19, static_cast<int64_t>(old->master_tile.value()));
    RL_RETURN_IF_ERROR(s->Run());
  } else if (st->bulk) {
    id = LandmarkId(st->next_id++);
    WriteState::PendingRow& row = st->pending[static_cast<size_t>(st->num_pending++)];
    row.landmark = &in;
    row.master = master;
    row.hash = hash;
    row.id = id;
    if (st->num_pending == WriteState::kRowsPerInsert) RL_RETURN_IF_ERROR(FlushPendingRows(st));
  } else {
    Statement* s = st->insert;
    s->ResetForRebind();
    id = LandmarkId(st->next_id++);
    BindLandmark(in, master, st->revision, hash, s, &st->drives_scratch, &st->geometry_scratch);
    s->Bind(18, id.value());
    RL_RETURN_IF_ERROR(s->Run());
  }
  const GeoBox box = BoxOf(in.geometry_wgs84);
  // The R*Tree holds the polylines that leave their master tile (schema version 5); a box
  // query finds every other landmark through the tiles under the box.
  if (leaves_master) {
    RL_RETURN_IF_ERROR(WriteRtree(st->rtree, id, box));
  } else if (old.has_value() && old->geometry_wgs84.size() > 1) {
    RL_RETURN_IF_ERROR(DeleteRtree(c, id));  // Its entry, if it had one, is stale.
  }
  if (old.has_value() || !refs.empty()) {
    RL_ASSIGN_OR_RETURN(const std::set<TileId> changed_refs, ReplaceBorderRefs(c, id, refs));
    for (TileId t : changed_refs) st->tile_delta[t] += 0;
  }
  const bool was_active = old.has_value() && old->state == LandmarkState::kActive;
  if (was_active) st->tile_delta[old->master_tile] -= 1;
  if (active) {
    st->tile_delta[master] += 1;
    st->added_bounds.Extend(LatLon{box.min_lat_deg, box.min_lon_deg});
    st->added_bounds.Extend(LatLon{box.max_lat_deg, box.max_lon_deg});
  }
  if (old.has_value()) {
    st->class_delta[{static_cast<int>(old->landmark_class), static_cast<int>(old->state)}] -= 1;
  }
  st->class_delta[{static_cast<int>(in.landmark_class), static_cast<int>(in.state)}] += 1;
  const ChangeOp op = !old.has_value() ? ChangeOp::kAdd
                      : in.state == LandmarkState::kRetired ? ChangeOp::kRetire
                                                            : ChangeOp::kModify;
  if (st->bulk && active) {
    // Ids are given in tile order, so a tile's adds are one id range (schema version 5).
    if (master != st->range_tile || id.value() != st->range_last_id + 1) {
      RL_RETURN_IF_ERROR(WriteBulkRange(st->bulk_add, st->range_tile, st->revision,
                                        st->range_first_id, st->range_last_id));
      st->range_tile = master;
      st->range_first_id = id.value();
    }
    st->range_last_id = id.value();
  } else {
    const std::string old_content = old.has_value() ? SerializeOld(*old) : std::string();
    RL_RETURN_IF_ERROR(LogChange(st->log, id, st->revision, op,
                                 was_active ? std::optional<TileId>(old->master_tile) : std::nullopt,
                                 active ? std::optional<TileId>(master) : std::nullopt,
                                 old.has_value() ? &old_content : nullptr));
  }
  ++st->num_changes;
  if (old.has_value()) ++result->modified; else ++result->added;
  *out_id = id;
  return Status::Ok();
}

Status SqliteMapStore::FlushPendingRows(WriteState* st) {
  const bool full = st->num_pending == WriteState::kRowsPerInsert;
  Statement* s = full ? st->insert_many : st->insert;  // The rest go one by one.
  for (int r = 0; r < st->num_pending; ++r) {
    WriteState::PendingRow& row = st->pending[static_cast<size_t>(r)];
    const int base = full ? 18 * r : 0;
    if (!full || r == 0) s->ResetForRebind();
    BindLandmark(*row.landmark, row.master, st->revision, row.hash, s, &row.drives,
                 &row.geometry, base);
    s->Bind(base + 18, row.id.value());
    if (!full) RL_RETURN_IF_ERROR(s->Run());
  }
  if (full) RL_RETURN_IF_ERROR(s->Run());
  st->num_pending = 0;
  return Status::Ok();
}

Status SqliteMapStore::ApplyRetire(LandmarkId id, WriteState* st, EditResult* result) {
  Connection* c = writer_.get();
  RL_ASSIGN_OR_RETURN(Statement * find,
                      c->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumns +
                                 " FROM landmarks WHERE id = ?1"));
  find->Bind(1, id.value());
  RL_ASSIGN_OR_RETURN(const bool exists, find->Step());
  if (!exists) return NotFoundError("retire: landmark " + std::to_string(id.value()) + " not found");
  RL_ASSIGN_OR_RETURN(const Landmark old, sqlite::ReadLandmarkRow(*find));
  if (old.state == LandmarkState::kRetired) return Status::Ok();
  Landmark retired = old;
  retired.state = LandmarkState::kRetired;
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("UPDATE landmarks SET state = ?1, revision = ?2, content_hash = ?3"
                                 " WHERE master_tile = ?5 AND id = ?4"));
  s->Bind(1, int64_t{static_cast<int>(LandmarkState::kRetired)}).Bind(2, st->revision.value());
  s->Bind(3, static_cast<int64_t>(ContentHash(retired))).Bind(4, id.value());
  s->Bind(5, static_cast<int64_t>(old.master_tile.value()));
  RL_RETURN_IF_ERROR(s->Run());
  RL_ASSIGN_OR_RETURN(const std::set<TileId> changed_refs, ReplaceBorderRefs(c, id, {}));
  for (TileId t : changed_refs) st->tile_delta[t] += 0;
  const bool was_active = old.state == LandmarkState::kActive;
  if (was_active) st->tile_delta[old.master_tile] -= 1;
  st->class_delta[{static_cast<int>(old.landmark_class), static_cast<int>(old.state)}] -= 1;
  st->class_delta[{static_cast<int>(old.landmark_class),
                   static_cast<int>(LandmarkState::kRetired)}] += 1;
  const std::string old_content = SerializeOld(old);
  RL_RETURN_IF_ERROR(LogChange(st->log, id, st->revision, ChangeOp::kRetire,
                               was_active ? std::optional<TileId>(old.master_tile) : std::nullopt,
                               std::nullopt, &old_content));
  ++st->num_changes;
  ++result->retired;
  return Status::Ok();
}

Status SqliteMapStore::FinishWrite(const EditBatch& batch, WriteState* st) {
  Connection* c = writer_.get();
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("INSERT INTO revisions (revision, time_unix_s, author, comment,"
                                 " num_changes) VALUES (?1, ?2, ?3, ?4, ?5)"));
  s->Bind(1, st->revision.value()).Bind(2, NowUnixSeconds()).Bind(3, std::string_view(batch.author));
  s->Bind(4, std::string_view(batch.comment)).Bind(5, st->num_changes);
  RL_RETURN_IF_ERROR(s->Run());
  RL_ASSIGN_OR_RETURN(
      s, c->Prepare("INSERT INTO tiles (id, revision, num_landmarks) VALUES (?1, ?2, max(?3, 0))"
                    " ON CONFLICT (id) DO UPDATE SET revision = excluded.revision,"
                    " num_landmarks = num_landmarks + ?3"));
  for (const auto& [tile, delta] : st->tile_delta) {
    s->Reset().Bind(1, static_cast<int64_t>(tile.value())).Bind(2, st->revision.value());
    s->Bind(3, delta);
    RL_RETURN_IF_ERROR(s->Run());
  }
  RL_ASSIGN_OR_RETURN(
      s, c->Prepare("INSERT INTO class_counts (class, state, count) VALUES (?1, ?2, ?3)"
                    " ON CONFLICT (class, state) DO UPDATE SET count = count + excluded.count"));
  for (const auto& [key, delta] : st->class_delta) {
    if (delta == 0) continue;
    s->Reset().Bind(1, int64_t{key.first}).Bind(2, int64_t{key.second}).Bind(3, delta);
    RL_RETURN_IF_ERROR(s->Run());
  }
  if (!st->added_bounds.IsEmpty()) {
    RL_ASSIGN_OR_RETURN(std::optional<GeoBox> bounds, internal::ReadBounds(c));
    GeoBox b = bounds.value_or(GeoBox::Empty());
    b.Extend(LatLon{st->added_bounds.min_lat_deg, st->added_bounds.min_lon_deg});
    b.Extend(LatLon{st->added_bounds.max_lat_deg, st->added_bounds.max_lon_deg});
    char text[160];
    std::snprintf(text, sizeof(text), "%.17g,%.17g,%.17g,%.17g", b.min_lon_deg, b.min_lat_deg,
                  b.max_lon_deg, b.max_lat_deg);
    RL_ASSIGN_OR_RETURN(s, c->Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES ('bounds', ?1)"));
    s->Bind(1, std::string_view(text));
    RL_RETURN_IF_ERROR(s->Run());
  }
  return Status::Ok();
}

}  // namespace rl::mapdb
