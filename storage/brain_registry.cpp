// The brain registry over SQLite: brains, versions, refs and the ref log.
#include "storage/brain_registry.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "storage/internal/lookups.h"
#include "storage/internal/manifest.h"
#include "storage/internal/registry_impl.h"
#include "storage/internal/schema.h"
#include "storage/internal/version_id.h"

namespace flocke::storage {
namespace {

bool is_hex(std::string_view s) {
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

std::string fingerprint_text(std::uint64_t fingerprint) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(fingerprint));
  return text;
}

AuthorKind author_kind_from(std::string_view name) {
  for (AuthorKind k :
       {AuthorKind::kRobot, AuthorKind::kJob, AuthorKind::kUser, AuthorKind::kImport}) {
    if (author_kind_name(k) == name) return k;
  }
  throw Error(ErrorKind::kCorrupt, "unknown author kind " + in_quotes(name));
}

std::vector<ChunkHash> hashes_from_blob(std::span<const std::uint8_t> blob) {
  if (blob.size() % sizeof(ChunkHash) != 0) {
    throw Error(ErrorKind::kCorrupt, "manifest hash list is misshapen");
  }
  std::vector<ChunkHash> hashes(blob.size() / sizeof(ChunkHash));
  for (std::size_t i = 0; i < hashes.size(); ++i) {
    std::copy_n(blob.begin() + static_cast<std::ptrdiff_t>(i * sizeof(ChunkHash)),
                sizeof(ChunkHash), hashes[i].begin());
  }
  return hashes;
}

std::vector<std::uint8_t> blob_from_hashes(const std::vector<ChunkHash>& hashes) {
  std::vector<std::uint8_t> blob;
  blob.reserve(hashes.size() * sizeof(ChunkHash));
  for (const ChunkHash& h : hashes) blob.insert(blob.end(), h.begin(), h.end());
  return blob;
}

Error invalid(const std::string& message) { return Error(ErrorKind::kInvalidArgument, message); }

// A tensor name appears in messages and logs: printable ASCII without spaces.
bool is_printable_name(std::string_view name) {
  for (char c : name) {
    if (c <= ' ' || c > '~') return false;
  }
  return true;
}

void require_version_id(std::string_view id) {
  if (id.size() != kVersionIdLength || !is_hex(id)) {
    throw invalid(in_quotes(id.substr(0, 80)) + " is not a version id (64 hex digits)");
  }
}

}  // namespace

std::int64_t system_clock_unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string_view author_kind_name(AuthorKind kind) {
  switch (kind) {
    case AuthorKind::kRobot: return "robot";
    case AuthorKind::kJob: return "job";
    case AuthorKind::kUser: return "user";
    case AuthorKind::kImport: return "import";
  }
  return "?";
}

namespace {
RegistryOptions with_clock(RegistryOptions options) {
  if (!options.clock) options.clock = system_clock_unix_ms;
  return options;
}
}  // namespace

BrainRegistry::Impl::Impl(const std::filesystem::path& path, RegistryOptions opts)
    : options(with_clock(std::move(opts))),
      db(path, true, options.sqlite_vfs),
      chunks(db),
      sessions(db, options.clock, options.limits),
      jobs(db, options.clock, options.limits),
      accounts(db, options.clock) {
  const auto use = db.use();
  if (options.on_wal_commit) db.on_wal_commit(options.on_wal_commit);
  migrate(db);
}

std::int64_t BrainRegistry::Impl::brain_id(std::string_view name) {
  require_name("brain", name);
  return brain_id_by_name(db, name);
}

std::optional<std::string> BrainRegistry::Impl::ref_target(std::int64_t brain,
                                                           std::string_view ref) {
  auto q = db.cached("SELECT version_id FROM refs WHERE brain_id = ? AND name = ?");
  q->bind(1, brain).bind(2, ref);
  if (!q->step()) return std::nullopt;
  return q->column_text(0);
}

std::string BrainRegistry::Impl::first_parent(std::string_view id) {
  auto q = db.cached("SELECT parent_id FROM version_parents WHERE version_id = ? AND position = 0");
  q->bind(1, id);
  return q->step() ? q->column_text(0) : std::string();
}

VersionInfo BrainRegistry::Impl::version_info(std::string_view id) {
  auto q = db.prepare(
      "SELECT v.id, coalesce(b.name_in_ids, b.name), v.author_kind, v.author_name, v.session_id, "
      "v.message, v.total_steps, "
      "v.session_count, v.created_ms, coalesce(v.content_hash, '') FROM versions v JOIN brains b "
      "ON b.id = v.brain_id WHERE v.id = ?");
  q.bind(1, id);
  if (!q.step()) throw Error(ErrorKind::kNotFound, "no version " + std::string(id));
  VersionInfo v;
  v.id = q.column_text(0);
  v.brain = q.column_text(1);
  v.author = Author{author_kind_from(q.column_text(2)), q.column_text(3)};
  if (!q.column_is_null(4)) v.session = q.column_int(4);
  v.message = q.column_text(5);
  v.total_steps = static_cast<std::uint64_t>(q.column_int(6));
  v.session_count = static_cast<std::uint64_t>(q.column_int(7));
  v.created_unix_ms = q.column_int(8);
  v.content_hash = q.column_text(9);
  auto p =
      db.prepare("SELECT parent_id FROM version_parents WHERE version_id = ? ORDER BY position");
  p.bind(1, id);
  while (p.step()) v.parents.push_back(p.column_text(0));
  return v;
}

VersionContent BrainRegistry::Impl::load_content(std::string_view id) {
  std::vector<ChunkHash> pieces;
  IdScheme scheme;
  {
    auto q = db.cached("SELECT manifest, id_scheme FROM versions WHERE id = ?");
    q->bind(1, id);
    if (!q->step()) throw Error(ErrorKind::kNotFound, "no version " + std::string(id));
    pieces = hashes_from_blob(q->column_blob_view(0));
    scheme = static_cast<IdScheme>(q->column_int(1));
  }
  const VersionInfo info = version_info(id);
  try {
    VersionContent content = load_manifest_pieces(chunks, std::move(pieces));
    const std::string expected =
        scheme == IdScheme::kBrainAndManifest
            ? brain_and_manifest_version_id(info.brain, content.manifest_bytes)
            : commit_version_id({info.brain, content.content_hash, info.parents, info.author,
                                 info.session, info.message});
    if (expected != id ||
        (scheme == IdScheme::kCommitObject && info.content_hash != content.content_hash)) {
      throw Error(ErrorKind::kCorrupt, "its content or history does not match its id");
    }
    return content;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kCorrupt && e.kind() != ErrorKind::kNotFound) throw;
    throw Error(ErrorKind::kCorrupt, "version " + std::string(id) + " of brain " +
                                         in_quotes(info.brain) + ": " + e.what());
  }
}

void BrainRegistry::Impl::move_ref_locked(std::int64_t brain, std::string_view brain_name,
                                          std::string_view ref, std::string_view expected,
                                          std::string_view target, std::string_view who,
                                          std::string_view why) {
  require_ref_name("ref", ref);
  require_version_of(db, brain, brain_name, target);
  if (who.size() > options.limits.max_message_bytes ||
      why.size() > options.limits.max_message_bytes) {
    throw Error(ErrorKind::kTooLarge, "a ref move's who or why is over " +
                                          std::to_string(options.limits.max_message_bytes) +
                                          " bytes");
  }
  const auto current = ref_target(brain, ref);
  if (current.value_or("") != expected) {
    throw Error(ErrorKind::kConflict,
                "ref " + in_quotes(ref) + " of brain " + in_quotes(brain_name) + " is at " +
                    (current ? *current : std::string("nothing")) + ", not at " +
                    (expected.empty() ? std::string("nothing") : std::string(expected)) +
                    " as the writer expected");
  }
  if (current) {
    auto u = db.cached("UPDATE refs SET version_id = ? WHERE brain_id = ? AND name = ?");
    u->bind(1, target).bind(2, brain).bind(3, ref).run();
  } else {
    auto i = db.cached("INSERT INTO refs (brain_id, name, version_id) VALUES (?, ?, ?)");
    i->bind(1, brain).bind(2, ref).bind(3, target).run();
  }
  auto log = db.cached(
      "INSERT INTO ref_log (brain_id, ref, old_version, new_version, who, why, at_ms) VALUES (?, "
      "?, "
      "?, ?, ?, ?, ?)");
  log->bind(1, brain).bind(2, ref);
  if (current) {
    log->bind(3, *current);
  } else {
    log->bind_null(3);
  }
  log->bind(4, target).bind(5, who).bind(6, why).bind(7, now()).run();
}

void BrainRegistry::Impl::check_state(const proto::BrainState& state) {
  if (state.ByteSizeLong() > options.limits.max_state_bytes) {
    throw Error(ErrorKind::kTooLarge, "state of " + std::to_string(state.ByteSizeLong()) +
                                          " bytes is over the registry's limit of " +
                                          std::to_string(options.limits.max_state_bytes));
  }
  if (state.tensors_size() == 0) throw invalid("state has no tensors");
  std::unordered_set<std::string_view> names;
  for (int i = 0; i < state.tensors_size(); ++i) {
    const proto::Tensor& t = state.tensors(i);
    const std::string_view name = t.name();
    if (name.empty()) throw invalid("tensor " + std::to_string(i) + " has no name");
    if (name.size() > options.limits.max_tensor_name_bytes) {
      throw Error(ErrorKind::kTooLarge,
                  "tensor " + std::to_string(i) + " has a name of " + std::to_string(name.size()) +
                      " bytes ('" + std::string(name.substr(0, 40)) + "...'), over the limit of " +
                      std::to_string(options.limits.max_tensor_name_bytes));
    }
    if (!is_printable_name(name)) {
      throw invalid("tensor " + std::to_string(i) +
                    " has a name with spaces or control characters");
    }
    if (!names.insert(name).second) throw invalid("tensor " + in_quotes(name) + " appears twice");
    tensor_type(t);  // one value type
    for (int k = 0; k < t.floats_size(); ++k) {
      if (!std::isfinite(t.floats(k))) {
        throw invalid("tensor " + in_quotes(name) + " holds a non-finite value at index " +
                      std::to_string(k) + " (a brain's values are finite)");
      }
    }
  }
  if (!options.check_state) return;
  try {
    options.check_state(state);
  } catch (const Error& e) {
    throw Error(e.kind(), std::string("state refused: ") + e.what());
  } catch (const std::exception& e) {
    throw invalid(std::string("state refused: ") + e.what());
  }
}

std::pair<VersionInfo, bool> BrainRegistry::Impl::commit_locked(
    std::string_view brain_name, const proto::BrainState& state,
    const std::vector<std::string>& parents, const Author& author, std::string_view message,
    std::optional<std::int64_t> session) {
  const std::int64_t brain = brain_id(brain_name);
  {
    auto q = db.cached("SELECT topology_fingerprint FROM brains WHERE id = ?");
    q->bind(1, brain);
    q->step();
    if (q->column_text(0) != fingerprint_text(state.topology_fingerprint())) {
      throw invalid("state of topology " + state.topology_preset() + " (fingerprint " +
                    fingerprint_text(state.topology_fingerprint()) + ") does not fit brain " +
                    in_quotes(brain_name) + " (fingerprint " + q->column_text(0) + ")");
    }
  }
  require_name("author", author.name);
  if (message.size() > options.limits.max_message_bytes) {
    throw Error(ErrorKind::kTooLarge, "a version message of " + std::to_string(message.size()) +
                                          " bytes is over the limit of " +
                                          std::to_string(options.limits.max_message_bytes));
  }
  if (session) {
    auto q = db.cached("SELECT 1 FROM sessions WHERE id = ? AND brain_id = ?");
    q->bind(1, *session).bind(2, brain);
    if (!q->step()) {
      throw Error(ErrorKind::kNotFound,
                  "brain " + in_quotes(brain_name) + " has no session " + std::to_string(*session));
    }
  }
  check_state(state);
  for (const std::string& p : parents) {
    require_version_id(p);
    require_version_of(db, brain, brain_name, p);
  }

  // The first parent's pieces are the delta bases.
  std::optional<VersionContent> parent;
  if (!parents.empty()) parent = load_content(parents.front());
  const VersionContent content =
      store_content(chunks, state, parent ? &*parent : nullptr, stream_buffer);
  if (parent && parent->content_hash == content.content_hash) {
    return {version_info(parents.front()), false};
  }
  const std::string id =
      commit_version_id({brain_name, content.content_hash, parents, author, session, message});
  {
    auto q = db.cached("SELECT 1 FROM versions WHERE id = ?");
    q->bind(1, id);
    if (q->step()) return {version_info(id), false};  // a retry
  }
  VersionInfo info{id,
                   content.content_hash,
                   std::string(brain_name),
                   parents,
                   author,
                   session,
                   std::string(message),
                   state.counters().total_steps(),
                   state.counters().session_count(),
                   now()};
  auto insert = db.cached(
      "INSERT INTO versions (id, brain_id, manifest, manifest_size, author_kind, author_name, "
      "session_id, message, total_steps, session_count, created_ms, content_hash, id_scheme) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert->bind(1, id).bind(2, brain).bind_blob(3, blob_from_hashes(content.manifest_chunks));
  insert->bind(4, static_cast<std::int64_t>(content.manifest_bytes.size()));
  insert->bind(5, author_kind_name(author.kind)).bind(6, author.name);
  if (session) {
    insert->bind(7, *session);
  } else {
    insert->bind_null(7);
  }
  insert->bind(8, message).bind(9, static_cast<std::int64_t>(info.total_steps));
  insert->bind(10, static_cast<std::int64_t>(info.session_count)).bind(11, info.created_unix_ms);
  insert->bind(12, content.content_hash)
      .bind(13, static_cast<std::int64_t>(IdScheme::kCommitObject));
  insert->run();
  for (std::size_t i = 0; i < parents.size(); ++i) {
    auto p =
        db.cached("INSERT INTO version_parents (version_id, position, parent_id) VALUES (?, ?, ?)");
    p->bind(1, id).bind(2, static_cast<std::int64_t>(i)).bind(3, parents[i]).run();
  }
  return {info, true};
}

BrainRegistry::BrainRegistry(const std::filesystem::path& path, RegistryOptions options)
    : impl_(std::make_unique<Impl>(path, std::move(options))) {}
BrainRegistry::~BrainRegistry() = default;
BrainRegistry::BrainRegistry(BrainRegistry&&) noexcept = default;
BrainRegistry& BrainRegistry::operator=(BrainRegistry&&) noexcept = default;

int BrainRegistry::schema_version() { return kSchemaVersion; }

BrainInfo BrainRegistry::create_brain(std::string_view name, std::string_view body,
                                      std::string_view topology_preset,
                                      std::uint64_t topology_fingerprint) {
  const auto use = impl_->db.use();
  require_name("brain", name);
  require_name("body", body);
  require_name("topology preset", topology_preset);
  WriteTransaction tx(impl_->db);
  auto exists = impl_->db.prepare("SELECT 1 FROM brains WHERE name = ?");
  exists.bind(1, name);
  if (exists.step()) {
    throw Error(ErrorKind::kConflict, "a brain named " + in_quotes(name) + " already exists");
  }
  BrainInfo info{std::string(name), std::string(body), std::string(topology_preset),
                 fingerprint_text(topology_fingerprint), impl_->now()};
  auto q = impl_->db.prepare(
      "INSERT INTO brains (name, body, topology_preset, topology_fingerprint, created_ms) VALUES "
      "(?, "
      "?, ?, ?, ?)");
  q.bind(1, info.name)
      .bind(2, info.body)
      .bind(3, info.topology_preset)
      .bind(4, info.topology_fingerprint);
  q.bind(5, info.created_unix_ms).run();
  tx.commit();
  return info;
}

namespace {
constexpr const char* kBrainColumns =
    "SELECT name, body, topology_preset, topology_fingerprint, created_ms FROM brains ";
BrainInfo read_brain(Statement& q) {
  return BrainInfo{q.column_text(0), q.column_text(1), q.column_text(2), q.column_text(3),
                   q.column_int(4)};
}
}  // namespace

BrainInfo BrainRegistry::brain(std::string_view name) {
  const auto use = impl_->db.use();
  require_name("brain", name);
  auto q = impl_->db.prepare(std::string(kBrainColumns) + "WHERE name = ?");
  q.bind(1, name);
  if (!q.step()) throw Error(ErrorKind::kNotFound, "no brain named " + in_quotes(name));
  return read_brain(q);
}

std::vector<BrainInfo> BrainRegistry::brains() {
  const auto use = impl_->db.use();
  auto q = impl_->db.prepare(std::string(kBrainColumns) + "WHERE deleted_ms IS NULL ORDER BY name");
  std::vector<BrainInfo> out;
  while (q.step()) out.push_back(read_brain(q));
  return out;
}

void BrainRegistry::delete_brain(std::string_view name) {
  Database& db = impl_->db;
  const auto use = db.use();
  require_name("brain", name);
  WriteTransaction tx(db);
  const std::int64_t id = brain_id_by_name(db, name);
  auto busy = db.prepare(
      "SELECT (SELECT count(*) FROM sessions WHERE brain_id = ?1 AND status = 'live'), "
      "(SELECT count(*) FROM jobs WHERE brain_id = ?1 AND status IN ('queued', 'running'))");
  busy.bind(1, id);
  busy.step();
  if (busy.column_int(0) > 0 || busy.column_int(1) > 0) {
    throw Error(ErrorKind::kConflict,
                "brain " + in_quotes(name) + " has " + std::to_string(busy.column_int(0)) +
                    " live sessions and " + std::to_string(busy.column_int(1)) +
                    " queued or running jobs: end or cancel them first");
  }
  // '~' is not allowed in names, so the new name can never be looked up or taken.
  auto q = db.prepare(
      "UPDATE brains SET name_in_ids = name, name = name || '~deleted-' || id, deleted_ms = ? "
      "WHERE id = ?");
  q.bind(1, impl_->now()).bind(2, id).run();
  auto g = db.prepare("DELETE FROM grants WHERE brain_id = ?");
  g.bind(1, id).run();
  tx.commit();
}

VersionInfo BrainRegistry::commit(std::string_view brain, const proto::BrainState& state,
                                  const std::vector<std::string>& parents, const Author& author,
                                  std::string_view message, std::optional<std::int64_t> session) {
  const auto use = impl_->db.use();
  WriteTransaction tx(impl_->db);
  auto [info, created] = impl_->commit_locked(brain, state, parents, author, message, session);
  tx.commit();
  return info;
}

PushResult BrainRegistry::push(std::string_view brain, const proto::BrainState& state,
                               const PushOptions& options) {
  const auto use = impl_->db.use();
  if (!options.branch_on_conflict.empty()) require_ref_name("branch", options.branch_on_conflict);
  if (!options.branch.empty()) {
    require_ref_name("branch", options.branch);
    if (options.branch == "head")
      throw invalid("push to head by leaving the branch empty, not by naming it");
  }
  WriteTransaction tx(impl_->db);
  std::vector<std::string> parents;
  if (!options.parent.empty()) parents.push_back(options.parent);
  auto [info, created] =
      impl_->commit_locked(brain, state, parents, options.author, options.message, options.session);
  const std::int64_t id = impl_->brain_id(brain);
  PushResult result{info, "head", created};
  const std::string why =
      options.message.empty() ? std::string("push") : "push: " + options.message;
  // A push that lost its ref's race, kept under branch_on_conflict. (A named copy of the id:
  // clang before 16 cannot capture a structured binding.)
  const std::string pushed_id = info.id;
  const auto keep_aside = [&] {
    const auto kept = impl_->ref_target(id, options.branch_on_conflict);
    impl_->move_ref_locked(id, brain, options.branch_on_conflict, kept.value_or(""), pushed_id,
                           options.author.name, why);
    result.ref = options.branch_on_conflict;
  };
  if (!options.branch.empty()) {
    // A named branch moves like head does: from the push's parent (or from nothing, a new
    // branch) and never over another writer's push; a retry finds it there already.
    const auto target = impl_->ref_target(id, options.branch);
    if (target.value_or("") != info.id) {
      if (target && *target != options.parent) {
        if (options.branch_on_conflict.empty()) {
          throw Error(ErrorKind::kConflict,
                      "push to branch " + in_quotes(options.branch) + " of brain " +
                          in_quotes(brain) + " refused: it is at " + *target +
                          ", the push was based on " +
                          (options.parent.empty() ? std::string("nothing") : options.parent));
        }
        keep_aside();
        tx.commit();
        return result;
      }
      impl_->move_ref_locked(id, brain, options.branch, target.value_or(""), info.id,
                             options.author.name, why);
    }
    result.ref = options.branch;
    tx.commit();
    return result;
  }
  if (!created && info.id == options.parent) {
    result.ref.clear();  // the parent's content again: nothing to store, nothing to move
    tx.commit();
    return result;
  }
  const auto head = impl_->ref_target(id, "head");
  // A retry of a push that landed (the ref log names its move) is acknowledged again,
  // unless head is back at the parent (a rollback or undo since): then it moves again.
  std::optional<std::string> landed_on;
  if (!created && head.value_or("") != options.parent) {
    auto q = impl_->db.prepare(
        "SELECT ref FROM ref_log WHERE brain_id = ? AND new_version = ? AND ref IN ('head', ?) "
        "ORDER BY id DESC LIMIT 1");
    q.bind(1, id).bind(2, info.id).bind(3, options.branch_on_conflict);
    if (q.step()) landed_on = q.column_text(0);
  }
  if (head.value_or("") == options.parent) {
    impl_->move_ref_locked(id, brain, "head", options.parent, info.id, options.author.name, why);
  } else if (landed_on) {
    // The ref it landed on, while it still names it; empty once that ref has moved on.
    result.ref = impl_->ref_target(id, *landed_on) == info.id ? *landed_on : std::string();
  } else if (!options.branch_on_conflict.empty()) {
    keep_aside();
  } else {
    throw Error(ErrorKind::kConflict,
                "push to brain " + in_quotes(brain) + " refused: head is at " +
                    head.value_or("nothing") + ", the push was based on " +
                    (options.parent.empty() ? std::string("nothing") : options.parent) +
                    " (pull the head and merge, or push to a branch)");
  }
  tx.commit();
  return result;
}

proto::BrainState BrainRegistry::checkout(std::string_view version_id) {
  const auto use = impl_->db.use();
  require_version_id(version_id);
  ReadTransaction snapshot(impl_->db);
  const VersionContent content = impl_->load_content(version_id);
  try {
    return load_state(impl_->chunks, content.manifest);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kCorrupt) throw;
    throw Error(ErrorKind::kCorrupt, "version " + std::string(version_id) + ": " + e.what());
  }
}

VersionInfo BrainRegistry::version(std::string_view version_id) {
  const auto use = impl_->db.use();
  require_version_id(version_id);
  return impl_->version_info(version_id);
}

std::vector<VersionInfo> BrainRegistry::versions(std::string_view brain) {
  const auto use = impl_->db.use();
  const std::int64_t id = impl_->brain_id(brain);
  auto q = impl_->db.prepare(
      "SELECT id FROM versions WHERE brain_id = ? ORDER BY created_ms DESC, rowid DESC");
  q.bind(1, id);
  std::vector<std::string> ids;
  while (q.step()) ids.push_back(q.column_text(0));
  std::vector<VersionInfo> out;
  for (const auto& v : ids) out.push_back(impl_->version_info(v));
  return out;
}

std::string BrainRegistry::resolve(std::string_view brain, std::string_view spec) {
  const auto use = impl_->db.use();
  const std::int64_t id = impl_->brain_id(brain);
  std::string_view base = spec;
  std::uint64_t back = 0;
  if (const auto tilde = spec.find('~'); tilde != std::string_view::npos) {
    base = spec.substr(0, tilde);
    const std::string_view n = spec.substr(tilde + 1);
    const auto [end, error] = std::from_chars(n.data(), n.data() + n.size(), back);
    if (n.empty() || error != std::errc() || end != n.data() + n.size()) {
      throw invalid(in_quotes(spec.substr(0, 80)) + ": after '~' comes a number of versions back");
    }
  }
  std::string version;
  if (const auto r = is_valid_ref_name(base) ? impl_->ref_target(id, base) : std::nullopt) {
    version = *r;
  } else if (base.size() >= 8 && base.size() <= kVersionIdLength && is_hex(base)) {
    auto q = impl_->db.prepare(
        "SELECT id FROM versions WHERE brain_id = ? AND substr(id, 1, ?) = ? LIMIT 2");
    q.bind(1, id).bind(2, static_cast<std::int64_t>(base.size())).bind(3, base);
    if (!q.step()) {
      throw Error(ErrorKind::kNotFound,
                  "brain " + in_quotes(brain) + " has no version " + std::string(base));
    }
    version = q.column_text(0);
    if (q.step()) throw invalid(in_quotes(base) + " names more than one version: give more digits");
  } else {
    throw Error(ErrorKind::kNotFound, "brain " + in_quotes(brain) + " has no ref or version " +
                                          in_quotes(base.substr(0, 80)));
  }
  for (std::uint64_t i = 0; i < back; ++i) {
    const std::string parent = impl_->first_parent(version);
    if (parent.empty()) {
      throw Error(ErrorKind::kNotFound, in_quotes(spec) + ": the history of brain " +
                                            in_quotes(brain) + " is only " + std::to_string(i) +
                                            " versions deep");
    }
    version = parent;
  }
  return version;
}

void BrainRegistry::move_ref(std::string_view brain, std::string_view ref,
                             std::string_view expected, std::string_view new_version,
                             std::string_view who, std::string_view why) {
  const auto use = impl_->db.use();
  WriteTransaction tx(impl_->db);
  impl_->move_ref_locked(impl_->brain_id(brain), brain, ref, expected, new_version, who, why);
  tx.commit();
}

std::optional<std::string> BrainRegistry::ref(std::string_view brain, std::string_view ref) {
  const auto use = impl_->db.use();
  require_ref_name("ref", ref);
  return impl_->ref_target(impl_->brain_id(brain), ref);
}

std::vector<std::pair<std::string, std::string>> BrainRegistry::refs(std::string_view brain) {
  const auto use = impl_->db.use();
  auto q = impl_->db.prepare("SELECT name, version_id FROM refs WHERE brain_id = ? ORDER BY name");
  q.bind(1, impl_->brain_id(brain));
  std::vector<std::pair<std::string, std::string>> out;
  while (q.step()) out.emplace_back(q.column_text(0), q.column_text(1));
  return out;
}

std::string BrainRegistry::rollback(std::string_view brain, std::string_view ref,
                                    std::string_view target, std::string_view who,
                                    std::string_view why) {
  const auto use = impl_->db.use();
  WriteTransaction tx(impl_->db);
  const std::int64_t id = impl_->brain_id(brain);
  require_ref_name("ref", ref);
  const auto current = impl_->ref_target(id, ref);
  if (!current) {
    throw Error(ErrorKind::kNotFound,
                "brain " + in_quotes(brain) + " has no ref " + in_quotes(ref));
  }
  const std::string to = resolve(brain, target);
  impl_->move_ref_locked(
      id, brain, ref, *current, to, who,
      "rollback to " + std::string(target) + (why.empty() ? "" : ": " + std::string(why)));
  tx.commit();
  return to;
}

std::string BrainRegistry::undo(std::string_view brain, std::string_view ref,
                                std::string_view who) {
  const auto use = impl_->db.use();
  WriteTransaction tx(impl_->db);
  const std::int64_t id = impl_->brain_id(brain);
  require_ref_name("ref", ref);
  auto q = impl_->db.prepare(
      "SELECT old_version, new_version FROM ref_log WHERE brain_id = ? AND ref = ? ORDER BY id "
      "DESC "
      "LIMIT 1");
  q.bind(1, id).bind(2, ref);
  if (!q.step()) {
    throw Error(ErrorKind::kNotFound,
                "ref " + in_quotes(ref) + " of brain " + in_quotes(brain) + " has never moved");
  }
  if (q.column_is_null(0)) {
    throw invalid("the last move of ref " + in_quotes(ref) + " created it: nothing to go back to");
  }
  const std::string old_version = q.column_text(0);
  const std::string new_version = q.column_text(1);
  auto exists = impl_->db.prepare("SELECT 1 FROM versions WHERE id = ?");
  exists.bind(1, old_version);
  if (!exists.step()) {
    throw Error(ErrorKind::kNotFound, "cannot undo the last move of ref " + in_quotes(ref) +
                                          " of brain " + in_quotes(brain) + ": version " +
                                          old_version +
                                          ", where it was before, has been removed by retention");
  }
  impl_->move_ref_locked(id, brain, ref, new_version, old_version, who,
                         "undo: back to " + old_version);
  tx.commit();
  return old_version;
}

std::vector<RefMove> BrainRegistry::ref_log(std::string_view brain, std::string_view ref) {
  const auto use = impl_->db.use();
  require_ref_name("ref", ref);
  auto q = impl_->db.prepare(
      "SELECT ref, coalesce(old_version, ''), new_version, who, why, at_ms FROM ref_log WHERE "
      "brain_id = ? AND ref = ? ORDER BY id DESC");
  q.bind(1, impl_->brain_id(brain)).bind(2, ref);
  std::vector<RefMove> out;
  while (q.step()) {
    out.push_back(RefMove{q.column_text(0), q.column_text(1), q.column_text(2), q.column_text(3),
                          q.column_text(4), q.column_int(5)});
  }
  if (out.empty() && !this->ref(brain, ref)) {
    throw Error(ErrorKind::kNotFound,
                "brain " + in_quotes(brain) + " has no ref " + in_quotes(ref));
  }
  return out;
}

SessionLog& BrainRegistry::sessions() { return impl_->sessions; }
JobQueue& BrainRegistry::jobs() { return impl_->jobs; }
Accounts& BrainRegistry::accounts() { return impl_->accounts; }

}  // namespace flocke::storage
