// The brain registry over SQLite: brains, versions, refs, the ref log.
#include "storage/brain_registry.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "storage/chunk_store.h"
#include "storage/database.h"
#include "storage/lookups.h"
#include "storage/manifest.h"
#include "storage/schema.h"

namespace flocke::storage {
namespace {

std::string in_quotes(std::string_view s) { return "'" + std::string(s) + "'"; }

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
  throw StorageError(StorageErrorKind::kCorrupt, "unknown author kind " + in_quotes(name));
}

// Cuts bytes into kChunkBytes pieces and stores each, delta'd against the same piece of
// the base list where there is one.
// An empty tensor is one empty piece.
std::vector<ChunkHash> put_chunked(ChunkStore& chunks, std::span<const std::uint8_t> bytes,
                                   const std::vector<ChunkHash>* base) {
  const std::size_t pieces =
      std::max<std::size_t>(1, (bytes.size() + kChunkBytes - 1) / kChunkBytes);
  std::vector<ChunkHash> hashes;
  hashes.reserve(pieces);
  for (std::size_t i = 0; i < pieces; ++i) {
    const std::size_t at = i * kChunkBytes;
    const auto piece = bytes.subspan(at, std::min(kChunkBytes, bytes.size() - at));
    const ChunkHash* b = base && i < base->size() ? &(*base)[i] : nullptr;
    hashes.push_back(chunks.put(piece, b));
  }
  return hashes;
}

std::vector<ChunkHash> hashes_from_blob(std::span<const std::uint8_t> blob) {
  if (blob.size() % sizeof(ChunkHash) != 0)
    throw StorageError(StorageErrorKind::kCorrupt, "manifest hash list is misshapen");
  std::vector<ChunkHash> hashes(blob.size() / sizeof(ChunkHash));
  for (std::size_t i = 0; i < hashes.size(); ++i) {
    std::copy_n(blob.begin() + static_cast<std::ptrdiff_t>(i * sizeof(ChunkHash)),
                sizeof(ChunkHash), hashes[i].begin());
  }
  return hashes;
}

}  // namespace

std::string_view author_kind_name(AuthorKind kind) {
  switch (kind) {
    case AuthorKind::kRobot: return "robot";
    case AuthorKind::kJob: return "job";
    case AuthorKind::kUser: return "user";
    case AuthorKind::kImport: return "import";
  }
  return "?";
}

bool is_valid_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (!alnum && (i == 0 || (c != '.' && c != '_' && c != '-'))) return false;
  }
  return true;
}

struct BrainRegistry::Impl {
  Impl(const std::filesystem::path& path, RegistryLimits limits)
      : db(path, true), chunks(db), limits(limits), sessions(db), jobs(db), accounts(db) {
    migrate(db);
  }

  Database db;
  ChunkStore chunks;
  RegistryLimits limits;
  SessionLog sessions;
  JobQueue jobs;
  Accounts accounts;

  std::int64_t brain_id(std::string_view name) {
    require_name("brain", name);
    return brain_id_by_name(db, name);
  }

  BrainInfo brain_info(Statement& q) {
    return BrainInfo{q.column_text(0), q.column_text(1), q.column_text(2), q.column_text(3),
                     q.column_int(4)};
  }

  // The manifest of a version (verified against the id), and its chunk list.
  struct StoredManifest {
    Manifest manifest;
    std::vector<ChunkHash> chunk_list;
  };
  StoredManifest load_manifest(std::string_view id) {
    auto q = db.cached(
        "SELECT v.manifest, b.name FROM versions v JOIN brains b ON b.id = v.brain_id WHERE v.id = "
        "?");
    q->bind(1, id);
    if (!q->step())
      throw StorageError(StorageErrorKind::kNotFound, "no version " + std::string(id));
    StoredManifest stored;
    const std::string brain = q->column_text(1);
    std::vector<std::uint8_t> bytes;
    try {
      stored.chunk_list = hashes_from_blob(q->column_blob_view(0));
      for (const ChunkHash& h : stored.chunk_list) chunks.get(h, bytes);
      if (version_id(brain, bytes) != id)
        throw StorageError(StorageErrorKind::kCorrupt, "manifest does not match the id");
      stored.manifest = decode_manifest(bytes);
    } catch (const StorageError& e) {
      if (e.kind() != StorageErrorKind::kCorrupt && e.kind() != StorageErrorKind::kNotFound) throw;
      throw StorageError(StorageErrorKind::kCorrupt, "version " + std::string(id) + " of brain " +
                                                         in_quotes(brain) + ": " + e.what());
    }
    return stored;
  }

  static std::string version_id(std::string_view brain, std::span<const std::uint8_t> manifest) {
    std::vector<std::uint8_t> content(brain.begin(), brain.end());
    content.push_back('\n');
    content.insert(content.end(), manifest.begin(), manifest.end());
    return to_hex(sha256(content));
  }

  std::optional<std::string> ref_target(std::int64_t brain, std::string_view ref) {
    auto q = db.prepare("SELECT version_id FROM refs WHERE brain_id = ? AND name = ?");
    q.bind(1, brain).bind(2, ref);
    if (!q.step()) return std::nullopt;
    return q.column_text(0);
  }

  std::string first_parent(std::string_view id) {
    auto q =
        db.prepare("SELECT parent_id FROM version_parents WHERE version_id = ? AND position = 0");
    q.bind(1, id);
    return q.step() ? q.column_text(0) : std::string();
  }

  // Inside a write transaction.
  void move_ref_locked(std::int64_t brain, std::string_view brain_name, std::string_view ref,
                       std::string_view expected, std::string_view target, std::string_view who,
                       std::string_view why) {
    require_name("ref", ref);
    require_version_of(db, brain, brain_name, target);
    const auto current = ref_target(brain, ref);
    if (current.value_or("") != expected) {
      throw StorageError(StorageErrorKind::kConflict,
                         "ref " + in_quotes(ref) + " of brain " + in_quotes(brain_name) +
                             " is at " + (current ? *current : std::string("nothing")) +
                             ", not at " +
                             (expected.empty() ? std::string("nothing") : std::string(expected)) +
                             " as the writer expected");
    }
    if (current) {
      auto u = db.prepare("UPDATE refs SET version_id = ? WHERE brain_id = ? AND name = ?");
      u.bind(1, target).bind(2, brain).bind(3, ref).run();
    } else {
      auto i = db.prepare("INSERT INTO refs (brain_id, name, version_id) VALUES (?, ?, ?)");
      i.bind(1, brain).bind(2, ref).bind(3, target).run();
    }
    auto log = db.prepare(
        "INSERT INTO ref_log (brain_id, ref, old_version, new_version, who, why, at_ms) VALUES (?, "
        "?, ?, ?, ?, ?, ?)");
    log.bind(1, brain).bind(2, ref);
    if (current) {
      log.bind(3, *current);
    } else {
      log.bind_null(3);
    }
    log.bind(4, target).bind(5, who).bind(6, why).bind(7, now_unix_ms()).run();
  }

  // Inside a write transaction. Returns the id and whether the content was new.
  std::pair<VersionInfo, bool> commit_locked(std::string_view brain_name,
                                             const proto::BrainState& state,
                                             const std::vector<std::string>& parents,
                                             const Author& author, std::string_view message,
                                             std::optional<std::int64_t> session) {
    const std::int64_t brain = brain_id(brain_name);
    {
      auto q = db.prepare("SELECT topology_fingerprint FROM brains WHERE id = ?");
      q.bind(1, brain);
      q.step();
      const std::string expected = q.column_text(0);
      if (fingerprint_text(state.topology_fingerprint()) != expected) {
        throw StorageError(StorageErrorKind::kInvalidArgument,
                           "brain " + in_quotes(brain_name) + " has topology " + expected +
                               ", the state has " + fingerprint_text(state.topology_fingerprint()));
      }
    }
    if (state.ByteSizeLong() > limits.max_state_bytes) {
      throw StorageError(StorageErrorKind::kTooLarge,
                         "state of " + std::to_string(state.ByteSizeLong()) +
                             " bytes is over the registry's limit of " +
                             std::to_string(limits.max_state_bytes));
    }
    if (state.tensors_size() == 0)
      throw StorageError(StorageErrorKind::kInvalidArgument, "state has no tensors");
    for (const std::string& p : parents) require_version_of(db, brain, brain_name, p);

    // The first parent's pieces are the delta bases.
    std::unordered_map<std::string, const TensorEntry*> base_tensors;
    StoredManifest parent;
    if (!parents.empty()) {
      parent = load_manifest(parents.front());
      for (const TensorEntry& t : parent.manifest.tensors) base_tensors[t.name] = &t;
    }

    Manifest manifest;
    proto::BrainState header = state;
    header.clear_tensors();
    if (!header.SerializeToString(&manifest.header))
      throw StorageError(StorageErrorKind::kInvalidArgument, "state does not serialise");
    std::vector<std::uint8_t> bytes;
    for (const proto::Tensor& t : state.tensors()) {
      TensorEntry entry{t.name(), tensor_type(t), tensor_count(t), {}};
      tensor_bytes(t, bytes);
      const auto base = base_tensors.find(t.name());
      const std::vector<ChunkHash>* base_chunks =
          base != base_tensors.end() && base->second->type == entry.type ? &base->second->chunks
                                                                         : nullptr;
      entry.chunks = put_chunked(chunks, bytes, base_chunks);
      manifest.tensors.push_back(std::move(entry));
    }
    const auto manifest_bytes = encode_manifest(manifest);
    const std::string id = version_id(brain_name, manifest_bytes);

    VersionInfo info{id,
                     std::string(brain_name),
                     parents,
                     author,
                     session,
                     std::string(message),
                     state.counters().total_steps(),
                     state.counters().session_count(),
                     now_unix_ms()};
    {
      auto q = db.prepare("SELECT 1 FROM versions WHERE id = ?");
      q.bind(1, id);
      if (q.step()) return {version_info(id), false};
    }
    const auto manifest_chunks =
        put_chunked(chunks, manifest_bytes, parents.empty() ? nullptr : &parent.chunk_list);
    std::vector<std::uint8_t> list;
    for (const ChunkHash& h : manifest_chunks) list.insert(list.end(), h.begin(), h.end());
    auto insert = db.prepare(
        "INSERT INTO versions (id, brain_id, manifest, manifest_size, author_kind, author_name, "
        "session_id, message, "
        "total_steps, session_count, created_ms) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert.bind(1, id).bind(2, brain).bind_blob(3, list).bind(
        4, static_cast<std::int64_t>(manifest_bytes.size()));
    insert.bind(5, author_kind_name(author.kind)).bind(6, author.name);
    if (session) {
      insert.bind(7, *session);
    } else {
      insert.bind_null(7);
    }
    insert.bind(8, message).bind(9, static_cast<std::int64_t>(info.total_steps));
    insert.bind(10, static_cast<std::int64_t>(info.session_count)).bind(11, info.created_unix_ms);
    insert.run();
    for (std::size_t i = 0; i < parents.size(); ++i) {
      auto p = db.prepare(
          "INSERT INTO version_parents (version_id, position, parent_id) VALUES (?, ?, ?)");
      p.bind(1, id).bind(2, static_cast<std::int64_t>(i)).bind(3, parents[i]).run();
    }
    return {info, true};
  }

  VersionInfo version_info(std::string_view id) {
    auto q = db.prepare(
        "SELECT v.id, b.name, v.author_kind, v.author_name, v.session_id, v.message, "
        "v.total_steps, v.session_count, "
        "v.created_ms FROM versions v JOIN brains b ON b.id = v.brain_id WHERE v.id = ?");
    q.bind(1, id);
    if (!q.step()) throw StorageError(StorageErrorKind::kNotFound, "no version " + std::string(id));
    VersionInfo v;
    v.id = q.column_text(0);
    v.brain = q.column_text(1);
    v.author = Author{author_kind_from(q.column_text(2)), q.column_text(3)};
    if (!q.column_is_null(4)) v.session = q.column_int(4);
    v.message = q.column_text(5);
    v.total_steps = static_cast<std::uint64_t>(q.column_int(6));
    v.session_count = static_cast<std::uint64_t>(q.column_int(7));
    v.created_unix_ms = q.column_int(8);
    auto p =
        db.prepare("SELECT parent_id FROM version_parents WHERE version_id = ? ORDER BY position");
    p.bind(1, id);
    while (p.step()) v.parents.push_back(p.column_text(0));
    return v;
  }
};

BrainRegistry::BrainRegistry(const std::filesystem::path& path, RegistryLimits limits)
    : impl_(std::make_unique<Impl>(path, limits)) {}
BrainRegistry::~BrainRegistry() = default;
BrainRegistry::BrainRegistry(BrainRegistry&&) noexcept = default;
BrainRegistry& BrainRegistry::operator=(BrainRegistry&&) noexcept = default;

int BrainRegistry::schema_version() { return kSchemaVersion; }

BrainInfo BrainRegistry::create_brain(std::string_view name, std::string_view body,
                                      std::string_view topology_preset,
                                      std::uint64_t topology_fingerprint) {
  require_name("brain", name);
  require_name("body", body);
  require_name("topology preset", topology_preset);
  WriteTransaction tx(impl_->db);
  auto exists = impl_->db.prepare("SELECT 1 FROM brains WHERE name = ?");
  exists.bind(1, name);
  if (exists.step())
    throw StorageError(StorageErrorKind::kConflict,
                       "a brain named " + in_quotes(name) + " already exists");
  BrainInfo info{std::string(name), std::string(body), std::string(topology_preset),
                 fingerprint_text(topology_fingerprint), now_unix_ms()};
  auto q = impl_->db.prepare(
      "INSERT INTO brains (name, body, topology_preset, topology_fingerprint, created_ms) VALUES "
      "(?, ?, ?, ?, ?)");
  q.bind(1, info.name)
      .bind(2, info.body)
      .bind(3, info.topology_preset)
      .bind(4, info.topology_fingerprint);
  q.bind(5, info.created_unix_ms).run();
  tx.commit();
  return info;
}

BrainInfo BrainRegistry::brain(std::string_view name) {
  require_name("brain", name);
  auto q = impl_->db.prepare(
      "SELECT name, body, topology_preset, topology_fingerprint, created_ms FROM brains WHERE name "
      "= ?");
  q.bind(1, name);
  if (!q.step())
    throw StorageError(StorageErrorKind::kNotFound, "no brain named " + in_quotes(name));
  return impl_->brain_info(q);
}

std::vector<BrainInfo> BrainRegistry::brains() {
  auto q = impl_->db.prepare(
      "SELECT name, body, topology_preset, topology_fingerprint, created_ms FROM brains ORDER BY "
      "name");
  std::vector<BrainInfo> out;
  while (q.step()) out.push_back(impl_->brain_info(q));
  return out;
}

VersionInfo BrainRegistry::commit(std::string_view brain, const proto::BrainState& state,
                                  const std::vector<std::string>& parents, const Author& author,
                                  std::string_view message, std::optional<std::int64_t> session) {
  WriteTransaction tx(impl_->db);
  auto [info, created] = impl_->commit_locked(brain, state, parents, author, message, session);
  tx.commit();
  return info;
}

PushResult BrainRegistry::push(std::string_view brain, const proto::BrainState& state,
                               const PushOptions& options) {
  if (!options.branch_on_conflict.empty()) require_name("branch", options.branch_on_conflict);
  WriteTransaction tx(impl_->db);
  std::vector<std::string> parents;
  if (!options.parent.empty()) parents.push_back(options.parent);
  auto [info, created] =
      impl_->commit_locked(brain, state, parents, options.author, options.message, options.session);
  const std::int64_t id = impl_->brain_id(brain);
  const auto head = impl_->ref_target(id, "head");
  const std::string why =
      options.message.empty() ? std::string("push") : "push: " + options.message;
  PushResult result{info, "head", created};
  if (head.value_or("") == options.parent) {
    impl_->move_ref_locked(id, brain, "head", options.parent, info.id, options.author.name, why);
  } else if (head && *head == info.id) {
    // The same content is already the head: an idempotent resend.
  } else if (!options.branch_on_conflict.empty()) {
    const auto branch = impl_->ref_target(id, options.branch_on_conflict);
    impl_->move_ref_locked(id, brain, options.branch_on_conflict, branch.value_or(""), info.id,
                           options.author.name, why);
    result.ref = options.branch_on_conflict;
  } else {
    throw StorageError(StorageErrorKind::kConflict,
                       "push to brain " + in_quotes(brain) + " refused: head is at " +
                           head.value_or("nothing") + ", the push was based on " +
                           (options.parent.empty() ? std::string("nothing") : options.parent) +
                           " (pull the head and merge, or push to a branch)");
  }
  tx.commit();
  return result;
}

proto::BrainState BrainRegistry::checkout(std::string_view version_id) {
  if (version_id.size() != 64 || !is_hex(version_id)) {
    throw StorageError(StorageErrorKind::kInvalidArgument,
                       in_quotes(version_id) + " is not a version id (64 hex digits)");
  }
  ReadTransaction snapshot(impl_->db);
  const auto stored = impl_->load_manifest(version_id);
  proto::BrainState state;
  if (!state.ParseFromString(stored.manifest.header)) {
    throw StorageError(StorageErrorKind::kCorrupt,
                       "version " + std::string(version_id) + ": header does not parse");
  }
  std::vector<std::uint8_t> bytes;
  for (const TensorEntry& t : stored.manifest.tensors) {
    bytes.clear();
    proto::Tensor* tensor = state.add_tensors();
    tensor->set_name(t.name);
    try {
      for (const ChunkHash& h : t.chunks) impl_->chunks.get(h, bytes);
      fill_tensor(t.type, t.count, bytes, *tensor);
    } catch (const StorageError& e) {
      if (e.kind() != StorageErrorKind::kCorrupt && e.kind() != StorageErrorKind::kNotFound) throw;
      throw StorageError(StorageErrorKind::kCorrupt, "version " + std::string(version_id) +
                                                         ": tensor " + t.name + ": " + e.what());
    }
  }
  return state;
}

VersionInfo BrainRegistry::version(std::string_view version_id) {
  return impl_->version_info(version_id);
}

std::vector<VersionInfo> BrainRegistry::versions(std::string_view brain) {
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
  const std::int64_t id = impl_->brain_id(brain);
  std::string_view base = spec;
  long back = 0;
  if (const auto tilde = spec.find('~'); tilde != std::string_view::npos) {
    base = spec.substr(0, tilde);
    const std::string n(spec.substr(tilde + 1));
    char* end = nullptr;
    back = std::strtol(n.c_str(), &end, 10);
    if (n.empty() || *end != '\0' || back < 0) {
      throw StorageError(StorageErrorKind::kInvalidArgument,
                         in_quotes(spec) + ": after '~' comes a number of versions back");
    }
  }
  std::string version;
  if (const auto r = is_valid_name(base) ? impl_->ref_target(id, base) : std::nullopt) {
    version = *r;
  } else if (base.size() >= 8 && base.size() <= 64 && is_hex(base)) {
    auto q = impl_->db.prepare(
        "SELECT id FROM versions WHERE brain_id = ? AND substr(id, 1, ?) = ? LIMIT 2");
    q.bind(1, id).bind(2, static_cast<std::int64_t>(base.size())).bind(3, base);
    if (!q.step())
      throw StorageError(StorageErrorKind::kNotFound,
                         "brain " + in_quotes(brain) + " has no version " + std::string(base));
    version = q.column_text(0);
    if (q.step())
      throw StorageError(StorageErrorKind::kInvalidArgument,
                         in_quotes(base) + " names more than one version: give more digits");
  } else {
    throw StorageError(StorageErrorKind::kNotFound,
                       "brain " + in_quotes(brain) + " has no ref or version " + in_quotes(base));
  }
  for (long i = 0; i < back; ++i) {
    const std::string parent = impl_->first_parent(version);
    if (parent.empty()) {
      throw StorageError(StorageErrorKind::kNotFound, in_quotes(spec) + ": the history of brain " +
                                                          in_quotes(brain) + " is only " +
                                                          std::to_string(i) + " versions deep");
    }
    version = parent;
  }
  return version;
}

void BrainRegistry::move_ref(std::string_view brain, std::string_view ref,
                             std::string_view expected, std::string_view new_version,
                             std::string_view who, std::string_view why) {
  WriteTransaction tx(impl_->db);
  impl_->move_ref_locked(impl_->brain_id(brain), brain, ref, expected, new_version, who, why);
  tx.commit();
}

std::optional<std::string> BrainRegistry::ref(std::string_view brain, std::string_view ref) {
  require_name("ref", ref);
  return impl_->ref_target(impl_->brain_id(brain), ref);
}

std::vector<std::pair<std::string, std::string>> BrainRegistry::refs(std::string_view brain) {
  auto q = impl_->db.prepare("SELECT name, version_id FROM refs WHERE brain_id = ? ORDER BY name");
  q.bind(1, impl_->brain_id(brain));
  std::vector<std::pair<std::string, std::string>> out;
  while (q.step()) out.emplace_back(q.column_text(0), q.column_text(1));
  return out;
}

std::string BrainRegistry::rollback(std::string_view brain, std::string_view ref,
                                    std::string_view target, std::string_view who,
                                    std::string_view why) {
  WriteTransaction tx(impl_->db);
  const std::int64_t id = impl_->brain_id(brain);
  require_name("ref", ref);
  const auto current = impl_->ref_target(id, ref);
  if (!current)
    throw StorageError(StorageErrorKind::kNotFound,
                       "brain " + in_quotes(brain) + " has no ref " + in_quotes(ref));
  const std::string to = resolve(brain, target);
  impl_->move_ref_locked(
      id, brain, ref, *current, to, who,
      "rollback to " + std::string(target) + (why.empty() ? "" : ": " + std::string(why)));
  tx.commit();
  return to;
}

std::string BrainRegistry::undo(std::string_view brain, std::string_view ref,
                                std::string_view who) {
  WriteTransaction tx(impl_->db);
  const std::int64_t id = impl_->brain_id(brain);
  require_name("ref", ref);
  auto q = impl_->db.prepare(
      "SELECT old_version, new_version FROM ref_log WHERE brain_id = ? AND ref = ? ORDER BY id "
      "DESC LIMIT 1");
  q.bind(1, id).bind(2, ref);
  if (!q.step())
    throw StorageError(StorageErrorKind::kNotFound, "ref " + in_quotes(ref) + " of brain " +
                                                        in_quotes(brain) + " has never moved");
  if (q.column_is_null(0)) {
    throw StorageError(
        StorageErrorKind::kInvalidArgument,
        "the last move of ref " + in_quotes(ref) + " created it: nothing to go back to");
  }
  const std::string old_version = q.column_text(0);
  const std::string new_version = q.column_text(1);
  impl_->move_ref_locked(id, brain, ref, new_version, old_version, who,
                         "undo: back to " + old_version);
  tx.commit();
  return old_version;
}

std::vector<RefMove> BrainRegistry::ref_log(std::string_view brain, std::string_view ref) {
  require_name("ref", ref);
  auto q = impl_->db.prepare(
      "SELECT ref, old_version, new_version, who, why, at_ms FROM ref_log WHERE brain_id = ? AND "
      "ref = ? ORDER BY id DESC");
  q.bind(1, impl_->brain_id(brain)).bind(2, ref);
  std::vector<RefMove> out;
  while (q.step())
    out.push_back(RefMove{q.column_text(0), q.column_text(1), q.column_text(2), q.column_text(3),
                          q.column_text(4), q.column_int(5)});
  return out;
}

VerifyReport BrainRegistry::verify_chunks() {
  VerifyReport report;
  {
    auto q = impl_->db.prepare("PRAGMA quick_check");
    while (q.step()) {
      if (q.column_text(0) != "ok") report.problems.push_back("SQLite: " + q.column_text(0));
    }
  }
  std::vector<ChunkHash> all;
  {
    auto q = impl_->db.prepare("SELECT hash FROM chunks");
    while (q.step()) {
      const auto blob = q.column_blob_view(0);
      ChunkHash h{};
      if (blob.size() == h.size()) std::copy(blob.begin(), blob.end(), h.begin());
      all.push_back(h);
    }
  }
  for (const ChunkHash& h : all) {
    ++report.chunks_checked;
    if (!impl_->chunks.verify(h))
      report.problems.push_back("chunk " + to_hex(h) + " does not verify");
  }
  return report;
}

VerifyReport BrainRegistry::verify() {
  VerifyReport report = verify_chunks();
  std::vector<std::string> ids;
  {
    auto q = impl_->db.prepare("SELECT id FROM versions ORDER BY rowid");
    while (q.step()) ids.push_back(q.column_text(0));
  }
  for (const std::string& id : ids) {
    ++report.versions_checked;
    try {
      checkout(id);
    } catch (const StorageError& e) {
      if (e.kind() != StorageErrorKind::kCorrupt) throw;
      report.problems.push_back(e.what());
    }
  }
  return report;
}

SessionLog& BrainRegistry::sessions() { return impl_->sessions; }
JobQueue& BrainRegistry::jobs() { return impl_->jobs; }
Accounts& BrainRegistry::accounts() { return impl_->accounts; }

std::vector<TensorDiff> BrainRegistry::diff(std::string_view from_version,
                                            std::string_view to_version) {
  const proto::BrainState a = checkout(from_version);
  const proto::BrainState b = checkout(to_version);
  std::unordered_map<std::string, const proto::Tensor*> before;
  for (const proto::Tensor& t : a.tensors()) before[t.name()] = &t;
  std::vector<TensorDiff> out;
  for (const proto::Tensor& t : b.tensors()) {
    TensorDiff d{t.name(), tensor_count(t), 0, 0.0, 0.0};
    const auto it = before.find(t.name());
    const proto::Tensor* old = it == before.end() ? nullptr : it->second;
    if (!old || tensor_type(*old) != tensor_type(t) || tensor_count(*old) != d.count) {
      d.changed = d.count;
      out.push_back(d);
      continue;
    }
    double sum = 0.0;
    const auto account = [&](double delta) {
      if (delta == 0.0) return;
      ++d.changed;
      sum += std::fabs(delta);
      d.max_abs_delta = std::max(d.max_abs_delta, std::fabs(delta));
    };
    for (int i = 0; i < t.floats_size(); ++i) {
      // NaN-safe: a changed bit pattern counts as a change.
      if (std::bit_cast<std::uint32_t>(t.floats(i)) !=
          std::bit_cast<std::uint32_t>(old->floats(i))) {
        const double delta = static_cast<double>(t.floats(i)) - old->floats(i);
        account(delta == 0.0 || !std::isfinite(delta) ? 1.0 : delta);
      }
    }
    for (int i = 0; i < t.ints_size(); ++i) account(static_cast<double>(t.ints(i) - old->ints(i)));
    for (int i = 0; i < t.words_size(); ++i) account(t.words(i) == old->words(i) ? 0.0 : 1.0);
    d.mean_abs_delta = d.changed ? sum / static_cast<double>(d.changed) : 0.0;
    out.push_back(d);
  }
  return out;
}

RetentionReport BrainRegistry::apply_retention(const RetentionPolicy& policy) {
  Database& db = impl_->db;
  RetentionReport report;
  const StoreSize before = size();
  WriteTransaction tx(db);
  db.exec("CREATE TEMP TABLE IF NOT EXISTS keep_versions (id TEXT PRIMARY KEY)");
  db.exec("CREATE TEMP TABLE IF NOT EXISTS keep_chunks (hash BLOB PRIMARY KEY)");
  db.exec("DELETE FROM keep_versions");
  db.exec("DELETE FROM keep_chunks");
  // The roots: refs, sessions of any status (DESIGN.md: nothing a session reaches), jobs,
  // and anything young; then all their ancestors.
  db.exec("INSERT OR IGNORE INTO keep_versions SELECT version_id FROM refs");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT start_version FROM sessions WHERE start_version "
      "IS NOT NULL");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT end_version FROM sessions WHERE end_version IS "
      "NOT NULL");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT base_version FROM jobs WHERE base_version IS NOT "
      "NULL");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT result_version FROM jobs WHERE result_version IS "
      "NOT NULL");
  {
    auto young = db.prepare(
        "INSERT OR IGNORE INTO keep_versions SELECT id FROM versions WHERE created_ms >= ?");
    young.bind(1, now_unix_ms() - policy.min_age.count()).run();
  }
  db.exec(
      "INSERT OR IGNORE INTO keep_versions WITH RECURSIVE up(id) AS (SELECT id FROM keep_versions "
      "UNION "
      "SELECT p.parent_id FROM version_parents p JOIN up ON p.version_id = up.id) SELECT id FROM "
      "up");
  {
    auto n =
        db.prepare("SELECT count(*) FROM versions WHERE id NOT IN (SELECT id FROM keep_versions)");
    n.step();
    report.versions_removed = n.column_int(0);
  }
  db.exec("DELETE FROM version_parents WHERE version_id NOT IN (SELECT id FROM keep_versions)");
  db.exec("DELETE FROM versions WHERE id NOT IN (SELECT id FROM keep_versions)");

  // Every chunk a remaining version reads: its manifest's and its tensors', with their
  // delta bases.
  std::vector<std::string> kept;
  {
    auto q = db.prepare("SELECT id FROM versions");
    while (q.step()) kept.push_back(q.column_text(0));
  }
  {
    auto add = db.prepare("INSERT OR IGNORE INTO keep_chunks (hash) VALUES (?)");
    for (const std::string& id : kept) {
      const auto stored = impl_->load_manifest(id);
      for (const ChunkHash& h : stored.chunk_list) {
        add.reset();
        add.bind_blob(1, h).run();
      }
      for (const TensorEntry& t : stored.manifest.tensors) {
        for (const ChunkHash& h : t.chunks) {
          add.reset();
          add.bind_blob(1, h).run();
        }
      }
    }
  }
  db.exec(
      "INSERT OR IGNORE INTO keep_chunks WITH RECURSIVE down(hash) AS (SELECT hash FROM "
      "keep_chunks UNION "
      "SELECT c.base FROM chunks c JOIN down ON c.hash = down.hash WHERE c.base IS NOT NULL) "
      "SELECT hash FROM down");
  db.exec("DELETE FROM chunks WHERE hash NOT IN (SELECT hash FROM keep_chunks)");
  tx.commit();
  const StoreSize after = size();
  report.chunks_removed = before.chunks - after.chunks;
  report.bytes_freed = before.chunk_payload_bytes - after.chunk_payload_bytes;
  return report;
}

StoreSize BrainRegistry::size() {
  StoreSize s;
  auto q = impl_->db.prepare("SELECT count(*), coalesce(sum(length(payload)), 0) FROM chunks");
  q.step();
  s.chunks = q.column_int(0);
  s.chunk_payload_bytes = q.column_int(1);
  auto v = impl_->db.prepare("SELECT count(*) FROM versions");
  v.step();
  s.versions = v.column_int(0);
  return s;
}

}  // namespace flocke::storage
