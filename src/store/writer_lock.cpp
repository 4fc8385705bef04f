#include "store/writer_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "core/error.h"
#include "core/file_util.h"
#include "store/backend.h"

namespace rovernav::store {
namespace {

constexpr double kDefaultWaitS = 10.0;

std::string ErrnoText(int error) { return std::strerror(error); }

}  // namespace

std::string OwnCommandLine() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line;
  std::size_t start = 0;
  bool first = true;
  while (start < raw.size()) {
    std::size_t end = raw.find('\0', start);
    if (end == std::string::npos) end = raw.size();
    std::string argument = raw.substr(start, end - start);
    if (first) argument = std::filesystem::path(argument).filename().string();
    line += (first ? "" : " ") + argument;
    first = false;
    start = end + 1;
  }
  return line.empty() ? "unknown command" : line;
}

namespace {

std::string ReadHolder(int fd) {
  std::string text(512, '\0');
  const ssize_t n = pread(fd, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  // The holder may have taken the lock an instant ago and not yet written its name.
  return text.empty() ? "another rovernav process" : text;
}

std::string FormatSeconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", s);
  return buffer;
}

}  // namespace

double StoreWaitSeconds() {
  const char* text = std::getenv("ROVERNAV_STORE_WAIT_S");
  if (text == nullptr || *text == '\0') return kDefaultWaitS;
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value) || value < 0) {
    throw InputError(std::string("ROVERNAV_STORE_WAIT_S: '") + text + "' is not a number of seconds >= 0");
  }
  return value;
}

std::string WriterLockPath(const std::string& store_path) { return store_path + "-lock"; }

WriterLock::WriterLock(const std::string& store_path, double wait_s) {
  const std::string lock_path = WriterLockPath(store_path);
  fd_ = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int error = errno;
    if (error == EROFS || error == EACCES || error == EPERM) {
      throw StoreError(store_path + ": store is read-only (cannot create its lock file " + lock_path + ": " +
                       ErrnoText(error) + ")");
    }
    if (error == ENOENT) {
      throw StoreError(store_path + ": cannot open the store (directory " +
                       std::filesystem::path(store_path).parent_path().string() + " does not exist)");
    }
    throw StoreError(store_path + ": cannot create the store's lock file " + lock_path + " (" + ErrnoText(error) + ")");
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error == EINTR) continue;
    if (error != EWOULDBLOCK || std::chrono::steady_clock::now() >= deadline) {
      const std::string holder = error == EWOULDBLOCK ? ReadHolder(fd_) : "";
      close(fd_);
      fd_ = -1;
      if (error != EWOULDBLOCK) {
        throw StoreError(store_path + ": cannot lock the store's lock file " + lock_path + " (" + ErrnoText(error) + ")");
      }
      throw StoreError(store_path + ": store is being written by " + holder + "; gave up after waiting " +
                       FormatSeconds(wait_s) + " s (ROVERNAV_STORE_WAIT_S)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::string holder = "pid " + std::to_string(getpid()) + ", since " + UtcNowIso8601() + ": " + OwnCommandLine() + "\n";
  // The name is a courtesy to the writer that waits: failing to write it must not fail the run
  // (on a full disk the run's own writes report the problem).
  if (ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t written = pwrite(fd_, holder.data(), holder.size(), 0);
  }
}

WriterLock::~WriterLock() {
  if (fd_ < 0) return;
  [[maybe_unused]] const int truncated = ftruncate(fd_, 0);
  close(fd_);  // releases the flock
}

std::optional<std::string> CurrentWriter(const std::string& store_path) {
  if (IsPostgresUrl(store_path)) return backend::PostgresCurrentWriter(store_path);
  const int fd = open(WriterLockPath(store_path).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<std::string> holder;
  if (flock(fd, LOCK_SH | LOCK_NB) == 0) {
    flock(fd, LOCK_UN);
  } else if (errno == EWOULDBLOCK) {
    holder = ReadHolder(fd);
  }
  close(fd);
  return holder;
}

}  // namespace rovernav::store
