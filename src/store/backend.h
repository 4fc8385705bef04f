#pragma once
// Private to src/store: the two back ends behind Database and Statement (database.h).
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "store/database.h"

struct sqlite3;

namespace rovernav::store::backend {

// One prepared statement and, after Step, its current row.
class Cursor {
 public:
  virtual ~Cursor() = default;
  virtual void BindInt(int index, std::int64_t value) = 0;
  virtual void BindDouble(int index, double value) = 0;
  virtual void BindText(int index, const std::string& value) = 0;
  virtual void BindBlob(int index, std::span<const std::uint8_t> blob) = 0;
  virtual void BindNull(int index) = 0;
  virtual bool Step() = 0;
  virtual void Reset() = 0;
  virtual int ColumnCount() = 0;
  virtual std::string ColumnName(int column) = 0;
  virtual bool IsNull(int column) const = 0;
  virtual std::int64_t Int(int column) const = 0;
  virtual double Double(int column) const = 0;
  virtual std::string Text(int column) const = 0;
  virtual std::vector<std::uint8_t> Blob(int column) const = 0;
  virtual std::string TypeName(int column) const = 0;
  const std::string& sql() const { return sql_; }

 protected:
  std::string sql_;
};

class Connection {
 public:
  virtual ~Connection() = default;
  virtual void Exec(const std::string& sql) = 0;
  virtual std::unique_ptr<Cursor> Prepare(const std::string& sql) = 0;
  virtual std::int64_t LastInsertRowId() = 0;
  virtual int Changes() = 0;
  virtual bool InTransaction() = 0;
  virtual void Begin() = 0;
  // After the migrations of a read-write open: let other writers in (PostgreSQL; SQLite's file
  // lock stays exclusive).
  virtual void ShareWriterLock() {}
  virtual bool TableExists(const std::string& name) = 0;
};

std::unique_ptr<Connection> OpenSqlite(const std::string& path, OpenMode mode);
std::unique_ptr<Connection> OpenPostgres(const std::string& url, OpenMode mode);

// The SQLite handle of a SQLite connection (nullptr for another back end): query.cpp's guard.
sqlite3* SqliteHandle(Connection& connection);

// `?` placeholders outside string literals, quoted names and comments as PostgreSQL's $1..$n;
// count receives n.
std::string NumberPlaceholders(const std::string& sql, int* count);

// PostgreSQL: who holds the store's writer lock ("server process 123, since ...: rovernav vo ..."),
// or nullopt when no one does.
std::optional<std::string> PostgresCurrentWriter(const std::string& url);

}  // namespace rovernav::store::backend
