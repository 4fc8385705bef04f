#pragma once
// The store's SQL layer, one API over two back ends: SQLite (a file, the default) and PostgreSQL
// (a `postgresql://` or `postgres://` URL, through libpqxx). Only src/store knows which one a
// Database talks to: sqlite3.h and the pqxx headers are included by src/store's sources alone
// (backend.h is private to the module). Statements are written with `?` placeholders, prepared once
// per connection and cached; every failure becomes a one-line StoreError "STORE: what is wrong (the
// back end's message)", where STORE is the path or the URL without its password.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace rovernav::store {

enum class OpenMode { kReadWrite, kReadOnly };
enum class Dialect { kSqlite, kPostgres };

namespace backend {
class Connection;
class Cursor;
}  // namespace backend

// A `postgresql://` or `postgres://` URL: the store is a PostgreSQL database.
bool IsPostgresUrl(const std::string& path);
// The store's name in messages: the path, or the URL without a password.
std::string StoreDisplayName(const std::string& path);
// Whether the store could be opened read-only: an existing file; a URL always (its server answers).
bool StoreExists(const std::string& path);

class Statement {
 public:
  explicit Statement(std::unique_ptr<backend::Cursor> cursor);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binding is 1-based as in SQLite.
  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, const std::string& value);
  Statement& Bind(int index, std::span<const std::uint8_t> blob);
  Statement& BindNull(int index);
  Statement& Bind(int index, std::optional<double> value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Statement& Bind(int index, const char* value) { return Bind(index, std::string(value)); }

  // true while a row is available.
  bool Step();
  // Runs a statement that returns no rows.
  void Run();
  void Reset();

  int ColumnCount() const;
  std::string ColumnName(int column) const;
  bool IsNull(int column) const;
  std::int64_t Int(int column) const;
  double Double(int column) const;
  std::optional<double> OptionalDouble(int column) const;
  std::string Text(int column) const;
  std::vector<std::uint8_t> Blob(int column) const;
  // The value's type in the current row: "INTEGER", "REAL", "TEXT", "BLOB", "NULL" (SQLite's
  // dynamic type; on PostgreSQL the column's type mapped to these).
  std::string TypeName(int column) const;

  const std::string& sql() const;

 private:
  std::unique_ptr<backend::Cursor> cursor_;
};

// Resets a cached statement when the scope ends, whatever happened.
class StatementScope {
 public:
  explicit StatementScope(Statement& statement) : statement_(statement) {}
  ~StatementScope() { statement_.Reset(); }
  Statement* operator->() { return &statement_; }
  Statement& operator*() { return statement_; }

 private:
  Statement& statement_;
};

class Database {
 public:
  // path ":memory:" opens an in-memory SQLite database; a postgresql:// URL a PostgreSQL one.
  // Read-write opens hold the store's writer lock until destruction, waiting StoreWaitSeconds()
  // for it: a flock beside a SQLite file (writer_lock.h); on PostgreSQL a session advisory lock,
  // exclusive until ShareWriterLock() and then shared, with write transactions taking turns.
  // A SQLite store that cannot be written (read-only file system or file) is refused at once.
  Database(const std::string& path, OpenMode mode);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // One or more statements without parameters or rows.
  void Exec(const std::string& sql);
  // The statement for this SQL, prepared on first use and reused afterwards.
  StatementScope Cached(const std::string& sql);
  // The key of the row the last INSERT into a table with an INTEGER PRIMARY KEY (SQLite) or an
  // identity column (PostgreSQL) made.
  std::int64_t LastInsertRowId() const;
  // Rows the last INSERT, UPDATE or DELETE changed.
  int Changes() const;
  bool InTransaction() const;
  // Whether a table (or view) of this name exists.
  bool TableExists(const std::string& name);
  // Read-write opens: the schema is current, other writers may open the store now. On PostgreSQL
  // writers then run side by side and their transactions take turns; SQLite keeps one writer.
  void ShareWriterLock();

  // The store's name for messages: the path, or the URL without its password.
  const std::string& path() const { return display_name_; }
  OpenMode mode() const { return mode_; }
  Dialect dialect() const { return dialect_; }
  backend::Connection& connection() { return *connection_; }

 private:
  friend class Transaction;
  void Begin();

  std::unique_ptr<backend::Connection> connection_;
  std::string display_name_;
  OpenMode mode_;
  Dialect dialect_;
  std::map<std::string, std::unique_ptr<Statement>> cache_;
};

// A write transaction (SQLite's BEGIN IMMEDIATE, PostgreSQL's BEGIN) on construction; rolls back
// on destruction unless Commit() was called.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace rovernav::store
