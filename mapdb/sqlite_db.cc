#include "mapdb/sqlite_db.h"

namespace rl::mapdb::sqlite {

Statement& Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_ = false;
  return *this;
}

Statement& Statement::ResetForRebind() {
  sqlite3_reset(stmt_);
  bind_error_ = false;
  return *this;
}

#define RL_SQLITE_BIND(call)                                     \
  do {                                                           \
    if ((call) != SQLITE_OK && !bind_error_) {                   \
      bind_error_ = true;                                        \
      bind_message_ = sqlite3_errmsg(db_);                       \
    }                                                            \
  } while (0)

Statement& Statement::Bind(int index, int64_t v) {
  RL_SQLITE_BIND(sqlite3_bind_int64(stmt_, index, v));
  return *this;
}
Statement& Statement::Bind(int index, double v) {
  RL_SQLITE_BIND(sqlite3_bind_double(stmt_, index, v));
  return *this;
}
Statement& Statement::Bind(int index, std::string_view text) {
  RL_SQLITE_BIND(sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                                   SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::BindBlob(int index, const void* data, size_t size) {
  RL_SQLITE_BIND(sqlite3_bind_blob(stmt_, index, data, static_cast<int>(size), SQLITE_TRANSIENT));
  return *this;
}
Statement& Statement::BindTextNoCopy(int index, std::string_view text) {
  RL_SQLITE_BIND(sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                                   SQLITE_STATIC));
  return *this;
}
Statement& Statement::BindBlobNoCopy(int index, const void* data, size_t size) {
  RL_SQLITE_BIND(sqlite3_bind_blob(stmt_, index, data, static_cast<int>(size), SQLITE_STATIC));
  return *this;
}
Statement& Statement::BindNull(int index) {
  RL_SQLITE_BIND(sqlite3_bind_null(stmt_, index));
  return *this;
}
#undef RL_SQLITE_BIND

StatusOr<bool> Statement::Step() {
  if (bind_error_) {
    return InternalError("SQLite bind failed: " + bind_message_ + " in: " + sqlite3_sql(stmt_));
  }
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string msg = std::string(sqlite3_errmsg(db_)) + " in: " + sqlite3_sql(stmt_);
  sqlite3_reset(stmt_);
  if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) return UnavailableError("SQLite busy: " + msg);
  if (rc == SQLITE_READONLY) return PermissionDeniedError("SQLite read-only: " + msg);
  if (rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB) return DataLossError("SQLite: " + msg);
  if (rc == SQLITE_CONSTRAINT) return AlreadyExistsError("SQLite constraint: " + msg);
  return InternalError("SQLite: " + msg);
}

Status Statement::Run() {
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, Step());
    if (!row) break;
  }
  sqlite3_reset(stmt_);
  return Status::Ok();
}

std::string_view Statement::Text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  const int n = sqlite3_column_bytes(stmt_, col);
  return p == nullptr ? std::string_view() : std::string_view(p, static_cast<size_t>(n));
}

std::string_view Statement::Blob(int col) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, col));
  const int n = sqlite3_column_bytes(stmt_, col);
  return p == nullptr ? std::string_view() : std::string_view(p, static_cast<size_t>(n));
}

StatusOr<std::unique_ptr<Connection>> Connection::Open(const std::string& path, bool read_only,
                                                       bool create) {
  // No allocation statistics: with them every SQLite allocation takes a process-wide mutex
  // (~3 % of a bulk import). Only possible before SQLite initialises; if something else in the
  // process initialised it first, the call fails and changes nothing.
  static const bool kMemStatusOff = [] {
    sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
    return true;
  }();
  (void)kMemStatusOff;
  sqlite3* db = nullptr;
  int flags = SQLITE_OPEN_NOMUTEX;  // The store serialises use of each connection itself.
  flags |= read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (!read_only && create) flags |= SQLITE_OPEN_CREATE;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    if (rc == SQLITE_CANTOPEN) return NotFoundError("cannot open map database '" + path + "': " + msg);
    return UnavailableError("cannot open map database '" + path + "': " + msg);
  }
  sqlite3_extended_result_codes(db, 0);
  sqlite3_busy_timeout(db, 5000);  // A writer holds the lock briefly; wait rather than fail.
  std::unique_ptr<Connection> c(new Connection(db, path, read_only));
  if (read_only) RL_RETURN_IF_ERROR(c->Exec("PRAGMA query_only = 1"));
  return c;
}

Connection::~Connection() {
  cache_.clear();  // Finalize statements before closing.
  sqlite3_close(db_);
}

Status Connection::Error(const std::string& what) const {
  return InternalError(what + " on '" + path_ + "': " + sqlite3_errmsg(db_));
}

Status Connection::Exec(const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err != nullptr ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    const std::string text = "SQLite on '" + path_ + "': " + msg + " in: " + sql.substr(0, 200);
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) return UnavailableError(text);
    if (rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB) return DataLossError(text);
    if (rc == SQLITE_READONLY) return PermissionDeniedError(text);
    return InternalError(text);
  }
  return Status::Ok();
}

StatusOr<Statement*> Connection::Prepare(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it != cache_.end()) {
    it->second->Reset();
    return it->second.get();
  }
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()),
                                    SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
  if (rc != SQLITE_OK) {
    const std::string text = "SQLite on '" + path_ + "': cannot prepare: " + sqlite3_errmsg(db_) +
                             " in: " + sql;
    if (rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB) return DataLossError(text);
    return InternalError(text);
  }
  auto owned = std::make_unique<Statement>(db_, stmt);
  Statement* raw = owned.get();
  cache_.emplace(sql, std::move(owned));
  return raw;
}

void Connection::ResetAll() {
  for (auto& [sql, stmt] : cache_) stmt->Reset();
}

StatusOr<std::unique_ptr<Transaction>> Transaction::Begin(Connection* c, Kind kind) {
  RL_RETURN_IF_ERROR(c->Exec(kind == Kind::kWrite ? "BEGIN IMMEDIATE" : "BEGIN"));
  return std::unique_ptr<Transaction>(new Transaction(c));
}

Transaction::~Transaction() {
  if (!done_) {
    c_->ResetAll();
    c_->Exec("ROLLBACK");
  }
}

Status Transaction::Commit() {
  done_ = true;
  c_->ResetAll();
  return c_->Exec("COMMIT");
}

}  // namespace rl::mapdb::sqlite
