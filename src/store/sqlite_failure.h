#pragma once
// Private to src/store: SQLite's result codes in words.
#include <string>

struct sqlite3;

namespace rovernav::store {

// "not a rovernav store (file is not a database)", "no room to write the store (No space left on
// device)", ...: what a failed SQLite call with this result code means, in words, for a user.
std::string DescribeSqliteFailure(sqlite3* db, int code);

}  // namespace rovernav::store
