#pragma once
// A throwaway PostgreSQL cluster with PostGIS for tests: initdb and pg_ctl in a mkdtemp directory,
// no TCP (listen_addresses ''), its Unix socket in that directory, trust authentication for the
// role `postgres`. As root the server runs as the Debian `postgres` user (runuser), since postgres
// refuses root. Stopped (immediate shutdown) and removed in the destructor.
#include <filesystem>
#include <string>

namespace rovernav::testing {

class PostgresServer {
 public:
  // Starts the cluster; when the binaries (or PostGIS) are missing or it fails to start,
  // available() is false and missing() says why (for GTEST_SKIP).
  PostgresServer();
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  bool available() const { return missing_.empty(); }
  const std::string& missing() const { return missing_; }

  // A new, empty database named `name` (with the postgis extension when asked) and its URL.
  std::string CreateDatabase(const std::string& name, bool postgis = true);
  // postgresql:///NAME?host=DIR&user=postgres
  std::string Url(const std::string& name) const;
  // psql's unaligned, tuples-only output of `sql` on database `name`; throws std::runtime_error
  // with psql's message when it fails.
  std::string Psql(const std::string& name, const std::string& sql) const;

  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::string Run(const std::string& command) const;
  std::filesystem::path dir_;
  std::string bin_;
  std::string as_server_user_;  // "runuser -u postgres -- " as root, else ""
  std::string missing_;
  bool started_ = false;
};

}  // namespace rovernav::testing
