// The registry pool.
#include "storage/registry_pool.h"

namespace flocke::storage {

RegistryPool::RegistryPool(std::filesystem::path path, RegistryOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  idle_.push_back(std::make_unique<BrainRegistry>(path_, options_));
  open_ = 1;
}

RegistryPool::~RegistryPool() = default;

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
