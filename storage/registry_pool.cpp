// The registry pool.
#include "storage/registry_pool.h"

#include "storage/internal/wal_checkpointer.h"

namespace flocke::storage {

RegistryPool::RegistryPool(std::filesystem::path path, RegistryOptions options)
    : path_(std::move(path)),
      checkpointer_(std::make_unique<WalCheckpointer>(path_, options.sqlite_vfs)),
      options_(std::move(options)) {
  options_.on_wal_commit = [checkpointer = checkpointer_.get()](int wal_pages) {
    checkpointer->wal_grew(wal_pages);
  };
  idle_.push_back(std::make_unique<BrainRegistry>(path_, options_));
  open_ = 1;
}

// The registries close first (idle_ is the last member), then the checkpointer's thread ends.
RegistryPool::~RegistryPool() = default;

std::int64_t RegistryPool::checkpoints() const { return checkpointer_->checkpoints(); }
std::int64_t RegistryPool::checkpoint_failures() const { return checkpointer_->failures(); }

RegistryPool::Lease::~Lease() {
  if (!registry_) return;  // moved from
  std::lock_guard lock(pool_->mutex_);
  pool_->idle_.push_back(std::move(registry_));
}

RegistryPool::Lease RegistryPool::acquire() {
  {
    std::lock_guard lock(mutex_);
    if (!idle_.empty()) {
      auto registry = std::move(idle_.back());
      idle_.pop_back();
      return Lease(*this, std::move(registry));
    }
    ++open_;
  }
  // Opened outside the lock: opening waits on the file, not on the other threads.
  try {
    return Lease(*this, std::make_unique<BrainRegistry>(path_, options_));
  } catch (...) {
    std::lock_guard lock(mutex_);
    --open_;
    throw;
  }
}

std::size_t RegistryPool::open_registries() const {
  std::lock_guard lock(mutex_);
  return open_;
}

}  // namespace flocke::storage
