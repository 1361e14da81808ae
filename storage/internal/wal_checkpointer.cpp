// The pool's checkpoint thread.
#include "storage/internal/wal_checkpointer.h"

#include "proto/error.h"
#include "storage/internal/database.h"

namespace flocke::storage {

WalCheckpointer::WalCheckpointer(std::filesystem::path path, std::string sqlite_vfs)
    : path_(std::move(path)), sqlite_vfs_(std::move(sqlite_vfs)), thread_([this] { run(); }) {}

WalCheckpointer::~WalCheckpointer() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void WalCheckpointer::wal_grew(int wal_pages) {
  if (wal_pages < kCheckpointPages) return;
  {
    std::lock_guard lock(mutex_);
    if (wanted_) return;
    wanted_ = true;
  }
  wake_.notify_one();
}

std::int64_t WalCheckpointer::checkpoints() const {
  std::lock_guard lock(mutex_);
  return checkpoints_;
}

std::int64_t WalCheckpointer::failures() const {
  std::lock_guard lock(mutex_);
  return failures_;
}

void WalCheckpointer::run() {
  // Opened at the first checkpoint, when the store surely exists (the pool's first
  // registry creates it after this thread starts).
  std::unique_ptr<Database> db;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return wanted_ || stopping_; });
    if (stopping_) return;
    wanted_ = false;
    lock.unlock();
    bool ok = true;
    try {
      if (!db) db = std::make_unique<Database>(path_, false, sqlite_vfs_);
      const auto use = db->use();
      db->checkpoint_passive();
    } catch (const Error&) {
      ok = false;
      db.reset();  // opened again at the next one
    }
    lock.lock();
    ++checkpoints_;
    if (!ok) ++failures_;
  }
}

}  // namespace flocke::storage
