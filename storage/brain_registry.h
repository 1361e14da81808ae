// The brain registry: brains, their immutable versions (like git commits over a tree of
// content-addressed chunks), and refs moved only by compare-and-swap with a ref log,
// rollback and undo (DESIGN.md "Versions, refs and sessions"); sessions(), jobs() and
// accounts() reach the session log, the job queue and the robots and users kept in the
// same file. One SQLite file in WAL mode with synchronous=FULL: whatever a call has
// acknowledged survives a power cut.
//
// Threads: a BrainRegistry, with its sessions(), jobs() and accounts(), is used by one
// thread at a time; a second thread calling in while the first is inside is refused with
// Error(kInvalidArgument). Open one registry per thread, or share a RegistryPool
// (registry_pool.h). Several registries and processes may use one file at once.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/brain_state.pb.h"
#include "proto/error.h"
#include "proto/names.h"
#include "storage/accounts.h"
#include "storage/job_queue.h"
#include "storage/registry_options.h"
#include "storage/session_log.h"

namespace flocke::storage {

enum class AuthorKind { kRobot, kJob, kUser, kImport };
std::string_view author_kind_name(AuthorKind kind);

struct Author {
  AuthorKind kind = AuthorKind::kUser;
  std::string name;
};

struct BrainInfo {
  std::string name;
  std::string body;                  // "freenove" | "go2" | any validated name
  std::string topology_preset;       // "freenove-560"
  std::string topology_fingerprint;  // 16 hex digits
  std::int64_t created_unix_ms = 0;
};

struct VersionInfo {
  // 64 hex digits: SHA-256 of the version's commit object (brain, content hash, parents,
  // author, session, message; never a clock).
  std::string id;
  std::string content_hash;  // SHA-256 of the manifest; empty for versions of schema-2 stores
  std::string brain;
  std::vector<std::string> parents;
  Author author;
  std::optional<std::int64_t> session;
  std::string message;
  std::uint64_t total_steps = 0;
  std::uint64_t session_count = 0;
  std::int64_t created_unix_ms = 0;
};

struct RefMove {
  std::string ref;
  std::string old_version;  // empty when the ref was created
  std::string new_version;
  std::string who;
  std::string why;
  std::int64_t at_unix_ms = 0;
};

struct PushOptions {
  // The version the pushed state grew from; it must be the current head. Empty: the
  // brain has no head yet (the first push).
  std::string parent;
  Author author;  // its name is checked as robot names are (is_valid_name)
  std::string message;
  std::optional<std::int64_t> session;
  // If set, a push that loses the race for head is kept under this ref instead of refused.
  std::string branch_on_conflict;
  // If set, the push moves this ref and never head, whatever head is: a run that must not
  // replace the brain's head (a fresh arm of an A/B experiment). The branch must be new or
  // at `parent`; else the push goes to branch_on_conflict, or is a conflict.
  std::string branch;
};

struct PushResult {
  VersionInfo version;
  // "head", or the branch it was kept under; empty when nothing moved: the content is the
  // parent's own (then `version` is the parent), or a retried push landed earlier and its
  // ref has moved on since.
  std::string ref;
  bool new_version = true;  // false for a retried push (or the parent's content again)
};

struct VerifyReport {
  std::int64_t chunks_checked = 0;
  std::int64_t versions_checked = 0;
  std::vector<std::string> problems;  // one line each: what is wrong, and which versions it breaks
  bool ok() const { return problems.empty(); }
};

struct StoreSize {
  std::int64_t chunks = 0;
  std::int64_t chunk_payload_bytes = 0;  // compressed chunk bytes, whole and delta
  std::int64_t versions = 0;
};

using flocke::kMaxNameLength;
inline constexpr std::size_t kVersionIdLength = 64;

struct TensorDiff {
  std::string name;
  std::uint64_t count = 0;    // values in the newer version
  std::uint64_t changed = 0;  // values that differ (all of them if the shapes differ)
  double mean_abs_delta = 0;  // over the changed values (numeric tensors of equal shape)
  double max_abs_delta = 0;
};

struct RetentionPolicy {
  // Unreachable versions younger than this are kept (a push may still be on its way).
  std::chrono::milliseconds min_age{std::chrono::hours(24 * 30)};
  // Versions the ref log names (before or after a move) stay, so undo keeps working: all
  // of them by default, or those of moves within this window.
  std::optional<std::chrono::milliseconds> ref_log_window;
};

struct RetentionReport {
  std::int64_t versions_removed = 0;
  std::int64_t chunks_removed = 0;
  std::int64_t bytes_freed = 0;  // compressed chunk bytes
};

// Names of brains, refs and robots, and refs as paths of names (proto/names.h: robots
// check theirs before a session, with the same rules).
using flocke::is_valid_name;
using flocke::is_valid_ref_name;
using flocke::kMaxRefLength;

class BrainRegistry {
 public:
  // Opens the store at `path`, creating it (and migrating an older schema) as needed.
  // A store written by a newer flocke is refused with Error(kSchema).
  explicit BrainRegistry(const std::filesystem::path& path, RegistryOptions options = {});
  ~BrainRegistry();
  BrainRegistry(BrainRegistry&&) noexcept;
  BrainRegistry& operator=(BrainRegistry&&) noexcept;

  static int schema_version();  // the schema this binary writes

  BrainInfo create_brain(std::string_view name, std::string_view body,
                         std::string_view topology_preset, std::uint64_t topology_fingerprint);
  BrainInfo brain(std::string_view name);
  std::vector<BrainInfo> brains();
  // Deletes a brain: its name is free again and nothing finds it by name; its versions,
  // sessions and frames stay in the file (history only grows). Refused (kConflict) while
  // it has a live session or a queued or running job.
  void delete_brain(std::string_view name);

  // Stores the state as a version of the brain (no ref moves). The same content, parents,
  // author, session and message are the same version (a retry stores nothing new); the
  // same content on other parents is a new one. Content equal to the first parent's
  // returns the parent. A state with unnamed, duplicate, mixed-type or non-finite tensors,
  // or one RegistryOptions::check_state refuses, is kInvalidArgument naming the tensor.
  VersionInfo commit(std::string_view brain, const proto::BrainState& state,
                     const std::vector<std::string>& parents, const Author& author,
                     std::string_view message, std::optional<std::int64_t> session = {});
  // commit() and a compare-and-swap of head from options.parent to the new version, in
  // one transaction.
  PushResult push(std::string_view brain, const proto::BrainState& state,
                  const PushOptions& options);

  proto::BrainState checkout(std::string_view version_id);
  VersionInfo version(std::string_view version_id);
  // All versions of a brain, newest first.
  std::vector<VersionInfo> versions(std::string_view brain);

  // A full id, a unique id prefix of 8+ digits, a ref name, or ref~N (N first parents back).
  std::string resolve(std::string_view brain, std::string_view spec);

  // Moves (or creates, when expected is empty) a ref iff it points to `expected`;
  // otherwise Error(kConflict) naming where it actually is.
  void move_ref(std::string_view brain, std::string_view ref, std::string_view expected,
                std::string_view new_version, std::string_view who, std::string_view why);
  std::optional<std::string> ref(std::string_view brain, std::string_view ref);
  std::vector<std::pair<std::string, std::string>> refs(std::string_view brain);
  // Moves a ref back to `target` (resolved as above); returns the version it now points to.
  std::string rollback(std::string_view brain, std::string_view ref, std::string_view target,
                       std::string_view who, std::string_view why);
  // Undoes the ref's last move (a rollback included): it goes back where it was before;
  // kNotFound naming the version if retention has removed it.
  std::string undo(std::string_view brain, std::string_view ref, std::string_view who);
  // The ref's moves, newest first; kNotFound for a ref the brain does not have.
  std::vector<RefMove> ref_log(std::string_view brain, std::string_view ref);

  // Per tensor: how many values differ between two versions, and by how much.
  std::vector<TensorDiff> diff(std::string_view from_version, std::string_view to_version);

  // Removes versions that no ref, ref-log entry (see the policy), session (live or not)
  // or job can reach and that are older than the policy's age, then every chunk no
  // remaining version needs.
  RetentionReport apply_retention(const RetentionPolicy& policy);

  // SQLite's quick_check, then every chunk and every version's manifest and tensors
  // against their hashes. verify_chunks() skips the versions (faster).
  VerifyReport verify();
  VerifyReport verify_chunks();
  StoreSize size();

  SessionLog& sessions();
  JobQueue& jobs();
  Accounts& accounts();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flocke::storage
