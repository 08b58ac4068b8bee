#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "common/status.h"
#include "proto/observation.pb.h"

namespace rl::mapdb {

namespace sqlite {
class Connection;
}  // namespace sqlite

// Limits on one uploaded ObservationBatch (mapdb/README.md, "Fleet merge").
struct ObservationLimits {
  int64_t max_items = 50000;  // associated + candidates + negative records.
  int max_vertices = 64;      // Per geometry.
  int max_id_bytes = 128;     // batch_id, vehicle_id, drive_id, candidate_id.
  // Largest accepted 1-sigma position uncertainty of one observation, m (bigger is no evidence).
  double max_sigma_m = 50.0;
};

// Checks a batch before anything is stored: ids present and short, finite times with
// start <= end, a 0- or 9-element pose covariance, finite in-range WGS84 coordinates, finite
// symmetric positive semi-definite covariances, known classes (a candidate: its landmark_class, or
// without one its kind, point or line), non-negative counts, unique
// candidate ids. The message names the field and the record ("associated[3].covariance: ...").
// Landmark ids are checked against the map by ObservationStore::Ingest.
Status ValidateObservationBatch(const proto::v1::ObservationBatch& batch,
                                const ObservationLimits& limits);

// fleet_candidates.class of a point candidate whose class the vehicle does not know (a radar point
// feature, CANDIDATE_KIND_POINT): pole, tree or corner, resolved by the merge (mapdb/MERGE.md).
inline constexpr int kUnknownPointClass = -1;

// The fleet_candidates.class a candidate is stored with: its rl::LandmarkClass; kUnknownPointClass
// for a point of unknown class; LandmarkClass::kWall for a line of unknown class (wall-like).
// Candidates that passed ValidateObservationBatch always have one.
StatusOr<int> StoredCandidateClass(const proto::v1::LandmarkCandidate& candidate);

struct IngestResult {
  bool duplicate = false;   // The batch id was stored before; nothing changed.
  int64_t batch_seq = 0;    // Arrival number of the batch (observation_batches rowid).
  int64_t observations = 0; // Records stored (0 for a duplicate).
};

struct FleetStats {
  int64_t batches = 0;
  int64_t observations = 0;
  int64_t candidates = 0;
  int64_t negative = 0;
  int64_t vehicles = 0;
  int64_t drives = 0;
  int64_t merged_batch_seq = 0;  // Batches up to this arrival number are merged.
  int64_t last_batch_seq = 0;
  int64_t changes_by_status[6] = {0, 0, 0, 0, 0, 0};  // Indexed by proto ChangeStatus.
};

// The fleet side of a map database: uploaded observation batches and the merge's working tables
// (schema migrations 2 and 3 in mapdb/sqlite_schema.cc), on its own SQLite connection to the
// same file as the MapStore. Writes are `PRAGMA synchronous = FULL`: when Ingest returns, the
// batch is on disk (a process kill or power loss after the 2xx loses nothing).
//
// Thread-safe: one connection, one mutex; callers never hold a transaction of their own across
// a MapStore::Apply (the map store writes on another connection and would wait for the lock).
class ObservationStore {
 public:
  // Opens (and migrates) the map database at `path` ("sqlite:PATH" or PATH). The file must exist
  // unless create_if_missing.
  static StatusOr<std::unique_ptr<ObservationStore>> Open(const std::string& path,
                                                          bool create_if_missing = false);
  ~ObservationStore();
  ObservationStore(const ObservationStore&) = delete;
  ObservationStore& operator=(const ObservationStore&) = delete;

  // Validates and stores a batch in one committed transaction. A batch id stored before is a
  // duplicate: nothing changes (also when the content differs: the first upload wins).
  // InvalidArgument (naming the record) for a bad batch or an associated / negative landmark id
  // the map does not hold; nothing is stored then.
  StatusOr<IngestResult> Ingest(const proto::v1::ObservationBatch& batch,
                                const std::string& submitted_by, double received_unix_s,
                                const ObservationLimits& limits = {});

  StatusOr<FleetStats> Stats();

  // Runs `fn` with exclusive use of the connection (merge and review code in mapdb/).
  template <typename Fn>
  auto WithConnection(Fn&& fn) {
    std::lock_guard<std::mutex> lock(mu_);
    return fn(conn_.get());
  }

  const std::string& path() const { return path_; }

 private:
  ObservationStore(std::string path, std::unique_ptr<sqlite::Connection> conn);
  std::string path_;
  std::mutex mu_;
  std::unique_ptr<sqlite::Connection> conn_;
};

// Splits up to `max_batches` of the batches stored since the last call into the merge's
// per-record rows (fleet_observations, fleet_candidates, fleet_negative), on a connection in a
// write transaction (the merge's). Observation and candidate covariances get the drive's pose
// covariance added. True when more batches wait.
StatusOr<bool> ExpandObservationBatches(sqlite::Connection* c, int max_batches);

// "sqlite:PATH" -> PATH; PATH unchanged.
std::string SqlitePathOf(const std::string& location);

}  // namespace rl::mapdb
