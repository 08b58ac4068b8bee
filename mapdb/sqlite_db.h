#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>

#include "common/status.h"

namespace rl::mapdb::sqlite {

// A prepared statement, reset on every Bind-Step cycle. Owned by its Connection's cache.
class Statement {
 public:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Resets and clears bindings; call before binding a new set of parameters.
  Statement& Reset();
  // Resets and keeps the bindings: for a hot statement whose every parameter is bound again
  // before each step (clearing them costs ~4 % of a bulk import).
  Statement& ResetForRebind();
  Statement& Bind(int index, int64_t v);
  Statement& Bind(int index, double v);
  Statement& Bind(int index, std::string_view text);
  Statement& BindBlob(int index, const void* data, size_t size);
  // Without a copy: the bytes must stay valid and unchanged until the statement is stepped to
  // completion and reset (or bound again).
  Statement& BindTextNoCopy(int index, std::string_view text);
  Statement& BindBlobNoCopy(int index, const void* data, size_t size);
  Statement& BindNull(int index);

  // Steps once: true with a row, false when done. The error names the SQL.
  StatusOr<bool> Step();
  // Steps to completion (for statements without rows).
  Status Run();
  // Steps to completion, calling on_row() (with this statement on the row) for every row.
  template <typename OnRow>
  Status ForEachRow(OnRow on_row) {
    while (true) {
      RL_ASSIGN_OR_RETURN(const bool row, Step());
      if (!row) return Status::Ok();
      on_row();
    }
  }

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string_view Text(int col) const;
  std::string_view Blob(int col) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  bool bind_error_ = false;
  std::string bind_message_;
};

// One SQLite connection with a cache of prepared statements keyed by their SQL text.
// Not thread-safe: one thread uses a connection at a time (the store pools them).
class Connection {
 public:
  // Opens `path`; read_only uses SQLITE_OPEN_READONLY (and PRAGMA query_only) so the connection
  // cannot write even by mistake.
  static StatusOr<std::unique_ptr<Connection>> Open(const std::string& path, bool read_only,
                                                    bool create);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Runs SQL without parameters or results (may hold several statements).
  Status Exec(const std::string& sql);
  // A cached prepared statement, reset and ready to bind. Stays valid while the connection lives.
  StatusOr<Statement*> Prepare(const std::string& sql);
  // Resets every cached statement. A statement left on a row keeps its read snapshot (and, in
  // WAL mode, blocks checkpoints past it), so every transaction and read lease ends with this.
  void ResetAll();

  sqlite3* raw() const { return db_; }
  const std::string& path() const { return path_; }
  bool read_only() const { return read_only_; }
  Status Error(const std::string& what) const;  // Status from the last SQLite error.

 private:
  Connection(sqlite3* db, std::string path, bool read_only)
      : db_(db), path_(std::move(path)), read_only_(read_only) {}
  sqlite3* db_;
  std::string path_;
  bool read_only_;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
};

// A transaction that rolls back unless committed. BEGIN IMMEDIATE for writers (takes the write
// lock up front, so two writers never deadlock on an upgrade), BEGIN (deferred) for readers: a
// read transaction gives one consistent snapshot across several queries and writes nothing.
class Transaction {
 public:
  enum class Kind { kRead, kWrite };
  static StatusOr<std::unique_ptr<Transaction>> Begin(Connection* c, Kind kind);
  ~Transaction();
  Status Commit();

 private:
  explicit Transaction(Connection* c) : c_(c) {}
  Connection* c_;
  bool done_ = false;
};

}  // namespace rl::mapdb::sqlite
