// The registry's state behind BrainRegistry: the connection, the chunk store, the session
// log, job queue and accounts on the same connection, the options, and the lookups the
// public calls share. brain_registry.cpp implements it; registry_maintenance.cpp
// (retention, verify, diff) uses it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "storage/brain_registry.h"
#include "storage/internal/chunk_store.h"
#include "storage/internal/database.h"
#include "storage/internal/version_content.h"

namespace flocke::storage {

struct BrainRegistry::Impl {
  Impl(const std::filesystem::path& path, RegistryOptions options);

  RegistryOptions options;  // with the clock set
  Database db;
  ChunkStore chunks;
  SessionLog sessions;
  JobQueue jobs;
  Accounts accounts;
  std::vector<std::uint8_t> stream_buffer;  // a push's tensor bytes, kept between pushes

  std::int64_t now() { return options.clock(); }
  std::int64_t brain_id(std::string_view name);
  std::optional<std::string> ref_target(std::int64_t brain, std::string_view ref);
  std::string first_parent(std::string_view id);
  VersionInfo version_info(std::string_view id);
  // The version's content, verified: its pieces against their hashes, its id against its
  // commit object (or, for schema-2 versions, against the brain and manifest).
  VersionContent load_content(std::string_view id);

  // Inside a write transaction.
  void move_ref_locked(std::int64_t brain, std::string_view brain_name, std::string_view ref,
                       std::string_view expected, std::string_view target, std::string_view who,
                       std::string_view why);
  // Inside a write transaction: the version, and whether it is new.
  std::pair<VersionInfo, bool> commit_locked(std::string_view brain_name,
                                             const proto::BrainState& state,
                                             const std::vector<std::string>& parents,
                                             const Author& author, std::string_view message,
                                             std::optional<std::int64_t> session);

 private:
  // What every stored state must be, then options.check_state.
  void check_state(const proto::BrainState& state);
};

// 'text', for messages.
inline std::string in_quotes(std::string_view s) {
  std::string out;  // appended, not "'" + s + "'", which GCC 12 misreads (-Wrestrict)
  out.reserve(s.size() + 2);
  out += '\'';
  out += s;
  out += '\'';
  return out;
}

}  // namespace flocke::storage
