// How a registry is opened: its limits, its one clock, the SQLite VFS it runs on and the
// check a pushed state must pass. The clock serves the registry, its sessions, accounts
// and jobs alike (as LevelDB passes an Env), so leases, timeouts and retention are tested
// on a clock of the test's own instead of by waiting.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "proto/brain_state.pb.h"

namespace flocke::storage {

// Milliseconds since the Unix epoch.
using Clock = std::function<std::int64_t()>;
std::int64_t system_clock_unix_ms();

// Limits that keep one bad request from filling the disk or breaking a later read.
struct RegistryLimits {
  std::uint64_t max_state_bytes = 512ull << 20;  // a go2 brain is about 0.3 MB
  std::size_t max_tensor_name_bytes = 256;
  std::size_t max_message_bytes = 4096;   // a version's message
  std::size_t max_json_bytes = 1u << 20;  // a session summary, a job spec
};

struct RegistryOptions {
  RegistryLimits limits;
  Clock clock;  // empty: system_clock_unix_ms
  // Called on every state before it is stored; whatever it throws refuses the push
  // (kInvalidArgument unless it is a flocke::Error of another kind). The server passes
  // core's check_brain_state, so nothing a brain cannot restore is stored. The registry
  // itself checks what every state must be: tensors named, of one value type, finite.
  std::function<void(const proto::BrainState&)> check_state;
  // The SQLite VFS the store is opened through ("" = SQLite's default); tests register
  // fault-injecting ones.
  std::string sqlite_vfs;
  // Called on the committing thread after every commit, with the write-ahead log's size in
  // pages; keep it short. When set, the registry never checkpoints (copies the log into
  // the store file and syncs it) itself: SQLite does that inside the commit that takes the
  // log past 1000 pages, and that commit waits for it. RegistryPool sets it to hand the
  // checkpoints to a thread of its own.
  std::function<void(int wal_pages)> on_wal_commit;
};

}  // namespace flocke::storage
