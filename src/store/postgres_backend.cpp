// The PostgreSQL back end, through libpqxx: one connection per Database, every statement run on
// one long-lived pqxx::nontransaction (transactions are BEGIN/COMMIT/ROLLBACK sent as SQL, as on
// SQLite), `?` numbered as $1..$n and prepared once per connection. Text parameters and results,
// bytea (BLOB) parameters binary. Writers run side by side, as the tasks of `rovernav batch` do,
// and their write transactions take turns, as SQLite's BEGIN IMMEDIATE makes them: a read-write
// open holds the store's writer lock shared (exclusive while it migrates the schema or is alone),
// and every transaction takes a transaction-scoped advisory lock at BEGIN. The server drops both
// when the connection ends however the process ended (kill -9 included).
#include <pqxx/pqxx>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <unistd.h>

#include "core/error.h"
#include "store/backend.h"
#include "store/migrations.h"
#include "store/writer_lock.h"

namespace rovernav::store::backend {

std::string NumberPlaceholders(const std::string& sql, int* count) {
  std::string out;
  out.reserve(sql.size() + 16);
  int n = 0;  // the highest parameter number so far
  for (std::size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (c == '\'' || c == '"') {  // a literal or quoted name, doubled quotes inside
      const std::size_t end = sql.find(c, i + 1);
      const std::size_t stop = end == std::string::npos ? sql.size() : end + 1;
      out.append(sql, i, stop - i);
      i = stop - 1;
    } else if (c == '-' && i + 1 < sql.size() && sql[i + 1] == '-') {
      const std::size_t end = sql.find('\n', i);
      const std::size_t stop = end == std::string::npos ? sql.size() : end;
      out.append(sql, i, stop - i);
      i = stop - 1;
    } else if (c == '?') {
      // SQLite's ?NNN names its parameter; a bare ? is one more than the highest so far.
      std::size_t end = i + 1;
      while (end < sql.size() && std::isdigit(static_cast<unsigned char>(sql[end]))) ++end;
      const int number = end > i + 1 ? std::stoi(sql.substr(i + 1, end - i - 1)) : n + 1;
      n = std::max(n, number);
      out += '$';  // appended apart: GCC 12 -O3 warns (-Wrestrict) on "$" + std::string&&
      out += std::to_string(number);
      i = end - 1;
    } else {
      out += c;
    }
  }
  if (count) *count = n;
  return out;
}

namespace {

// The key of the store's writer lock ("rove" in ASCII): pg_locks shows it as classid 0, objid this.
constexpr std::int64_t kWriterLockKey = 1919907429;
// The key every write transaction holds until it ends ("rovt").
constexpr std::int64_t kTransactionLockKey = 1919907444;

// The server's message, one line, without libpq's "ERROR:  " and the LINE/caret lines.
std::string FirstLine(const std::string& message) {
  std::string line = message.substr(0, message.find('\n'));
  for (const char* prefix : {"ERROR:  ", "FATAL:  "}) {
    if (line.rfind(prefix, 0) == 0) line.erase(0, std::string(prefix).size());
  }
  while (!line.empty() && (line.back() == ' ' || line.back() == '\r' || line.back() == '\t')) line.pop_back();
  return line;
}

// What a failure means for a user, in the words the SQLite back end uses for the same thing.
std::string Describe(const std::string& sqlstate, const std::string& message) {
  const std::string m = FirstLine(message);
  if (sqlstate.rfind("23", 0) == 0) return "a write broke a constraint of the store (" + m + ")";
  if (sqlstate == "25006") return "store is read-only (" + m + ")";
  if (sqlstate == "42501") return "no permission on the store (" + m + ")";
  if (sqlstate == "53100") return "no room to write the store (" + m + ")";
  if (sqlstate == "40001" || sqlstate == "40P01" || sqlstate == "55P03") {
    return "store is locked by another process (" + m + ")";
  }
  if (sqlstate.rfind("08", 0) == 0 || sqlstate.rfind("57P", 0) == 0) return "lost the connection to the store (" + m + ")";
  return m;
}

// Inside a catch: the current exception as a one-line StoreError naming the store.
[[noreturn]] void Rethrow(const std::string& name) {
  try {
    throw;
  } catch (const StoreError&) {
    throw;
  } catch (const pqxx::broken_connection& e) {
    throw StoreError(name + ": lost the connection to the store (" + FirstLine(e.what()) + ")");
  } catch (const pqxx::sql_error& e) {
    throw StoreError(name + ": " + Describe(e.sqlstate(), e.what()));
  } catch (const std::exception& e) {
    throw StoreError(name + ": " + FirstLine(e.what()));
  }
}

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

class PgCursor;

class PgConnection final : public Connection {
 public:
  PgConnection(const std::string& url, OpenMode mode) : name_(StoreDisplayName(url)), writer_(mode == OpenMode::kReadWrite) {
    try {
      connection_ = std::make_unique<pqxx::connection>(url);
    } catch (const std::exception& e) {
      throw StoreError(name_ + ": cannot connect to the store (" + FirstLine(e.what()) + ")");
    }
    try {
      work_ = std::make_unique<pqxx::nontransaction>(*connection_, "rovernav");
      // The server's notices ("... already exists, skipping") would reach stderr through libpqxx.
      work_->exec("SET client_min_messages = warning");
      std::string application = "rovernav pid " + std::to_string(getpid()) + ": " + OwnCommandLine();
      application.resize(std::min<std::size_t>(application.size(), 63));  // NAMEDATALEN - 1
      // Parameters rather than quote(): pqxx's quote() trips GCC 12's false -Wrestrict at -O3.
      work_->exec_params("SELECT set_config('application_name', $1, false)", application);
      if (mode == OpenMode::kReadOnly) work_->exec("SET SESSION CHARACTERISTICS AS TRANSACTION READ ONLY");
    } catch (...) {
      Rethrow(name_);
    }
    if (mode == OpenMode::kReadWrite) {
      // The blobs (PNG bytes, keypoints, descriptors) hardly compress: pglz, the default, spent half
      // the server's CPU of a vo run failing to; lz4 gives up fast. A server built without lz4
      // refuses the setting and keeps pglz.
      try {
        work_->exec("SET default_toast_compression = 'lz4'");
      } catch (const pqxx::sql_error&) {
      }
    }
    if (mode == OpenMode::kReadWrite) {
      TakeWriterLock(StoreWaitSeconds());
      if (exclusive_) SyncIdentities();  // after a killed writer
    }
  }
  ~PgConnection() override {
    work_.reset();
    connection_.reset();  // closing the session releases the writer lock
  }

  void Exec(const std::string& sql) override {
    try {
      const pqxx::result result = work_->exec(sql);
      affected_ = static_cast<int>(result.affected_rows());
    } catch (...) {
      Rethrow(name_);
    }
    NoteTransactionControl(sql);
  }
  std::unique_ptr<Cursor> Prepare(const std::string& sql) override;
  std::int64_t LastInsertRowId() override {
    try {
      return work_->exec("SELECT lastval()")[0][0].as<std::int64_t>();
    } catch (...) {
      Rethrow(name_);
    }
  }
  int Changes() override { return affected_; }
  bool InTransaction() override { return in_transaction_; }
  void Begin() override {
    Exec("BEGIN");
    if (writer_) Exec("SELECT pg_advisory_xact_lock(" + std::to_string(kTransactionLockKey) + ")");
  }
  // Past the migrations: other writers may start now.
  void ShareWriterLock() override {
    if (!writer_ || !exclusive_) return;
    try {
      work_->exec("SELECT pg_advisory_lock_shared(" + std::to_string(kWriterLockKey) + ")");
      work_->exec("SELECT pg_advisory_unlock(" + std::to_string(kWriterLockKey) + ")");
    } catch (...) {
      Rethrow(name_);
    }
    exclusive_ = false;
  }
  bool TableExists(const std::string& name) override {
    try {
      return work_->exec_params("SELECT to_regclass($1) IS NOT NULL", name)[0][0].as<bool>();
    } catch (...) {
      Rethrow(name_);
    }
  }

  pqxx::nontransaction& work() { return *work_; }
  pqxx::connection& connection() { return *connection_; }
  const std::string& name() const { return name_; }
  void SetAffected(int rows) { affected_ = rows; }
  std::string NextStatementName() {
    std::string name = "s";
    name += std::to_string(++statements_);
    return name;
  }

 private:
  // BEGIN, COMMIT, ROLLBACK and END keep InTransaction() as the server has it.
  void NoteTransactionControl(const std::string& sql) {
    std::size_t i = sql.find_first_not_of(" \t\n");
    if (i == std::string::npos) return;
    std::string word;
    while (i < sql.size() && std::isalpha(static_cast<unsigned char>(sql[i]))) {
      word += static_cast<char>(std::toupper(static_cast<unsigned char>(sql[i++])));
    }
    if (word == "BEGIN" || word == "START") in_transaction_ = true;
    if (word == "COMMIT" || word == "ROLLBACK" || word == "END" || word == "ABORT") in_transaction_ = false;
    if ((word == "ROLLBACK" || word == "ABORT") && writer_) SyncIdentitiesIfAlone();
  }

  // Keys are renumbered only by a writer alone on the store: another writer's transaction may
  // hold keys it has not yet committed.
  void SyncIdentitiesIfAlone() {
    if (exclusive_) return SyncIdentities();
    try {
      const std::string key = std::to_string(kWriterLockKey);
      if (!work_->exec("SELECT pg_try_advisory_lock(" + key + ")")[0][0].as<bool>()) return;
      SyncIdentities();
      work_->exec("SELECT pg_advisory_unlock(" + key + ")");
    } catch (...) {
      Rethrow(name_);
    }
  }

  // A sequence keeps the values a rolled-back transaction (or a killed writer's) took, where
  // SQLite's next rowid is the largest stored one + 1: a re-run after a kill would store its rows
  // under other keys than an uninterrupted run. A writer alone on the store (the writer lock
  // exclusive) sets every identity column's sequence to its largest key + 1 when it starts and
  // after a rollback, so keys are allocated as on SQLite; writers side by side leave the gaps.
  void SyncIdentities() {
    if (!TableExists("schema_migrations")) return;  // not (yet) a rovernav store: none of its business
    try {
      const pqxx::result columns = work_->exec(
          "SELECT table_name, column_name FROM information_schema.columns "
          "WHERE table_schema = current_schema() AND is_identity = 'YES'");
      for (const pqxx::row& row : columns) {
        const std::string table = work_->quote_name(row[0].c_str());
        const std::string column = work_->quote_name(row[1].c_str());
        std::string sql = "SELECT setval(pg_get_serial_sequence($1, $2), COALESCE((SELECT max(";
        sql += column;
        sql += ") FROM ";
        sql += table;
        sql += "), 0) + 1, false)";
        work_->exec_params(sql, table, std::string(row[1].c_str()));
      }
    } catch (...) {
      Rethrow(name_);
    }
  }

  // Exclusive when no other writer is on the store, else shared; a store whose schema is behind
  // this rovernav's waits for the exclusive lock, as its migrations need.
  bool TryWriterLock() {
    const std::string key = std::to_string(kWriterLockKey);
    if (work_->exec("SELECT pg_try_advisory_lock(" + key + ")")[0][0].as<bool>()) return exclusive_ = true;
    if (!SchemaIsCurrent()) return false;
    return work_->exec("SELECT pg_try_advisory_lock_shared(" + key + ")")[0][0].as<bool>();
  }
  bool SchemaIsCurrent() {
    if (!TableExists("schema_migrations")) return false;
    const std::vector<Migration>& migrations = BuiltinMigrations(Dialect::kPostgres);
    const pqxx::result r = work_->exec("SELECT COALESCE(max(version), 0) FROM schema_migrations");
    return !migrations.empty() && r[0][0].as<int>() == migrations.back().version;
  }

  void TakeWriterLock(double wait_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
    try {
      while (!TryWriterLock()) {
        if (std::chrono::steady_clock::now() >= deadline) {
          const std::optional<std::string> holder = Holder();
          char seconds[32];
          std::snprintf(seconds, sizeof seconds, "%g", wait_s);
          throw StoreError(name_ + ": store is being written by " + holder.value_or("another rovernav process") +
                           "; gave up after waiting " + seconds + " s (ROVERNAV_STORE_WAIT_S)");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    } catch (...) {
      Rethrow(name_);
    }
  }

 public:
  std::optional<std::string> Holder() {
    const pqxx::result r = work_->exec(
        "SELECT a.pid, to_char(a.backend_start AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"'), "
        "a.application_name FROM pg_locks l JOIN pg_stat_activity a ON a.pid = l.pid "
        "WHERE l.locktype = 'advisory' AND l.granted AND l.classid = 0 AND l.objid = " +
        std::to_string(kWriterLockKey) + " AND l.objsubid = 1 AND l.pid <> pg_backend_pid() "
        "AND l.database = (SELECT oid FROM pg_database WHERE datname = current_database())");
    if (r.empty()) return std::nullopt;
    return "server process " + std::string(r[0][0].c_str()) + ", since " + r[0][1].c_str() + ": " + r[0][2].c_str();
  }

 private:
  std::string name_;
  std::unique_ptr<pqxx::connection> connection_;
  std::unique_ptr<pqxx::nontransaction> work_;
  bool writer_;
  bool exclusive_ = false;  // the writer lock held exclusive: migrations, key renumbering
  int affected_ = 0;
  bool in_transaction_ = false;
  int statements_ = 0;
};

class PgCursor final : public Cursor {
 public:
  PgCursor(PgConnection& connection, const std::string& sql) : connection_(connection) {
    sql_ = sql;
    int count = 0;
    const std::string numbered = NumberPlaceholders(sql, &count);
    params_.resize(static_cast<std::size_t>(count));
    name_ = connection.NextStatementName();
    try {
      connection_.connection().prepare(name_, numbered);
    } catch (...) {
      Rethrow(connection_.name());
    }
  }

  void BindInt(int index, std::int64_t value) override { Set(index, Param::kText, std::to_string(value)); }
  void BindDouble(int index, double value) override {
    if (std::isnan(value)) {
      BindNull(index);  // as SQLite stores a NaN
    } else {
      Set(index, Param::kText, FormatDouble(value));
    }
  }
  void BindText(int index, const std::string& value) override { Set(index, Param::kText, value); }
  void BindBlob(int index, std::span<const std::uint8_t> blob) override {
    Set(index, Param::kBinary, std::string(reinterpret_cast<const char*>(blob.data()), blob.size()));
  }
  void BindNull(int index) override { Set(index, Param::kNull, {}); }

  bool Step() override {
    if (!executed_) Execute();
    ++row_;
    return row_ < static_cast<long>(result_.size());
  }
  void Reset() override {
    executed_ = false;
    row_ = -1;
    result_ = pqxx::result();
    for (Param& p : params_) p = Param{};
  }
  int ColumnCount() override {
    if (!executed_) Execute();
    return static_cast<int>(result_.columns());
  }
  std::string ColumnName(int column) override {
    if (!executed_) Execute();
    return result_.column_name(static_cast<pqxx::row::size_type>(column));
  }
  bool IsNull(int column) const override { return Field(column).is_null(); }
  std::int64_t Int(int column) const override {
    const pqxx::field f = Field(column);
    if (f.is_null()) return 0;
    const char* text = f.c_str();
    if (text[0] == 't' && text[1] == '\0') return 1;  // boolean
    if (text[0] == 'f' && text[1] == '\0') return 0;
    char* end = nullptr;
    const long long value = std::strtoll(text, &end, 10);
    if (*end == '\0') return value;
    return static_cast<std::int64_t>(std::strtod(text, nullptr));  // a numeric or real, as SQLite casts
  }
  double Double(int column) const override {
    const pqxx::field f = Field(column);
    if (f.is_null()) return 0.0;
    const char* text = f.c_str();
    if (text[0] == 't' && text[1] == '\0') return 1.0;
    if (text[0] == 'f' && text[1] == '\0') return 0.0;
    return std::strtod(text, nullptr);  // also "Infinity", "-Infinity", "NaN"
  }
  std::string Text(int column) const override {
    const pqxx::field f = Field(column);
    if (f.is_null()) return {};
    return {f.c_str(), f.size()};
  }
  std::vector<std::uint8_t> Blob(int column) const override {
    const pqxx::field f = Field(column);
    if (f.is_null()) return {};
    const pqxx::binarystring bytes(f);
    return {bytes.data(), bytes.data() + bytes.size()};
  }
  std::string TypeName(int column) const override {
    if (Field(column).is_null()) return "NULL";
    switch (result_.column_type(column)) {
      case 16:  // bool
      case 20:  // int8
      case 21:  // int2
      case 23:  // int4
      case 26:  // oid
        return "INTEGER";
      case 700:   // float4
      case 701:   // float8
      case 1700:  // numeric
        return "REAL";
      case 17:  // bytea
        return "BLOB";
      default:
        return "TEXT";
    }
  }

 private:
  struct Param {
    enum Kind { kNull, kText, kBinary } kind = kNull;
    std::string value;
  };

  void Set(int index, Param::Kind kind, std::string value) {
    if (index < 1 || index > static_cast<int>(params_.size())) {
      throw StoreError(connection_.name() + ": parameter " + std::to_string(index) + " out of range (the statement has " +
                       std::to_string(params_.size()) + "): " + sql_);
    }
    params_[static_cast<std::size_t>(index - 1)] = Param{kind, std::move(value)};
  }

  pqxx::field Field(int column) const {
    if (row_ < 0 || row_ >= static_cast<long>(result_.size())) {
      throw StoreError(connection_.name() + ": no row to read (" + sql_ + ")");
    }
    return result_[static_cast<pqxx::result::size_type>(row_)][static_cast<pqxx::row::size_type>(column)];
  }

  void Execute() {
    try {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
      // The one libpqxx 6 interface that takes a run-time list of parameters of mixed kinds.
      pqxx::prepare::invocation invocation = connection_.work().prepared(name_);
      std::vector<pqxx::binarystring> binaries;
      binaries.reserve(params_.size());
      for (const Param& p : params_) {
        switch (p.kind) {
          case Param::kNull: invocation(); break;
          case Param::kText: invocation(p.value); break;
          case Param::kBinary:
            binaries.emplace_back(p.value.data(), p.value.size());
            invocation(binaries.back());
            break;
        }
      }
      result_ = invocation.exec();
#pragma GCC diagnostic pop
    } catch (...) {
      Rethrow(connection_.name());
    }
    executed_ = true;
    row_ = -1;
    connection_.SetAffected(static_cast<int>(result_.affected_rows()));
  }

  PgConnection& connection_;
  std::string name_;
  std::vector<Param> params_;
  pqxx::result result_;
  bool executed_ = false;
  long row_ = -1;
};

std::unique_ptr<Cursor> PgConnection::Prepare(const std::string& sql) {
  return std::make_unique<PgCursor>(*this, sql);
}

}  // namespace

std::unique_ptr<Connection> OpenPostgres(const std::string& url, OpenMode mode) {
  return std::make_unique<PgConnection>(url, mode);
}

std::optional<std::string> PostgresCurrentWriter(const std::string& url) {
  PgConnection connection(url, OpenMode::kReadOnly);
  try {
    return connection.Holder();
  } catch (...) {
    Rethrow(connection.name());
  }
}

}  // namespace rovernav::store::backend
