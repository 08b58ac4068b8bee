#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "mapdb/sqlite_db.h"

namespace rl::mapdb::sqlite {

// One numbered migration: SQL that takes the schema from version `version - 1` to `version`.
struct Migration {
  int version;
  const char* summary;
  const char* sql;
};

// All migrations, in order. Append only: a released migration is never edited.
const std::vector<Migration>& Migrations();
int LatestSchemaVersion();

// The schema version of a database: 0 for an empty file (no schema_version table).
StatusOr<int> ReadSchemaVersion(Connection* c);

// Applies the missing migrations, each in its own transaction, recording it in schema_version.
// FailedPrecondition for a database newer than this program.
Status Migrate(Connection* c);

}  // namespace rl::mapdb::sqlite
