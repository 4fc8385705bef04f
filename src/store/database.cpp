#include "store/database.h"

#include <filesystem>

#include "core/error.h"
#include "store/backend.h"

namespace rovernav::store {

bool IsPostgresUrl(const std::string& path) {
  return path.rfind("postgresql://", 0) == 0 || path.rfind("postgres://", 0) == 0;
}

std::string StoreDisplayName(const std::string& path) {
  if (!IsPostgresUrl(path)) return path;
  std::string url = path;
  // postgresql://user:secret@host/db -> postgresql://user@host/db
  const std::size_t scheme_end = url.find("://") + 3;
  const std::size_t at = url.find('@', scheme_end);
  const std::size_t slash = url.find('/', scheme_end);
  if (at != std::string::npos && (slash == std::string::npos || at < slash)) {
    const std::size_t colon = url.find(':', scheme_end);
    if (colon != std::string::npos && colon < at) url.erase(colon, at - colon);
  }
  // ...?password=secret&host=... -> ...?host=...
  for (std::size_t key = url.find("password="); key != std::string::npos; key = url.find("password=")) {
    if (key == 0 || (url[key - 1] != '?' && url[key - 1] != '&')) break;
    std::size_t end = url.find('&', key);
    end = end == std::string::npos ? url.size() : end + 1;
    url.erase(key, end - key);
    if (!url.empty() && (url.back() == '&' || url.back() == '?')) url.pop_back();
  }
  return url;
}

bool StoreExists(const std::string& path) { return IsPostgresUrl(path) || std::filesystem::exists(path); }

Statement::Statement(std::unique_ptr<backend::Cursor> cursor) : cursor_(std::move(cursor)) {}
Statement::~Statement() = default;

Statement& Statement::Bind(int index, std::int64_t value) {
  cursor_->BindInt(index, value);
  return *this;
}
Statement& Statement::Bind(int index, double value) {
  cursor_->BindDouble(index, value);
  return *this;
}
Statement& Statement::Bind(int index, const std::string& value) {
  cursor_->BindText(index, value);
  return *this;
}
Statement& Statement::Bind(int index, std::span<const std::uint8_t> blob) {
  cursor_->BindBlob(index, blob);
  return *this;
}
Statement& Statement::BindNull(int index) {
  cursor_->BindNull(index);
  return *this;
}
Statement& Statement::Bind(int index, std::optional<double> value) {
  return value ? Bind(index, *value) : BindNull(index);
}

bool Statement::Step() { return cursor_->Step(); }

void Statement::Run() {
  while (Step()) {
  }
}

void Statement::Reset() { cursor_->Reset(); }

int Statement::ColumnCount() const { return cursor_->ColumnCount(); }
std::string Statement::ColumnName(int column) const { return cursor_->ColumnName(column); }
bool Statement::IsNull(int column) const { return cursor_->IsNull(column); }
std::int64_t Statement::Int(int column) const { return cursor_->Int(column); }
double Statement::Double(int column) const { return cursor_->Double(column); }
std::optional<double> Statement::OptionalDouble(int column) const {
  if (IsNull(column)) return std::nullopt;
  return Double(column);
}
std::string Statement::Text(int column) const { return cursor_->Text(column); }
std::vector<std::uint8_t> Statement::Blob(int column) const { return cursor_->Blob(column); }
std::string Statement::TypeName(int column) const { return cursor_->TypeName(column); }
const std::string& Statement::sql() const { return cursor_->sql(); }

Database::Database(const std::string& path, OpenMode mode)
    : display_name_(StoreDisplayName(path)),
      mode_(mode),
      dialect_(IsPostgresUrl(path) ? Dialect::kPostgres : Dialect::kSqlite) {
  connection_ = dialect_ == Dialect::kPostgres ? backend::OpenPostgres(path, mode) : backend::OpenSqlite(path, mode);
}

Database::~Database() {
  cache_.clear();  // finalize statements before closing
  connection_.reset();
}

void Database::Exec(const std::string& sql) { connection_->Exec(sql); }

StatementScope Database::Cached(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) it = cache_.emplace(sql, std::make_unique<Statement>(connection_->Prepare(sql))).first;
  return StatementScope(*it->second);
}

std::int64_t Database::LastInsertRowId() const { return connection_->LastInsertRowId(); }
int Database::Changes() const { return connection_->Changes(); }
bool Database::InTransaction() const { return connection_->InTransaction(); }
bool Database::TableExists(const std::string& name) { return connection_->TableExists(name); }
void Database::Begin() { connection_->Begin(); }
void Database::ShareWriterLock() { connection_->ShareWriterLock(); }

Transaction::Transaction(Database& db) : db_(db) { db_.Begin(); }

Transaction::~Transaction() {
  if (done_) return;
  try {
    db_.Exec("ROLLBACK");
  } catch (...) {
    // Nothing to do: the back end already rolled back (e.g. after an I/O error or a lost connection).
  }
}

void Transaction::Commit() {
  db_.Exec("COMMIT");
  done_ = true;
}

}  // namespace rovernav::store
