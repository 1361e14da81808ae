// The checkpoints of a RegistryPool's store on a thread of their own. SQLite copies the
// write-ahead log into the store file (and syncs it) inside the commit that takes the log
// past 1000 pages, so that commit, and every acknowledgement waiting on it, pays for the
// copy; with readers holding old snapshots the copy stays partial and the next commits pay
// again. Here the pool's commits only report the log's size (wal_grew), and this thread
// checkpoints, on a connection of its own, without waiting for readers or writers.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace flocke::storage {

class Database;

class WalCheckpointer {
 public:
  // SQLite's own threshold: a log of 1000 pages (1 MB at the store's 1 kB pages).
  static constexpr int kCheckpointPages = 1000;

  WalCheckpointer(std::filesystem::path path, std::string sqlite_vfs);
  ~WalCheckpointer();  // ends the thread; a checkpoint under way is finished first
  WalCheckpointer(const WalCheckpointer&) = delete;
  WalCheckpointer& operator=(const WalCheckpointer&) = delete;

  // Called on a committing thread with the log's size: wakes the thread past the threshold.
  void wal_grew(int wal_pages);
  // Checkpoints run so far, and those that failed (an I/O error: the log then keeps
  // growing until one succeeds, as it would with SQLite's own checkpoints failing).
  std::int64_t checkpoints() const;
  std::int64_t failures() const;

 private:
  void run();

  const std::filesystem::path path_;
  const std::string sqlite_vfs_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool wanted_ = false;
  bool stopping_ = false;
  std::int64_t checkpoints_ = 0;
  std::int64_t failures_ = 0;
  std::thread thread_;  // last: started once the rest is built
};

}  // namespace flocke::storage
