#pragma once
// One writer per store. A process that opens a store read-write holds an exclusive flock(2) on
// STORE-lock (beside the store, like SQLite's -wal and -shm) for as long as the store is open,
// and writes its pid, start time and command line into it. The kernel drops the lock when the
// process exits, however it exits (kill -9 included), so a dead holder never blocks; the text in
// the file only names the live holder to the writer that waits. Readers take no lock.
//
// Why not a row in the store: a row outlives a kill -9 and needs a "is that pid alive" test that
// pid reuse and pid namespaces defeat; and the row itself would be a write that waits for the lock.
#include <optional>
#include <string>

namespace rovernav::store {

// Seconds a second writer waits for the first (and SQLite's busy timeout): 10, or the value of
// the environment variable ROVERNAV_STORE_WAIT_S (seconds, >= 0).
double StoreWaitSeconds();

class WriterLock {
 public:
  // Waits up to wait_s for the lock of the store at store_path; StoreError naming the store and
  // the holder when it stays taken, or when the lock file cannot be created (read-only store).
  WriterLock(const std::string& store_path, double wait_s);
  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

 private:
  int fd_ = -1;
};

// "rovernav --store s.sqlite vo --rig locam" from /proc/self/cmdline (NUL-separated arguments).
std::string OwnCommandLine();

// The lock file's path for a store path.
std::string WriterLockPath(const std::string& store_path);

// Who is writing the store right now (a SQLite file's lock file, a PostgreSQL store's advisory
// lock) ("pid 123, since 2026-12-22T07:00:00Z: rovernav vo ..."), or
// nullopt when no process holds its writer lock. Never waits.
std::optional<std::string> CurrentWriter(const std::string& store_path);

}  // namespace rovernav::store
