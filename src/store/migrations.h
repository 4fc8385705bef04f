#pragma once
// Numbered schema migrations, embedded at build time, applied in order inside one transaction each
// and recorded in schema_migrations (and, on SQLite, PRAGMA user_version). Two dialects:
// schema/NNNN_name.sql for SQLite and schema/postgresql/NNNN_name.sql for PostgreSQL, whose first
// migration (0020_baseline) is the SQLite schema at version 20 and whose every later migration
// comes in a pair with SQLite's of the same number.
#include <string>
#include <vector>

#include "store/database.h"

namespace rovernav::store {

struct Migration {
  int version;
  std::string name;  // file name without the number, e.g. "foundation"
  std::string sql;
};

// The migrations this build knows, sorted by version (from schema/ and schema/postgresql/).
const std::vector<Migration>& BuiltinMigrations();
const std::vector<Migration>& BuiltinPostgresMigrations();
const std::vector<Migration>& BuiltinMigrations(Dialect dialect);

// The store's version: PRAGMA user_version on SQLite, the highest version in schema_migrations on
// PostgreSQL (0 when there is none).
int SchemaVersion(Database& db);

// Applies every migration newer than the store's version (those of the store's dialect when none
// are given). Throws StoreError naming both versions when the store was written by a newer
// rovernav, and, on PostgreSQL, when the database holds tables but no schema_migrations.
void Migrate(Database& db);
void Migrate(Database& db, const std::vector<Migration>& migrations);

// Only checks (for read-only opens): throws when the store is newer than this build, or older.
void CheckSchemaCurrent(Database& db);
void CheckSchemaCurrent(Database& db, const std::vector<Migration>& migrations);

}  // namespace rovernav::store
