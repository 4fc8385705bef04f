#include "store/migrations.h"

#include "core/error.h"
#include "core/version.h"

namespace rovernav::store {

const std::vector<Migration>& BuiltinMigrations(Dialect dialect) {
  return dialect == Dialect::kPostgres ? BuiltinPostgresMigrations() : BuiltinMigrations();
}

int SchemaVersion(Database& db) {
  if (db.dialect() == Dialect::kPostgres) {
    if (!db.TableExists("schema_migrations")) return 0;
    auto statement = db.Cached("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
    statement->Step();
    return static_cast<int>(statement->Int(0));
  }
  auto statement = db.Cached("PRAGMA user_version");
  statement->Step();
  return static_cast<int>(statement->Int(0));
}

namespace {

int LatestVersion(const std::vector<Migration>& migrations) {
  return migrations.empty() ? 0 : migrations.back().version;
}

void RefuseNewer(Database& db, int store_version, int known_version) {
  if (store_version > known_version) {
    throw StoreError(db.path() + ": store has schema version " + std::to_string(store_version) +
                     ", written by a newer rovernav; this rovernav " + kVersion + " knows schema version " +
                     std::to_string(known_version) + " at most");
  }
}

// A PostgreSQL database with tables of its own (PostGIS's spatial_ref_sys aside) is someone
// else's: rovernav does not add its schema beside them.
void RefuseForeignDatabase(Database& db) {
  auto tables = db.Cached(
      "SELECT table_name FROM information_schema.tables WHERE table_schema = current_schema() "
      "AND table_name NOT IN ('spatial_ref_sys', 'geography_columns', 'geometry_columns') ORDER BY table_name LIMIT 1");
  if (tables->Step()) {
    throw StoreError(db.path() + ": not a rovernav store (the database holds table " + tables->Text(0) +
                     " but no schema_migrations)");
  }
}

}  // namespace

void Migrate(Database& db) { Migrate(db, BuiltinMigrations(db.dialect())); }

void Migrate(Database& db, const std::vector<Migration>& migrations) {
  const bool postgres = db.dialect() == Dialect::kPostgres;
  const int known_version = LatestVersion(migrations);
  const int store_version = SchemaVersion(db);
  RefuseNewer(db, store_version, known_version);
  if (postgres && store_version == 0) RefuseForeignDatabase(db);
  for (const Migration& migration : migrations) {
    if (migration.version <= SchemaVersion(db)) continue;
    Transaction transaction(db);
    db.Exec(postgres ? "CREATE TABLE IF NOT EXISTS schema_migrations (version BIGINT PRIMARY KEY, name TEXT NOT NULL, "
                       "applied_at TEXT NOT NULL DEFAULT (to_char(now() AT TIME ZONE 'UTC', "
                       "'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"')))"
                     : "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, "
                       "applied_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')))");
    try {
      db.Exec(migration.sql);
    } catch (const StoreError& e) {
      throw StoreError("migration " + std::to_string(migration.version) + "_" + migration.name + ": " + e.what());
    }
    {
      auto insert = db.Cached("INSERT INTO schema_migrations (version, name) VALUES (?, ?)");
      insert->Bind(1, migration.version).Bind(2, migration.name).Run();
    }
    if (!postgres) db.Exec("PRAGMA user_version = " + std::to_string(migration.version));
    transaction.Commit();
  }
}

void CheckSchemaCurrent(Database& db) { CheckSchemaCurrent(db, BuiltinMigrations(db.dialect())); }

void CheckSchemaCurrent(Database& db, const std::vector<Migration>& migrations) {
  const int store_version = SchemaVersion(db);
  const int known_version = LatestVersion(migrations);
  RefuseNewer(db, store_version, known_version);
  if (store_version == 0) throw StoreError(db.path() + ": not a rovernav store (schema version 0)");
  if (store_version < known_version) {
    throw StoreError(db.path() + ": store has schema version " + std::to_string(store_version) +
                     "; open it read-write once (any rovernav command that writes) to upgrade it to " +
                     std::to_string(known_version));
  }
}

}  // namespace rovernav::store
