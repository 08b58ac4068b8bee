#include "mapdb/sqlite_schema.h"

#include <chrono>

namespace rl::mapdb::sqlite {
namespace {

// Version 1: the landmark map with revisions and change history.
constexpr const char* kSchema1 = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL) WITHOUT ROWID;

-- One row per committed write: the global map revision.
CREATE TABLE revisions (
  revision INTEGER PRIMARY KEY,
  time_unix_s REAL NOT NULL,
  author TEXT NOT NULL,
  comment TEXT NOT NULL,
  num_changes INTEGER NOT NULL
);

-- Current content of every landmark, all states. geometry: little-endian float64 pairs
-- (lat_deg, lon_deg) per vertex. master_tile: mapdb/tiling.h id (< 2^49, fits int64).
CREATE TABLE landmarks (
  id INTEGER PRIMARY KEY,
  source_id TEXT NOT NULL UNIQUE,
  class INTEGER NOT NULL,
  state INTEGER NOT NULL,
  master_tile INTEGER NOT NULL,
  revision INTEGER NOT NULL,
  content_hash INTEGER NOT NULL,
  geometry BLOB NOT NULL,
  cov_ee_m2 REAL NOT NULL,
  cov_en_m2 REAL NOT NULL,
  cov_nn_m2 REAL NOT NULL,
  source INTEGER NOT NULL,
  dataset TEXT NOT NULL,
  drive_ids TEXT NOT NULL,          -- Newline-separated.
  observation_count INTEGER NOT NULL,
  first_seen_unix_s REAL NOT NULL,
  last_seen_unix_s REAL NOT NULL,
  properties TEXT NOT NULL          -- JSON object.
);
CREATE INDEX landmarks_by_tile ON landmarks(master_tile);

-- Landmark counts per class and state, kept by every write so map statistics need no scan.
CREATE TABLE class_counts (
  class INTEGER NOT NULL,
  state INTEGER NOT NULL,
  count INTEGER NOT NULL,
  PRIMARY KEY (class, state)
) WITHOUT ROWID;

-- Spatial index over the WGS84 bounding box of each landmark (rowid = landmarks.id).
CREATE VIRTUAL TABLE landmark_rtree USING rtree(id, min_lon, max_lon, min_lat, max_lat);

-- Tiles that hold or held content. revision: last revision that changed the tile.
CREATE TABLE tiles (
  id INTEGER PRIMARY KEY,
  revision INTEGER NOT NULL,
  num_landmarks INTEGER NOT NULL    -- Active master landmarks.
);

-- Active landmarks passing through a tile other than their master tile.
CREATE TABLE border_refs (
  tile INTEGER NOT NULL,
  landmark_id INTEGER NOT NULL,
  PRIMARY KEY (tile, landmark_id)
) WITHOUT ROWID;
CREATE INDEX border_refs_by_landmark ON border_refs(landmark_id);

-- The change history: what each revision did to each landmark. old_tile / new_tile: the master
-- tile while the landmark was active before / after the change (NULL when not active). Changes
-- since a revision for a tile are computed from it (SqliteMapStore::GetTileChanges).
-- old_content: the serialized rl.proto.v1.Landmark before the change (NULL for an add), so a
-- change can be reverted.
CREATE TABLE change_log (
  landmark_id INTEGER NOT NULL,
  revision INTEGER NOT NULL,
  op INTEGER NOT NULL,
  old_tile INTEGER,
  new_tile INTEGER,
  old_content BLOB,
  PRIMARY KEY (landmark_id, revision)
) WITHOUT ROWID;
CREATE INDEX change_log_by_new_tile ON change_log(new_tile, revision) WHERE new_tile IS NOT NULL;
CREATE INDEX change_log_by_old_tile ON change_log(old_tile, revision) WHERE old_tile IS NOT NULL;
)sql";

// Version 2: durable fleet observations and reviewed change proposals (used by the fleet-merge
// feature; nothing writes them yet).
constexpr const char* kSchema2 = R"sql(
CREATE TABLE observation_batches (
  batch_id TEXT PRIMARY KEY,
  vehicle_id TEXT NOT NULL,
  drive_id TEXT NOT NULL,
  start_unix_s REAL NOT NULL,
  end_unix_s REAL NOT NULL,
  received_unix_s REAL NOT NULL,
  map_revision INTEGER NOT NULL,
  payload BLOB NOT NULL             -- Serialized rl.proto.v1.ObservationBatch.
);
CREATE INDEX observation_batches_by_drive ON observation_batches(drive_id);

CREATE TABLE change_proposals (
  id INTEGER PRIMARY KEY,
  kind INTEGER NOT NULL,            -- rl.proto.v1.ChangeKind
  status INTEGER NOT NULL,          -- rl.proto.v1.ChangeStatus
  landmark_id INTEGER,
  before BLOB,                      -- Serialized rl.proto.v1.Landmark.
  after BLOB,
  evidence BLOB NOT NULL,           -- Serialized rl.proto.v1.ChangeEvidence.
  created_unix_s REAL NOT NULL,
  applied_revision INTEGER,
  reverted_revision INTEGER
);
CREATE INDEX change_proposals_by_status ON change_proposals(status, id);

CREATE TABLE proposal_batches (
  proposal_id INTEGER NOT NULL,
  batch_id TEXT NOT NULL,
  PRIMARY KEY (proposal_id, batch_id)
) WITHOUT ROWID;

CREATE TABLE decisions (
  id INTEGER PRIMARY KEY,
  proposal_id INTEGER NOT NULL,
  verdict INTEGER NOT NULL,         -- rl.proto.v1.Verdict
  operator TEXT NOT NULL,
  comment TEXT NOT NULL,
  decided_unix_s REAL NOT NULL
);
CREATE INDEX decisions_by_proposal ON decisions(proposal_id);
)sql";

// Version 3: fleet-merge working tables. Every ObservationBatch row (observation_batches) is
// split into one row per associated observation, candidate and negative evidence record, keyed
// by the batch's rowid (batch_seq, increasing in arrival order). change_id: the change proposal
// that used the row (NULL while unused; -1: absorbed by an existing landmark).
constexpr const char* kSchema3 = R"sql(
CREATE TABLE fleet_observations (
  id INTEGER PRIMARY KEY,
  batch_seq INTEGER NOT NULL,       -- observation_batches.rowid
  landmark_id INTEGER NOT NULL,
  lat_deg REAL NOT NULL,            -- Point, or the centroid of an observed polyline part.
  lon_deg REAL NOT NULL,
  cov_ee_m2 REAL NOT NULL,
  cov_en_m2 REAL NOT NULL,
  cov_nn_m2 REAL NOT NULL,
  num_detections INTEGER NOT NULL,
  first_seen_unix_s REAL NOT NULL,
  last_seen_unix_s REAL NOT NULL,
  change_id INTEGER
);
CREATE INDEX fleet_observations_by_landmark ON fleet_observations(landmark_id);
CREATE INDEX fleet_observations_by_batch ON fleet_observations(batch_seq);

CREATE TABLE fleet_candidates (
  id INTEGER PRIMARY KEY,
  batch_seq INTEGER NOT NULL,
  candidate_id TEXT NOT NULL,
  class INTEGER NOT NULL,           -- rl::LandmarkClass
  lat_deg REAL NOT NULL,
  lon_deg REAL NOT NULL,
  cov_ee_m2 REAL NOT NULL,
  cov_en_m2 REAL NOT NULL,
  cov_nn_m2 REAL NOT NULL,
  num_detections INTEGER NOT NULL,
  first_seen_unix_s REAL NOT NULL,
  change_id INTEGER
);
CREATE INDEX fleet_candidates_open ON fleet_candidates(class) WHERE change_id IS NULL;

CREATE TABLE fleet_negative (
  id INTEGER PRIMARY KEY,
  batch_seq INTEGER NOT NULL,
  landmark_id INTEGER NOT NULL,
  num_passes INTEGER NOT NULL,
  expected_detections REAL NOT NULL,
  last_checked_unix_s REAL NOT NULL,
  change_id INTEGER
);
CREATE INDEX fleet_negative_by_landmark ON fleet_negative(landmark_id);
CREATE INDEX fleet_negative_by_batch ON fleet_negative(batch_seq);

-- Who uploaded a batch (the token's name), next to the vehicle id the batch claims.
CREATE TABLE fleet_batch_origin (
  batch_id TEXT PRIMARY KEY,
  submitted_by TEXT NOT NULL
) WITHOUT ROWID;

-- Merge bookkeeping: last_batch_seq (batches merged so far).
CREATE TABLE fleet_merge_state (key TEXT PRIMARY KEY, value INTEGER NOT NULL) WITHOUT ROWID;

-- A decision may change the map (approve, revert): the revision it produced.
ALTER TABLE decisions ADD COLUMN revision INTEGER;
CREATE INDEX decisions_by_time ON decisions(decided_unix_s);
CREATE INDEX change_proposals_by_landmark ON change_proposals(landmark_id);
)sql";

// Version 4: the landmark rows clustered by tile, and the R*Tree for polylines only.
// - `landmarks` becomes a WITHOUT ROWID table keyed by (master_tile, id): a tile's rows are one
//   contiguous key range (a few adjacent pages) instead of rows scattered in insertion order,
//   which made GetTile 5x slower at 1e7 landmarks than at 1e4 (mapdb/README.md, "Figures").
//   Ids are allocated by the store (max(id) + 1, as the rowid table did) and stay unique through
//   `landmarks_by_id`, which also holds master_tile (a secondary index of a WITHOUT ROWID table
//   carries the primary key), so id -> tile lookups need no table access.
// - A point's bounding box is the point, and the point lies in its master tile: the clustered
//   key answers box queries for points (the tiles covering the box). The R*Tree keeps the
//   polylines (walls, fences, curbs, ...), whose boxes reach into tiles other than their own.
//   Point entries cost as much to insert as the rest of a landmark's rows together.
constexpr const char* kSchema4 = R"sql(
CREATE TABLE landmarks_v4 (
  master_tile INTEGER NOT NULL,
  id INTEGER NOT NULL,
  source_id TEXT NOT NULL,
  class INTEGER NOT NULL,
  state INTEGER NOT NULL,
  revision INTEGER NOT NULL,
  content_hash INTEGER NOT NULL,
  geometry BLOB NOT NULL,
  cov_ee_m2 REAL NOT NULL,
  cov_en_m2 REAL NOT NULL,
  cov_nn_m2 REAL NOT NULL,
  source INTEGER NOT NULL,
  dataset TEXT NOT NULL,
  drive_ids TEXT NOT NULL,
  observation_count INTEGER NOT NULL,
  first_seen_unix_s REAL NOT NULL,
  last_seen_unix_s REAL NOT NULL,
  properties TEXT NOT NULL,
  PRIMARY KEY (master_tile, id)
) WITHOUT ROWID;
INSERT INTO landmarks_v4 (master_tile, id, source_id, class, state, revision, content_hash,
    geometry, cov_ee_m2, cov_en_m2, cov_nn_m2, source, dataset, drive_ids, observation_count,
    first_seen_unix_s, last_seen_unix_s, properties)
  SELECT master_tile, id, source_id, class, state, revision, content_hash, geometry, cov_ee_m2,
    cov_en_m2, cov_nn_m2, source, dataset, drive_ids, observation_count, first_seen_unix_s,
    last_seen_unix_s, properties
  FROM landmarks ORDER BY master_tile, id;
DROP TABLE landmarks;
ALTER TABLE landmarks_v4 RENAME TO landmarks;
CREATE UNIQUE INDEX landmarks_by_id ON landmarks(id);
CREATE UNIQUE INDEX landmarks_by_source_id ON landmarks(source_id);
DELETE FROM landmark_rtree WHERE id IN (SELECT id FROM landmarks WHERE length(geometry) <= 16);
)sql";

// Version 5: a bulk load (the first batch of an import into an empty store) records its adds
// per tile, not per landmark. Its ids are given in tile order, so the active landmarks it adds
// to a tile are one id range: one `tile_bulk_adds` row (tile, revision, first_id..last_id)
// stands for last_id - first_id + 1 change-log rows (op add, no old tile, no old content).
// The per-landmark table becomes `landmark_changes` (its indexes keep their names), and
// `change_log` is now a view of both with the ranges expanded, so a reader of the whole history
// (revert) sees the same rows as before; the store's own readers query the two tables.
// From this version on the writer puts only the polylines that leave their master tile into
// `landmark_rtree` (the others lie inside a tile under any box that meets them, and are found
// like points); entries written before stay (a superset: box queries drop the duplicates).
constexpr const char* kSchema5 = R"sql(
ALTER TABLE change_log RENAME TO landmark_changes;
CREATE TABLE tile_bulk_adds (
  tile INTEGER NOT NULL,
  revision INTEGER NOT NULL,
  first_id INTEGER NOT NULL,
  last_id INTEGER NOT NULL,
  PRIMARY KEY (tile, revision, first_id)
) WITHOUT ROWID;
CREATE UNIQUE INDEX tile_bulk_adds_by_id ON tile_bulk_adds(first_id);
CREATE VIEW change_log (landmark_id, revision, op, old_tile, new_tile, old_content) AS
  SELECT landmark_id, revision, op, old_tile, new_tile, old_content FROM landmark_changes
  UNION ALL
  SELECT id, revision, 0, NULL, tile, NULL FROM (
    WITH RECURSIVE ids (id, last_id, revision, tile) AS (
      SELECT first_id, last_id, revision, tile FROM tile_bulk_adds
      UNION ALL SELECT id + 1, last_id, revision, tile FROM ids WHERE id < last_id)
    SELECT id, revision, tile FROM ids);
)sql";

double NowUnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> kMigrations = {
      {1, "landmarks, tiles, revisions, change history, R*Tree", kSchema1},
      {2, "fleet observations, change proposals, decisions", kSchema2},
      {3, "fleet merge: observations, candidates, negative evidence", kSchema3},
      {4, "landmarks clustered by tile; R*Tree for polylines only", kSchema4},
      {5, "bulk adds logged per tile id range; change_log a view", kSchema5},
  };
  return kMigrations;
}

int LatestSchemaVersion() { return Migrations().back().version; }

StatusOr<int> ReadSchemaVersion(Connection* c) {
  RL_ASSIGN_OR_RETURN(Statement * exists,
                      c->Prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND "
                                 "name = 'schema_version'"));
  RL_ASSIGN_OR_RETURN(bool row, exists->Step());
  RL_CHECK(row);
  if (exists->Int(0) == 0) return 0;
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT coalesce(max(version), 0) FROM schema_version"));
  RL_ASSIGN_OR_RETURN(row, s->Step());
  RL_CHECK(row);
  return static_cast<int>(s->Int(0));
}

Status Migrate(Connection* c) {
  RL_RETURN_IF_ERROR(c->Exec(
      "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY, "
      "applied_unix_s REAL NOT NULL, summary TEXT NOT NULL)"));
  RL_ASSIGN_OR_RETURN(const int current, ReadSchemaVersion(c));
  // The version queries stopped on their row; left so, they would pin this connection's read
  // snapshot, and its next BEGIN IMMEDIATE after another connection's commit fails at once
  // with SQLITE_BUSY (snapshot too old) instead of waiting.
  c->ResetAll();
  if (current > LatestSchemaVersion()) {
    return FailedPreconditionError("map database '" + c->path() + "' has schema version " +
                                   std::to_string(current) + ", newer than this program's " +
                                   std::to_string(LatestSchemaVersion()));
  }
  for (const Migration& m : Migrations()) {
    if (m.version <= current) continue;
    RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
    RL_RETURN_IF_ERROR(c->Exec(m.sql).WithContext("migration " + std::to_string(m.version)));
    RL_ASSIGN_OR_RETURN(Statement * s,
                        c->Prepare("INSERT INTO schema_version (version, applied_unix_s, summary) "
                                   "VALUES (?1, ?2, ?3)"));
    s->Bind(1, int64_t{m.version}).Bind(2, NowUnixSeconds()).Bind(3, std::string_view(m.summary));
    RL_RETURN_IF_ERROR(s->Run());
    RL_RETURN_IF_ERROR(tx->Commit());
  }
  return Status::Ok();
}

}  // namespace rl::mapdb::sqlite
