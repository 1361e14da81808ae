// Registries shared by many threads (the server's connections): a pool of BrainRegistry
// objects on one store file. It is safe to share; each registry it lends is used by one
// thread until the lease ends, which follows the rule in brain_registry.h. The pool's
// commits never checkpoint: a thread of the pool does (internal/wal_checkpointer.h), so
// no commit waits for the write-ahead log to be copied into the store file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include "storage/brain_registry.h"

namespace flocke::storage {

class WalCheckpointer;

class RegistryPool {
 public:
  // Opens (and creates or migrates) the store once, so a bad path or a newer schema is
  // reported here rather than at the first acquire().
  // `options.on_wal_commit` is the pool's own.
  explicit RegistryPool(std::filesystem::path path, RegistryOptions options = {});
  ~RegistryPool();
  RegistryPool(const RegistryPool&) = delete;
  RegistryPool& operator=(const RegistryPool&) = delete;

  // A registry this thread has to itself until the lease is destroyed. The pool must
  // outlive its leases.
  class Lease {
   public:
    Lease(RegistryPool& pool, std::unique_ptr<BrainRegistry> registry)
        : pool_(&pool), registry_(std::move(registry)) {}
    ~Lease();
    Lease(Lease&&) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    BrainRegistry& operator*() { return *registry_; }
    BrainRegistry* operator->() { return registry_.get(); }

   private:
    RegistryPool* pool_;
    std::unique_ptr<BrainRegistry> registry_;
  };
  // An idle registry, or a new one when all are lent out.
  Lease acquire();
  std::size_t open_registries() const;
  // Checkpoints the pool's thread has run, and those that failed.
  std::int64_t checkpoints() const;
  std::int64_t checkpoint_failures() const;

 private:
  std::filesystem::path path_;
  std::unique_ptr<WalCheckpointer> checkpointer_;  // before the registries, which call it
  RegistryOptions options_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<BrainRegistry>> idle_;
  std::size_t open_ = 0;
};

}  // namespace flocke::storage
