// A SQLite VFS that models a disk with a volatile write cache, as SQLite's own crash tests
// and LevelDB's fault-injection Env do. It wraps the default VFS: every write or truncate
// since a file's last xSync lives only in memory (reads see it); xSync makes it durable
// (written to the real file). crash(), or the armed countdown of writes and syncs reaching
// zero, is the power going: each unsynced write is kept, dropped or torn (a prefix of its
// 512-byte sectors) at random, and every later write, sync or delete fails. reset() then
// forgets the cache and removes the -shm files (shared memory does not survive a power
// cut), and the store can be reopened with the default VFS to see what the disk kept.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

namespace flocke::storage::testing {

class PowerLossVfs {
 public:
  // Registers the VFS under `name` (not as the default). Without shared memory its files
  // offer no xShm methods, as on a file system where WAL mode cannot work.
  PowerLossVfs(std::string name, std::uint64_t seed, bool shared_memory = true);
  ~PowerLossVfs();
  PowerLossVfs(const PowerLossVfs&) = delete;
  PowerLossVfs& operator=(const PowerLossVfs&) = delete;

  const std::string& name() const { return name_; }
  // The power goes at the `operations`-th write, truncate or sync from now (>= 1).
  void arm(std::int64_t operations);
  void crash();
  bool crashed() const;
  // After every connection through this VFS is closed: forget the cache, delete -shm.
  void reset();

  // Called with a file's path at each write to it, on the writing thread (which thread
  // writes the store file, say).
  void on_write(std::function<void(const std::string& path)> observer);

  std::int64_t syncs() const { return syncs_; }
  std::int64_t torn_writes() const { return torn_; }
  std::int64_t dropped_writes() const { return dropped_; }

  struct File;       // an open file (sqlite3_file subclass)
  struct FileState;  // what the cache and the disk hold of one path

 private:
  friend struct Hooks;
  void crash_locked();
  bool count_operation();  // true when this operation is the one the power goes at
  std::shared_ptr<FileState> state_for(const std::string& path, sqlite3_file* real);

  std::string name_;
  bool shared_memory_;
  sqlite3_vfs vfs_{};
  sqlite3_vfs* real_ = nullptr;
  mutable std::recursive_mutex mutex_;
  std::mt19937_64 rng_;
  std::map<std::string, std::shared_ptr<FileState>> files_;
  std::int64_t countdown_ = -1;  // -1: not armed
  bool crashed_ = false;
  std::int64_t syncs_ = 0, torn_ = 0, dropped_ = 0;
  std::function<void(const std::string&)> write_observer_;
};

}  // namespace flocke::storage::testing
