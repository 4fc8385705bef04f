// The SQLite back end: a file opened in WAL mode with foreign keys on, held by the writer lock
// (writer_lock.h) while open read-write.
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "store/backend.h"
#include "store/sqlite_failure.h"
#include "store/writer_lock.h"

namespace rovernav::store {

std::string DescribeSqliteFailure(sqlite3* db, int code) {
  const std::string message = db ? sqlite3_errmsg(db) : sqlite3_errstr(code);
  const int primary = code & 0xff;
  // The OS error of the last failed system call: meaningful only for a failure of the file itself.
  const bool file_failure = primary == SQLITE_IOERR || primary == SQLITE_FULL || primary == SQLITE_CANTOPEN;
  const int system_errno = db && file_failure ? sqlite3_system_errno(db) : 0;
  const std::string os = system_errno ? std::strerror(system_errno) : "";
  if (system_errno == ENOSPC || system_errno == EFBIG || primary == SQLITE_FULL) {
    return "no room to write the store (" + (os.empty() ? message : os) + ")";
  }
  switch (primary) {
    case SQLITE_NOTADB: return "not a rovernav store (file is not a database)";
    case SQLITE_CORRUPT: return "store is corrupt (" + message + "); restore it from a copy";
    case SQLITE_READONLY: return "store is read-only (" + message + ")";
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return "store is locked by another process (" + message + ")";
    case SQLITE_CANTOPEN: return "cannot open the store (" + message + (os.empty() ? "" : ": " + os) + ")";
    case SQLITE_IOERR: return "cannot read or write the store (" + message + (os.empty() ? "" : ": " + os) + ")";
    case SQLITE_CONSTRAINT: return "a write broke a constraint of the store (" + message + ")";
    case SQLITE_NOMEM: return "out of memory";
    default: return message;
  }
}

namespace backend {
namespace {

[[noreturn]] void ThrowFailure(sqlite3* db, int code, const std::string& path) {
  throw StoreError(path + ": " + DescribeSqliteFailure(db, code));
}

class SqliteCursor final : public Cursor {
 public:
  SqliteCursor(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    sql_ = sql;
    Check(sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr));
  }
  ~SqliteCursor() override { sqlite3_finalize(stmt_); }

  void BindInt(int index, std::int64_t value) override { Check(sqlite3_bind_int64(stmt_, index, value)); }
  void BindDouble(int index, double value) override { Check(sqlite3_bind_double(stmt_, index, value)); }
  void BindText(int index, const std::string& value) override {
    Check(sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT));
  }
  void BindBlob(int index, std::span<const std::uint8_t> blob) override {
    // A zero-length blob must still be a BLOB, not NULL.
    static const std::uint8_t kEmpty = 0;
    const void* data = blob.empty() ? &kEmpty : blob.data();
    Check(sqlite3_bind_blob64(stmt_, index, data, blob.size(), SQLITE_TRANSIENT));
  }
  void BindNull(int index) override { Check(sqlite3_bind_null(stmt_, index)); }
  bool Step() override {
    const int code = sqlite3_step(stmt_);
    Check(code);
    return code == SQLITE_ROW;
  }
  void Reset() override {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  int ColumnCount() override { return sqlite3_column_count(stmt_); }
  std::string ColumnName(int column) override { return sqlite3_column_name(stmt_, column); }
  bool IsNull(int column) const override { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  std::int64_t Int(int column) const override { return sqlite3_column_int64(stmt_, column); }
  double Double(int column) const override { return sqlite3_column_double(stmt_, column); }
  std::string Text(int column) const override {
    const auto* text = sqlite3_column_text(stmt_, column);
    if (text == nullptr) return {};
    return {reinterpret_cast<const char*>(text), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))};
  }
  std::vector<std::uint8_t> Blob(int column) const override {
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, column));
    const int size = sqlite3_column_bytes(stmt_, column);
    if (data == nullptr || size <= 0) return {};
    return {data, data + size};
  }
  std::string TypeName(int column) const override {
    switch (sqlite3_column_type(stmt_, column)) {
      case SQLITE_INTEGER: return "INTEGER";
      case SQLITE_FLOAT: return "REAL";
      case SQLITE_TEXT: return "TEXT";
      case SQLITE_BLOB: return "BLOB";
      default: return "NULL";
    }
  }

 private:
  void Check(int code) const {
    if (code == SQLITE_OK || code == SQLITE_ROW || code == SQLITE_DONE) return;
    ThrowFailure(db_, code, path_);
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
};

// A file path (not ":memory:", not a "file:" URI): the stores that get a writer lock.
bool IsFilePath(const std::string& path) { return path != ":memory:" && path.rfind("file:", 0) != 0; }

class SqliteConnection final : public Connection {
 public:
  SqliteConnection(const std::string& path, OpenMode mode) : path_(path) {
    const double wait_s = StoreWaitSeconds();
    if (mode == OpenMode::kReadWrite && IsFilePath(path)) lock_ = std::make_unique<WriterLock>(path, wait_s);
    const int flags = mode == OpenMode::kReadOnly ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    const int code = sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_URI, nullptr);
    if (code != SQLITE_OK) {
      const std::string message = db_ ? DescribeSqliteFailure(db_, code) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw StoreError(path + ": " + message);
    }
    sqlite3_busy_timeout(db_, static_cast<int>(wait_s * 1000));
    sqlite3_extended_result_codes(db_, 1);
    // SQLite silently opens a file it cannot write read-only; a writer says so before it starts.
    if (mode == OpenMode::kReadWrite && sqlite3_db_readonly(db_, "main") == 1) {
      const int error = access(path.c_str(), W_OK) == 0 ? 0 : errno;
      sqlite3_close(db_);
      db_ = nullptr;
      throw StoreError(path + ": store is read-only (" + (error ? std::strerror(error) : "opened read-only") + ")");
    }
    try {
      Exec("PRAGMA foreign_keys = ON");
      if (mode == OpenMode::kReadWrite && IsFilePath(path)) {
        Exec("PRAGMA journal_mode = WAL");
        Exec("PRAGMA synchronous = NORMAL");
      }
    } catch (...) {
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
  }
  // Statements are finalized (their Database's cache cleared) before the connection closes.
  ~SqliteConnection() override { sqlite3_close(db_); }

  void Exec(const std::string& sql) override {
    const int code = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
    if (code != SQLITE_OK) ThrowFailure(db_, code, path_);
  }
  std::unique_ptr<Cursor> Prepare(const std::string& sql) override {
    return std::make_unique<SqliteCursor>(db_, sql, path_);
  }
  std::int64_t LastInsertRowId() override { return sqlite3_last_insert_rowid(db_); }
  int Changes() override { return sqlite3_changes(db_); }
  bool InTransaction() override { return sqlite3_get_autocommit(db_) == 0; }
  void Begin() override { Exec("BEGIN IMMEDIATE"); }
  bool TableExists(const std::string& name) override {
    sqlite3_stmt* stmt = nullptr;
    const char* sql = "SELECT 1 FROM sqlite_master WHERE type IN ('table', 'view') AND name = ?";
    int code = sqlite3_prepare_v2(db_, sql, -1, &stmt, nullptr);
    if (code != SQLITE_OK) ThrowFailure(db_, code, path_);
    sqlite3_bind_text(stmt, 1, name.c_str(), -1, SQLITE_TRANSIENT);
    code = sqlite3_step(stmt);
    sqlite3_finalize(stmt);
    if (code != SQLITE_ROW && code != SQLITE_DONE) ThrowFailure(db_, code, path_);
    return code == SQLITE_ROW;
  }
  sqlite3* handle() { return db_; }

 private:
  std::unique_ptr<WriterLock> lock_;  // declared first: released after the connection closes
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace

std::unique_ptr<Connection> OpenSqlite(const std::string& path, OpenMode mode) {
  return std::make_unique<SqliteConnection>(path, mode);
}

sqlite3* SqliteHandle(Connection& connection) {
  auto* sqlite = dynamic_cast<SqliteConnection*>(&connection);
  return sqlite ? sqlite->handle() : nullptr;
}

}  // namespace backend
}  // namespace rovernav::store
