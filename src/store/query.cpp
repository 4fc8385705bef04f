#include "store/query.h"

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string_view>

#include "core/error.h"
#include "store/backend.h"
#include "store/sqlite_failure.h"

namespace rovernav::store {
namespace {

constexpr const char* kReadsOnly =
    "rovernav sql only reads the store: one SELECT, WITH, VALUES, EXPLAIN or read-only PRAGMA";

// Pragmas that only report, with or without an argument (the argument names what to report on).
constexpr std::array<std::string_view, 12> kQueryPragmas = {
    "table_info",  "table_xinfo",      "table_list",        "index_list",      "index_info", "index_xinfo",
    "foreign_key_list", "foreign_key_check", "integrity_check", "quick_check", "collation_list",
    "database_list"};
// Pragmas that report without an argument and would set something with one.
constexpr std::array<std::string_view, 14> kValuePragmas = {
    "user_version", "application_id", "schema_version", "page_size",     "page_count",    "freelist_count",
    "encoding",     "journal_mode",   "foreign_keys",   "data_version",  "compile_options", "function_list",
    "module_list",  "pragma_list"};

template <std::size_t N>
bool Contains(const std::array<std::string_view, N>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string Lower(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower;
}

// The statement's first keyword, past blanks and comments, in upper case.
std::string FirstKeyword(const std::string& sql) {
  std::size_t i = 0;
  while (i < sql.size()) {
    if (std::isspace(static_cast<unsigned char>(sql[i]))) {
      ++i;
    } else if (sql.compare(i, 2, "--") == 0) {
      i = sql.find('\n', i);
      if (i == std::string::npos) return "";
    } else if (sql.compare(i, 2, "/*") == 0) {
      i = sql.find("*/", i + 2);
      if (i == std::string::npos) return "";
      i += 2;
    } else {
      break;
    }
  }
  std::string word;
  while (i < sql.size() && std::isalpha(static_cast<unsigned char>(sql[i]))) {
    word += static_cast<char>(std::toupper(static_cast<unsigned char>(sql[i++])));
  }
  return word;
}

struct Authorizer {
  std::string refusal;  // the first thing refused, for the message
};

std::string Named(const char* what, const char* name) { return std::string(what) + (name ? std::string(" ") + name : ""); }

// What a refused action is, for the message.
std::string DescribeAction(int action, const char* a, const char* b) {
  switch (action) {
    case SQLITE_ATTACH: return "ATTACH";
    case SQLITE_DETACH: return "DETACH";
    case SQLITE_TRANSACTION: return Named("transaction control", a);
    case SQLITE_SAVEPOINT: return Named("SAVEPOINT", a);
    case SQLITE_INSERT: return Named("INSERT INTO", a);
    case SQLITE_UPDATE: return Named("UPDATE of", a);
    case SQLITE_DELETE: return Named("DELETE FROM", a);
    case SQLITE_ANALYZE: return "ANALYZE";
    case SQLITE_REINDEX: return "REINDEX";
    case SQLITE_ALTER_TABLE: return Named("ALTER TABLE", b);
    case SQLITE_DROP_TABLE:
    case SQLITE_DROP_TEMP_TABLE:
    case SQLITE_DROP_INDEX:
    case SQLITE_DROP_TEMP_INDEX:
    case SQLITE_DROP_VIEW:
    case SQLITE_DROP_TEMP_VIEW:
    case SQLITE_DROP_TRIGGER:
    case SQLITE_DROP_TEMP_TRIGGER:
    case SQLITE_DROP_VTABLE: return Named("DROP", a);
    default: return "a statement that writes or changes the connection (action " + std::to_string(action) + ")";
  }
}

int Authorize(void* user, int action, const char* a, const char* b, const char* /*database*/, const char* /*trigger*/) {
  auto* self = static_cast<Authorizer*>(user);
  auto refuse = [&](const std::string& what) {
    if (self->refusal.empty()) self->refusal = what;
    return SQLITE_DENY;
  };
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_UPDATE:
      // SQLite asks this of every read of an eponymous virtual table (pragma_table_info('x'))
      // when it builds the table's schema; no statement can write sqlite_master here all the
      // same (DEFENSIVE, query_only, a read-only open, and sqlite3_stmt_readonly below).
      if (a && Lower(a) == "sqlite_master") return SQLITE_OK;
      return refuse(DescribeAction(action, a, b));
    case SQLITE_READ: {
      // Table-valued pragmas (SELECT * FROM pragma_table_info('frames')) read as tables.
      const std::string table = a ? Lower(a) : "";
      if (table.rfind("pragma_", 0) == 0) {
        const std::string pragma = table.substr(7);
        if (!Contains(kQueryPragmas, pragma) && !Contains(kValuePragmas, pragma)) return refuse("pragma " + pragma);
      }
      return SQLITE_OK;
    }
    case SQLITE_FUNCTION: {
      const std::string function = b ? Lower(b) : "";
      // fts3_tokenizer returns a pointer and, with two arguments, installs one: the classic
      // SQLite injection gadget. load_extension runs code.
      if (function == "fts3_tokenizer" || function == "load_extension") return refuse("function " + function + "()");
      return SQLITE_OK;
    }
    case SQLITE_PRAGMA: {
      const std::string pragma = a ? Lower(a) : "";
      if (Contains(kQueryPragmas, pragma)) return SQLITE_OK;
      if (Contains(kValuePragmas, pragma)) {
        if (b == nullptr) return SQLITE_OK;
        return refuse("PRAGMA " + pragma + " = " + b + " (it sets a value)");
      }
      return refuse("PRAGMA " + pragma + (b ? std::string(" = ") + b : std::string()));
    }
    default:
      return refuse(DescribeAction(action, a, b));
  }
}

// The connection's settings for one read-only query; the previous ones come back when it ends
// (tests and tools run queries on a connection that writes afterwards).
class QueryGuard {
 public:
  QueryGuard(Database& db, Authorizer* authorizer) : handle_(backend::SqliteHandle(db.connection())) {
    for (Setting& s : settings_) sqlite3_db_config(handle_, s.option, s.wanted, &s.previous);
    previous_attached_ = sqlite3_limit(handle_, SQLITE_LIMIT_ATTACHED, 0);
    sqlite3_exec(handle_, "PRAGMA query_only = 1", nullptr, nullptr, nullptr);
    sqlite3_set_authorizer(handle_, Authorize, authorizer);
  }
  ~QueryGuard() {
    sqlite3_set_authorizer(handle_, nullptr, nullptr);
    sqlite3_exec(handle_, "PRAGMA query_only = 0", nullptr, nullptr, nullptr);
    sqlite3_limit(handle_, SQLITE_LIMIT_ATTACHED, previous_attached_);
    for (Setting& s : settings_) sqlite3_db_config(handle_, s.option, s.previous, nullptr);
  }
  QueryGuard(const QueryGuard&) = delete;
  QueryGuard& operator=(const QueryGuard&) = delete;

 private:
  struct Setting {
    int option;
    int wanted;
    int previous = 0;
  };
  sqlite3* handle_;
  std::array<Setting, 4> settings_ = {Setting{SQLITE_DBCONFIG_DEFENSIVE, 1},
                                      Setting{SQLITE_DBCONFIG_ENABLE_FTS3_TOKENIZER, 0},
                                      Setting{SQLITE_DBCONFIG_ENABLE_LOAD_EXTENSION, 0},
                                      Setting{SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0}};
  int previous_attached_ = 0;
};

// A failure of the query: the user's SQL (InputError) or the store itself (StoreError).
[[noreturn]] void ThrowQueryFailure(Database& db, const Authorizer& authorizer, int code) {
  if (!authorizer.refusal.empty()) throw InputError("refused " + authorizer.refusal + ": " + kReadsOnly);
  switch (code & 0xff) {
    case SQLITE_ERROR:
    case SQLITE_AUTH:
    case SQLITE_RANGE:
    case SQLITE_MISMATCH:
    case SQLITE_TOOBIG:
    case SQLITE_CONSTRAINT:
    case SQLITE_INTERRUPT:
      throw InputError(std::string("SQL error: ") + sqlite3_errmsg(backend::SqliteHandle(db.connection())));
    default:
      throw StoreError(db.path() + ": " + DescribeSqliteFailure(backend::SqliteHandle(db.connection()), code));
  }
}

// PostgreSQL: the statement inside a READ ONLY transaction that is rolled back whatever it did
// (a SET or set_config() too); the server refuses every write ("cannot execute INSERT in a
// read-only transaction"), and the extended protocol one statement at a time.
QueryResult RunPostgresQuery(Database& db, const std::string& sql) {
  if (db.InTransaction()) throw InputError("SQL error: rovernav sql runs outside a transaction");
  db.Exec("BEGIN TRANSACTION READ ONLY");
  QueryResult result;
  try {
    Statement statement(db.connection().Prepare(sql));
    const int columns = statement.ColumnCount();
    for (int c = 0; c < columns; ++c) result.columns.push_back(statement.ColumnName(c));
    while (statement.Step()) {
      std::vector<QueryCell> row;
      for (int c = 0; c < columns; ++c) {
        QueryCell cell;
        cell.type = statement.TypeName(c);
        if (cell.type == "REAL") {
          char buffer[32];
          std::snprintf(buffer, sizeof buffer, "%.10g", statement.Double(c));
          cell.text = buffer;
        } else if (cell.type == "BLOB") {
          cell.text = "<blob " + std::to_string(statement.Blob(c).size()) + " bytes>";
        } else if (cell.type != "NULL") {
          cell.text = statement.Text(c);
          if (cell.type == "INTEGER" && (cell.text == "t" || cell.text == "f")) cell.text = cell.text == "t" ? "1" : "0";
        }
        row.push_back(std::move(cell));
      }
      result.rows.push_back(std::move(row));
    }
  } catch (const StoreError& e) {
    try {
      db.Exec("ROLLBACK");
    } catch (...) {
      throw;  // the connection is gone: the store's failure
    }
    // The server refused the user's SQL: "STORE: cannot execute INSERT in a read-only transaction".
    const std::string message = e.what();
    const std::string prefix = db.path() + ": ";
    const std::string what = message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
    if (what.find("read-only") != std::string::npos) throw InputError("refused: " + what + ": " + kReadsOnly);
    if (what.rfind("lost the connection", 0) == 0) throw;
    throw InputError("SQL error: " + what);
  }
  db.Exec("ROLLBACK");
  return result;
}

}  // namespace

QueryResult RunReadOnlyQuery(Database& db, const std::string& sql) {
  const std::string keyword = FirstKeyword(sql);
  if (keyword.empty()) throw InputError("SQL error: empty statement");
  const bool postgres = db.dialect() == Dialect::kPostgres;
  if (keyword != "SELECT" && keyword != "WITH" && keyword != "VALUES" && keyword != "EXPLAIN" &&
      keyword != (postgres ? "TABLE" : "PRAGMA")) {
    throw InputError("refused " + keyword + ": " + kReadsOnly);
  }
  if (postgres) return RunPostgresQuery(db, sql);
  Authorizer authorizer;
  QueryGuard guard(db, &authorizer);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  sqlite3* handle = backend::SqliteHandle(db.connection());
  const int prepared = sqlite3_prepare_v2(handle, sql.c_str(), static_cast<int>(sql.size()), &raw, &tail);
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> statement(raw, sqlite3_finalize);
  if (prepared != SQLITE_OK) ThrowQueryFailure(db, authorizer, prepared);
  if (!statement) throw InputError("SQL error: empty statement");
  for (const char* rest = tail; rest && *rest; ++rest) {
    if (*rest != ' ' && *rest != '\n' && *rest != '\t' && *rest != ';' && *rest != '\r') {
      throw InputError("SQL error: only one statement at a time");
    }
  }
  if (!sqlite3_stmt_readonly(statement.get())) throw InputError(std::string("refused: the statement would modify the store: ") + kReadsOnly);
  QueryResult result;
  const int columns = sqlite3_column_count(statement.get());
  for (int c = 0; c < columns; ++c) result.columns.emplace_back(sqlite3_column_name(statement.get(), c));
  int code;
  while ((code = sqlite3_step(statement.get())) == SQLITE_ROW) {
    std::vector<QueryCell> row;
    for (int c = 0; c < columns; ++c) {
      QueryCell cell;
      switch (sqlite3_column_type(statement.get(), c)) {
        case SQLITE_INTEGER:
          cell.type = "INTEGER";
          cell.text = std::to_string(sqlite3_column_int64(statement.get(), c));
          break;
        case SQLITE_FLOAT: {
          cell.type = "REAL";
          char buffer[32];
          std::snprintf(buffer, sizeof buffer, "%.10g", sqlite3_column_double(statement.get(), c));
          cell.text = buffer;
          break;
        }
        case SQLITE_TEXT:
          cell.type = "TEXT";
          cell.text = reinterpret_cast<const char*>(sqlite3_column_text(statement.get(), c));
          break;
        case SQLITE_BLOB:
          cell.type = "BLOB";
          cell.text = "<blob " + std::to_string(sqlite3_column_bytes(statement.get(), c)) + " bytes>";
          break;
        default:
          cell.type = "NULL";
          break;
      }
      row.push_back(std::move(cell));
    }
    result.rows.push_back(std::move(row));
  }
  if (code != SQLITE_DONE) ThrowQueryFailure(db, authorizer, code);
  return result;
}

}  // namespace rovernav::store
