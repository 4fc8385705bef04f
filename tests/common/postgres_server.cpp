#include "common/postgres_server.h"

#include <pwd.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <sys/wait.h>

#include "core/file_util.h"

namespace rovernav::testing {
namespace {

namespace fs = std::filesystem;

}  // namespace

PostgresServer::PostgresServer() {
  const char* bin = std::getenv("ROVERNAV_PG_BIN");
  bin_ = bin && *bin ? bin : "/usr/lib/postgresql/15/bin";
  for (const char* tool : {"initdb", "pg_ctl", "postgres"}) {
    if (!fs::exists(fs::path(bin_) / tool)) {
      missing_ = "PostgreSQL server binaries not found (" + (fs::path(bin_) / tool).string() +
                 "; Debian package postgresql-15, or ROVERNAV_PG_BIN)";
      return;
    }
  }
  if (std::system("command -v psql >/dev/null 2>&1") != 0) {
    missing_ = "psql not found (Debian package postgresql-client-15)";
    return;
  }
  std::string share = "/usr/share/postgresql/15";
  try {
    share = Run(bin_ + "/pg_config --sharedir 2>/dev/null");
  } catch (const std::exception&) {
    // the Debian default above
  }
  const fs::path control = fs::path(share.substr(0, share.find('\n'))) / "extension" / "postgis.control";
  if (!fs::exists(control)) {
    missing_ = "PostGIS not found (" + control.string() + "; Debian package postgresql-15-postgis-3)";
    return;
  }
  std::string pattern = (fs::temp_directory_path() / "rovernav-pg.XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    missing_ = "cannot make a temporary directory for the server";
    return;
  }
  dir_ = pattern;
  if (geteuid() == 0) {
    const passwd* user = getpwnam("postgres");
    if (user == nullptr) {
      missing_ = "running as root and there is no user 'postgres' to run the server as";
      return;
    }
    if (chown(dir_.c_str(), user->pw_uid, user->pw_gid) != 0) {
      missing_ = "cannot hand " + dir_.string() + " to user postgres";
      return;
    }
    as_server_user_ = "runuser -u postgres -- ";
  }
  const std::string data = (dir_ / "data").string();
  const std::string log = (dir_ / "server.log").string();
  if (std::system((as_server_user_ + bin_ + "/initdb -D " + ShellQuoted(data) +
                   " -A trust -U postgres -E UTF8 --locale=C --no-sync >" + ShellQuoted((dir_ / "initdb.log").string()) +
                   " 2>&1").c_str()) != 0) {
    missing_ = "initdb failed (" + (dir_ / "initdb.log").string() + ")";
    return;
  }
  const std::string options = "-c listen_addresses='' -c unix_socket_directories=" + dir_.string() +
                              " -c fsync=off -c synchronous_commit=off -c full_page_writes=off -c max_connections=40";
  if (std::system((as_server_user_ + bin_ + "/pg_ctl -D " + ShellQuoted(data) + " -o " + ShellQuoted(options) + " -l " + ShellQuoted(log) +
                   " -w -t 60 start >/dev/null 2>&1").c_str()) != 0) {
    missing_ = "the PostgreSQL server did not start (" + log + ")";
    return;
  }
  started_ = true;
}

PostgresServer::~PostgresServer() {
  if (started_) {
    [[maybe_unused]] const int stopped = std::system(
        (as_server_user_ + bin_ + "/pg_ctl -D " + ShellQuoted((dir_ / "data").string()) + " -m immediate -w stop >/dev/null 2>&1")
            .c_str());
  }
  std::error_code ignored;
  if (!dir_.empty()) fs::remove_all(dir_, ignored);
}

std::string PostgresServer::Url(const std::string& name) const {
  return "postgresql:///" + name + "?host=" + dir_.string() + "&user=postgres";
}

std::string PostgresServer::CreateDatabase(const std::string& name, bool postgis) {
  Psql("postgres", "CREATE DATABASE " + name);
  if (postgis) Psql(name, "CREATE EXTENSION postgis");
  return Url(name);
}

std::string PostgresServer::Run(const std::string& command) const {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out.append(buffer.data(), n);
  const int status = pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error(command + ": " + out);
  return out;
}

std::string PostgresServer::Psql(const std::string& name, const std::string& sql) const {
  return Run("psql -h " + ShellQuoted(dir_.string()) + " -U postgres -d " + ShellQuoted(name) +
             " -X -q -A -t -v ON_ERROR_STOP=1 -c " + ShellQuoted(sql) + " 2>&1");
}

}  // namespace rovernav::testing
