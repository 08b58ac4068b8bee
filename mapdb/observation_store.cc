#include "mapdb/observation_store.h"

#include <cmath>
#include <set>
#include <unordered_set>
#include <string_view>

#include "mapdb/landmark_proto.h"
#include "mapdb/sqlite_db.h"
#include "mapdb/sqlite_schema.h"

namespace rl::mapdb {
namespace {

using sqlite::Connection;
using sqlite::Statement;
using sqlite::Transaction;

std::string Field(const char* list, int index, const char* field) {
  return std::string(list) + "[" + std::to_string(index) + "]." + field;
}

Status CheckId(const std::string& value, const std::string& name, const ObservationLimits& limits,
               bool required) {
  if (required && value.empty()) return InvalidArgumentError(name + " is empty");
  if (static_cast<int>(value.size()) > limits.max_id_bytes) {
    return InvalidArgumentError(name + " is longer than " + std::to_string(limits.max_id_bytes) +
                                " bytes");
  }
  for (char c : value) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return InvalidArgumentError(name + " holds a control character");
  }
  return Status::Ok();
}

Status CheckTime(double t, const std::string& name, bool required) {
  if (!std::isfinite(t)) return InvalidArgumentError(name + " is not finite");
  if (required && t <= 0.0) return InvalidArgumentError(name + " is missing (0)");
  if (t < 0.0 || t > 4102444800.0) {  // 2100-01-01.
    return InvalidArgumentError(name + " = " + std::to_string(t) + " is not a Unix time");
  }
  return Status::Ok();
}

Status CheckGeometry(const google::protobuf::RepeatedPtrField<proto::v1::LatLon>& geometry,
                     const std::string& name, const ObservationLimits& limits) {
  if (geometry.empty()) return InvalidArgumentError(name + " is empty");
  if (geometry.size() > limits.max_vertices) {
    return InvalidArgumentError(name + " has " + std::to_string(geometry.size()) +
                                " vertices, more than " + std::to_string(limits.max_vertices));
  }
  for (int i = 0; i < geometry.size(); ++i) {
    const proto::v1::LatLon& p = geometry[i];
    if (!std::isfinite(p.lat_deg()) || !std::isfinite(p.lon_deg())) {
      return InvalidArgumentError(name + "[" + std::to_string(i) + "] is not finite");
    }
    if (std::abs(p.lat_deg()) > 85.05 || std::abs(p.lon_deg()) > 180.0) {
      return InvalidArgumentError(name + "[" + std::to_string(i) + "] = (" +
                                  std::to_string(p.lat_deg()) + ", " +
                                  std::to_string(p.lon_deg()) +
                                  ") is out of range (|lat| <= 85.05, |lon| <= 180)");
    }
  }
  return Status::Ok();
}

Status CheckCovariance(const proto::v1::Covariance2& c, const std::string& name,
                       const ObservationLimits& limits) {
  const double ee = c.ee_m2(), en = c.en_m2(), nn = c.nn_m2();
  if (!std::isfinite(ee) || !std::isfinite(en) || !std::isfinite(nn)) {
    return InvalidArgumentError(name + " is not finite");
  }
  if (ee <= 0.0 || nn <= 0.0 || ee * nn - en * en <= 0.0) {
    return InvalidArgumentError(name + " is not positive definite (ee=" + std::to_string(ee) +
                                ", en=" + std::to_string(en) + ", nn=" + std::to_string(nn) +
                                ")");
  }
  const double max_var = limits.max_sigma_m * limits.max_sigma_m;
  if (ee > max_var || nn > max_var) {
    return InvalidArgumentError(name + ": sigma above " + std::to_string(limits.max_sigma_m) +
                                " m is no evidence");
  }
  return Status::Ok();
}

// The point a record contributes: its point, or the centroid of its polyline part.
proto::v1::LatLon Representative(
    const google::protobuf::RepeatedPtrField<proto::v1::LatLon>& geometry) {
  proto::v1::LatLon out;
  double lat = 0, lon = 0;
  for (const auto& p : geometry) {
    lat += p.lat_deg();
    lon += p.lon_deg();
  }
  out.set_lat_deg(lat / geometry.size());
  out.set_lon_deg(lon / geometry.size());
  return out;
}

// A candidate's class: landmark_class when the vehicle knows it (then a kind, if sent, must agree
// with it), else the kind (a radar point or line feature). `prefix` is "candidates[i].".
Status CheckCandidateClass(const proto::v1::LandmarkCandidate& c, const std::string& prefix) {
  if (c.has_kind() && !proto::v1::CandidateKind_IsValid(c.kind())) {
    return InvalidArgumentError(prefix + "kind is " + std::to_string(c.kind()) +
                                ", not a candidate kind");
  }
  const bool has_kind = c.has_kind() && c.kind() != proto::v1::CANDIDATE_KIND_UNSPECIFIED;
  if (c.landmark_class() == proto::v1::LANDMARK_CLASS_UNSPECIFIED) {
    if (has_kind) return Status::Ok();
    return InvalidArgumentError(prefix + "landmark_class is 0, not a landmark class, and no kind "
                                "(point or line) is given");
  }
  const StatusOr<LandmarkClass> cls = FromProto(c.landmark_class());
  if (!cls.ok()) {
    return InvalidArgumentError(prefix + "landmark_class is " + std::to_string(c.landmark_class()) +
                                ", not a landmark class");
  }
  if (has_kind && (c.kind() == proto::v1::CANDIDATE_KIND_LINE) != IsLinearClass(*cls)) {
    return InvalidArgumentError(prefix + "kind " + proto::v1::CandidateKind_Name(c.kind()) +
                                " contradicts landmark_class " +
                                proto::v1::LandmarkClass_Name(c.landmark_class()));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<int> StoredCandidateClass(const proto::v1::LandmarkCandidate& c) {
  if (c.landmark_class() == proto::v1::LANDMARK_CLASS_UNSPECIFIED) {
    if (c.has_kind() && c.kind() == proto::v1::CANDIDATE_KIND_POINT) return kUnknownPointClass;
    if (c.has_kind() && c.kind() == proto::v1::CANDIDATE_KIND_LINE) {
      return static_cast<int>(LandmarkClass::kWall);
    }
    return InvalidArgumentError("candidate '" + c.candidate_id() + "' has neither a class nor a kind");
  }
  RL_ASSIGN_OR_RETURN(const LandmarkClass cls, FromProto(c.landmark_class()));
  return static_cast<int>(cls);
}

static Status InsertObservationRows(sqlite::Connection* c, const proto::v1::ObservationBatch& batch,
                             int64_t batch_seq) {
  // Pose uncertainty of the drive adds to every observation's own covariance.
  double pose_ee = 0, pose_en = 0, pose_nn = 0;
  if (batch.pose_covariance_size() == 9) {
    pose_ee = batch.pose_covariance(0);
    pose_en = batch.pose_covariance(1);
    pose_nn = batch.pose_covariance(4);
  }
  RL_ASSIGN_OR_RETURN(
      Statement * obs,
      c->Prepare("INSERT INTO fleet_observations (batch_seq, landmark_id, lat_deg, lon_deg, "
                 "cov_ee_m2, cov_en_m2, cov_nn_m2, num_detections, first_seen_unix_s, "
                 "last_seen_unix_s) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)"));
  for (const proto::v1::AssociatedObservation& a : batch.associated()) {
    const proto::v1::LatLon p = Representative(a.estimated_geometry_wgs84());
    obs->Reset()
        .Bind(1, batch_seq)
        .Bind(2, int64_t{a.landmark_id()})
        .Bind(3, p.lat_deg())
        .Bind(4, p.lon_deg())
        .Bind(5, a.covariance().ee_m2() + pose_ee)
        .Bind(6, a.covariance().en_m2() + pose_en)
        .Bind(7, a.covariance().nn_m2() + pose_nn)
        .Bind(8, int64_t{a.num_detections()})
        .Bind(9, a.first_seen_unix_s())
        .Bind(10, a.last_seen_unix_s());
    RL_RETURN_IF_ERROR(obs->Run());
  }
  RL_ASSIGN_OR_RETURN(
      Statement * cand,
      c->Prepare("INSERT INTO fleet_candidates (batch_seq, candidate_id, class, lat_deg, "
                 "lon_deg, cov_ee_m2, cov_en_m2, cov_nn_m2, num_detections, first_seen_unix_s) "
                 "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)"));
  for (const proto::v1::LandmarkCandidate& k : batch.candidates()) {
    const proto::v1::LatLon p = Representative(k.geometry_wgs84());
    RL_ASSIGN_OR_RETURN(const int stored_class, StoredCandidateClass(k));
    cand->Reset()
        .Bind(1, batch_seq)
        .Bind(2, std::string_view(k.candidate_id()))
        .Bind(3, int64_t{stored_class})
        .Bind(4, p.lat_deg())
        .Bind(5, p.lon_deg())
        .Bind(6, k.covariance().ee_m2() + pose_ee)
        .Bind(7, k.covariance().en_m2() + pose_en)
        .Bind(8, k.covariance().nn_m2() + pose_nn)
        .Bind(9, int64_t{k.num_detections()})
        .Bind(10, k.first_seen_unix_s());
    RL_RETURN_IF_ERROR(cand->Run());
  }
  RL_ASSIGN_OR_RETURN(
      Statement * neg,
      c->Prepare("INSERT INTO fleet_negative (batch_seq, landmark_id, num_passes, "
                 "expected_detections, last_checked_unix_s) VALUES (?1, ?2, ?3, ?4, ?5)"));
  for (const proto::v1::NegativeEvidence& n : batch.negative()) {
    neg->Reset()
        .Bind(1, batch_seq)
        .Bind(2, int64_t{n.landmark_id()})
        .Bind(3, int64_t{n.num_passes()})
        .Bind(4, n.expected_detections())
        .Bind(5, n.last_checked_unix_s());
    RL_RETURN_IF_ERROR(neg->Run());
  }
  return Status::Ok();
}

StatusOr<bool> ExpandObservationBatches(sqlite::Connection* c, int max_batches) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare(
      "SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = 'expanded_batch_seq'), 0)"));
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  const int64_t cursor = row ? s->Int(0) : 0;
  s->Reset();
  std::vector<std::pair<int64_t, std::string>> pending;
  {
    RL_ASSIGN_OR_RETURN(Statement * q, c->Prepare(
        "SELECT rowid, payload FROM observation_batches WHERE rowid > ?1 ORDER BY rowid LIMIT ?2"));
    q->Bind(1, cursor).Bind(2, int64_t{max_batches} + 1);
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool r, q->Step());
      if (!r) break;
      pending.emplace_back(q->Int(0), std::string(q->Blob(1)));
    }
  }
  if (pending.empty()) return false;
  const bool more = static_cast<int>(pending.size()) > max_batches;
  if (more) pending.pop_back();
  for (const auto& [seq, payload] : pending) {
    proto::v1::ObservationBatch batch;
    if (!batch.ParseFromString(payload)) {
      return DataLossError("observation batch #" + std::to_string(seq) + " does not parse");
    }
    RL_RETURN_IF_ERROR(InsertObservationRows(c, batch, seq));
  }
  RL_ASSIGN_OR_RETURN(Statement * w, c->Prepare(
      "INSERT INTO fleet_merge_state (key, value) VALUES ('expanded_batch_seq', ?1) "
      "ON CONFLICT(key) DO UPDATE SET value = excluded.value"));
  w->Bind(1, pending.back().first);
  RL_RETURN_IF_ERROR(w->Run());
  return more;
}

std::string SqlitePathOf(const std::string& location) {
  constexpr std::string_view kPrefix = "sqlite:";
  if (location.compare(0, kPrefix.size(), kPrefix) == 0) return location.substr(kPrefix.size());
  return location;
}

Status ValidateObservationBatch(const proto::v1::ObservationBatch& b,
                                const ObservationLimits& limits) {
  RL_RETURN_IF_ERROR(CheckId(b.batch_id(), "batch_id", limits, true));
  RL_RETURN_IF_ERROR(CheckId(b.vehicle_id(), "vehicle_id", limits, true));
  RL_RETURN_IF_ERROR(CheckId(b.drive_id(), "drive_id", limits, true));
  RL_RETURN_IF_ERROR(CheckTime(b.start_unix_s(), "start_unix_s", true));
  RL_RETURN_IF_ERROR(CheckTime(b.end_unix_s(), "end_unix_s", true));
  if (b.end_unix_s() < b.start_unix_s()) {
    return InvalidArgumentError("end_unix_s is before start_unix_s");
  }
  if (b.pose_covariance_size() != 0 && b.pose_covariance_size() != 9) {
    return InvalidArgumentError("pose_covariance has " + std::to_string(b.pose_covariance_size()) +
                                " elements; expected 0 or 9 (3x3 row-major)");
  }
  for (int i = 0; i < b.pose_covariance_size(); ++i) {
    if (!std::isfinite(b.pose_covariance(i))) {
      return InvalidArgumentError("pose_covariance[" + std::to_string(i) + "] is not finite");
    }
  }
  if (b.pose_covariance_size() == 9) {
    for (int d = 0; d < 3; ++d) {
      if (b.pose_covariance(4 * d) < 0.0) {
        return InvalidArgumentError("pose_covariance has a negative variance");
      }
    }
  }
  if (b.map_revision() < 0) return InvalidArgumentError("map_revision is negative");
  const int64_t items = int64_t{b.associated_size()} + b.candidates_size() + b.negative_size();
  if (items == 0) return InvalidArgumentError("batch holds no observations");
  if (items > limits.max_items) {
    return ResourceExhaustedError("batch holds " + std::to_string(items) +
                                  " records, more than " + std::to_string(limits.max_items));
  }
  for (int i = 0; i < b.associated_size(); ++i) {
    const proto::v1::AssociatedObservation& a = b.associated(i);
    if (a.landmark_id() <= 0) {
      return InvalidArgumentError(Field("associated", i, "landmark_id") + " is missing");
    }
    RL_RETURN_IF_ERROR(CheckGeometry(a.estimated_geometry_wgs84(),
                                     Field("associated", i, "estimated_geometry_wgs84"), limits));
    RL_RETURN_IF_ERROR(CheckCovariance(a.covariance(), Field("associated", i, "covariance"),
                                       limits));
    if (a.num_detections() < 1) {
      return InvalidArgumentError(Field("associated", i, "num_detections") + " must be >= 1");
    }
    RL_RETURN_IF_ERROR(CheckTime(a.first_seen_unix_s(), Field("associated", i, "first_seen_unix_s"), true));
    RL_RETURN_IF_ERROR(CheckTime(a.last_seen_unix_s(), Field("associated", i, "last_seen_unix_s"), true));
    if (a.last_seen_unix_s() < a.first_seen_unix_s()) {
      return InvalidArgumentError(Field("associated", i, "last_seen_unix_s") +
                                  " is before first_seen_unix_s");
    }
  }
  std::set<std::string> candidate_ids;
  for (int i = 0; i < b.candidates_size(); ++i) {
    const proto::v1::LandmarkCandidate& c = b.candidates(i);
    RL_RETURN_IF_ERROR(CheckId(c.candidate_id(), Field("candidates", i, "candidate_id"), limits, true));
    if (!candidate_ids.insert(c.candidate_id()).second) {
      return InvalidArgumentError(Field("candidates", i, "candidate_id") + " '" +
                                  c.candidate_id() + "' repeats an earlier candidate");
    }
    RL_RETURN_IF_ERROR(CheckCandidateClass(c, Field("candidates", i, "")));
    RL_RETURN_IF_ERROR(CheckGeometry(c.geometry_wgs84(), Field("candidates", i, "geometry_wgs84"),
                                     limits));
    RL_RETURN_IF_ERROR(CheckCovariance(c.covariance(), Field("candidates", i, "covariance"), limits));
    if (c.num_detections() < 1) {
      return InvalidArgumentError(Field("candidates", i, "num_detections") + " must be >= 1");
    }
    RL_RETURN_IF_ERROR(CheckTime(c.first_seen_unix_s(), Field("candidates", i, "first_seen_unix_s"), true));
  }
  for (int i = 0; i < b.negative_size(); ++i) {
    const proto::v1::NegativeEvidence& n = b.negative(i);
    if (n.landmark_id() <= 0) {
      return InvalidArgumentError(Field("negative", i, "landmark_id") + " is missing");
    }
    if (n.num_passes() < 1) {
      return InvalidArgumentError(Field("negative", i, "num_passes") + " must be >= 1");
    }
    if (!std::isfinite(n.expected_detections()) || n.expected_detections() < 0.0 ||
        n.expected_detections() > 1e6) {
      return InvalidArgumentError(Field("negative", i, "expected_detections") +
                                  " must be finite, 0..1e6");
    }
    RL_RETURN_IF_ERROR(CheckTime(n.last_checked_unix_s(), Field("negative", i, "last_checked_unix_s"), true));
  }
  return Status::Ok();
}

ObservationStore::ObservationStore(std::string path, std::unique_ptr<sqlite::Connection> conn)
    : path_(std::move(path)), conn_(std::move(conn)) {}

ObservationStore::~ObservationStore() = default;

StatusOr<std::unique_ptr<ObservationStore>> ObservationStore::Open(const std::string& location,
                                                                   bool create_if_missing) {
  const std::string path = SqlitePathOf(location);
  RL_ASSIGN_OR_RETURN(std::unique_ptr<Connection> c,
                      Connection::Open(path, /*read_only=*/false, create_if_missing));
  RL_RETURN_IF_ERROR(c->Exec("PRAGMA journal_mode = WAL"));
  // FULL: a commit is fsynced before it returns, so an acknowledged batch survives power loss.
  RL_RETURN_IF_ERROR(c->Exec("PRAGMA synchronous = FULL"));
  RL_RETURN_IF_ERROR(sqlite::Migrate(c.get()).WithContext("migrating '" + path + "'"));
  c->ResetAll();
  return std::unique_ptr<ObservationStore>(new ObservationStore(path, std::move(c)));
}

StatusOr<IngestResult> ObservationStore::Ingest(const proto::v1::ObservationBatch& batch,
                                                const std::string& submitted_by,
                                                double received_unix_s,
                                                const ObservationLimits& limits) {
  RL_RETURN_IF_ERROR(ValidateObservationBatch(batch, limits));
  std::lock_guard<std::mutex> lock(mu_);
  Connection* c = conn_.get();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kWrite));
  IngestResult result;
  {
    RL_ASSIGN_OR_RETURN(Statement * s,
                        c->Prepare("SELECT rowid FROM observation_batches WHERE batch_id = ?1"));
    s->Bind(1, std::string_view(batch.batch_id()));
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (row) {
      result.duplicate = true;
      result.batch_seq = s->Int(0);
      c->ResetAll();
      return result;  // The transaction rolls back: nothing was written.
    }
  }
  // Every referenced landmark must exist (in any state: a vehicle may hold an old tile).
  RL_ASSIGN_OR_RETURN(Statement * known, c->Prepare("SELECT 1 FROM landmarks WHERE id = ?1"));
  std::unordered_set<int64_t> checked;
  auto check_known = [&](int64_t id, const std::string& field) -> Status {
    if (!checked.insert(id).second) return Status::Ok();
    known->Reset().Bind(1, id);
    RL_ASSIGN_OR_RETURN(const bool row, known->Step());
    if (!row) {
      return InvalidArgumentError(field + " = " + std::to_string(id) +
                                  " is not a landmark of this map");
    }
    return Status::Ok();
  };
  for (int i = 0; i < batch.associated_size(); ++i) {
    RL_RETURN_IF_ERROR(check_known(batch.associated(i).landmark_id(),
                                   Field("associated", i, "landmark_id")));
  }
  for (int i = 0; i < batch.negative_size(); ++i) {
    RL_RETURN_IF_ERROR(check_known(batch.negative(i).landmark_id(),
                                   Field("negative", i, "landmark_id")));
  }
  {
    std::string payload;
    batch.SerializeToString(&payload);
    RL_ASSIGN_OR_RETURN(
        Statement * s,
        c->Prepare("INSERT INTO observation_batches (batch_id, vehicle_id, drive_id, "
                   "start_unix_s, end_unix_s, received_unix_s, map_revision, payload) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"));
    s->Bind(1, std::string_view(batch.batch_id()))
        .Bind(2, std::string_view(batch.vehicle_id()))
        .Bind(3, std::string_view(batch.drive_id()))
        .Bind(4, batch.start_unix_s())
        .Bind(5, batch.end_unix_s())
        .Bind(6, received_unix_s)
        .Bind(7, int64_t{batch.map_revision()})
        .BindBlob(8, payload.data(), payload.size());
    RL_RETURN_IF_ERROR(s->Run());
    result.batch_seq = sqlite3_last_insert_rowid(c->raw());
    RL_ASSIGN_OR_RETURN(Statement * o,
                        c->Prepare("INSERT INTO fleet_batch_origin (batch_id, submitted_by) "
                                   "VALUES (?1, ?2)"));
    o->Bind(1, std::string_view(batch.batch_id())).Bind(2, std::string_view(submitted_by));
    RL_RETURN_IF_ERROR(o->Run());
  }
  // The per-record rows are derived from the payload by the merge (ExpandObservationBatches):
  // the upload path writes one row, so it stays fast; the payload is the durable record.
  RL_ASSIGN_OR_RETURN(
      Statement * count,
      c->Prepare("INSERT INTO fleet_merge_state (key, value) VALUES (?1, ?2) "
                 "ON CONFLICT(key) DO UPDATE SET value = value + excluded.value"));
  const std::pair<const char*, int64_t> counters[] = {
      {"ingested_observations", batch.associated_size()},
      {"ingested_candidates", batch.candidates_size()},
      {"ingested_negative", batch.negative_size()}};
  for (const auto& [key, n] : counters) {
    count->Reset().Bind(1, std::string_view(key)).Bind(2, n);
    RL_RETURN_IF_ERROR(count->Run());
  }
  RL_RETURN_IF_ERROR(tx->Commit());
  result.observations =
      int64_t{batch.associated_size()} + batch.candidates_size() + batch.negative_size();
  return result;
}

StatusOr<FleetStats> ObservationStore::Stats() {
  std::lock_guard<std::mutex> lock(mu_);
  Connection* c = conn_.get();
  RL_ASSIGN_OR_RETURN(auto tx, Transaction::Begin(c, Transaction::Kind::kRead));
  FleetStats stats;
  auto scalar = [&](const char* sql, int64_t* out) -> Status {
    RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare(sql));
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    *out = row && !s->IsNull(0) ? s->Int(0) : 0;
    return Status::Ok();
  };
  RL_RETURN_IF_ERROR(scalar("SELECT count(*) FROM observation_batches", &stats.batches));
  RL_RETURN_IF_ERROR(scalar("SELECT coalesce(max(rowid), 0) FROM observation_batches",
                            &stats.last_batch_seq));
  RL_RETURN_IF_ERROR(scalar("SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = "
                            "'ingested_observations'), 0)", &stats.observations));
  RL_RETURN_IF_ERROR(scalar("SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = "
                            "'ingested_candidates'), 0)", &stats.candidates));
  RL_RETURN_IF_ERROR(scalar("SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = "
                            "'ingested_negative'), 0)", &stats.negative));
  RL_RETURN_IF_ERROR(
      scalar("SELECT count(DISTINCT vehicle_id) FROM observation_batches", &stats.vehicles));
  RL_RETURN_IF_ERROR(
      scalar("SELECT count(DISTINCT drive_id) FROM observation_batches", &stats.drives));
  RL_RETURN_IF_ERROR(scalar(
      "SELECT coalesce((SELECT value FROM fleet_merge_state WHERE key = 'last_batch_seq'), 0)",
      &stats.merged_batch_seq));
  RL_ASSIGN_OR_RETURN(Statement * s,
                      c->Prepare("SELECT status, count(*) FROM change_proposals GROUP BY status"));
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    const int64_t status = s->Int(0);
    if (status >= 0 && status < 6) stats.changes_by_status[status] = s->Int(1);
  }
  c->ResetAll();
  return stats;
}

}  // namespace rl::mapdb
