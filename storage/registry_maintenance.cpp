// The registry's upkeep: retention, verification, size and the per-tensor diff.
#include <bit>
#include <climits>
#include <cmath>
#include <unordered_map>

#include "storage/brain_registry.h"
#include "storage/internal/manifest.h"
#include "storage/internal/registry_impl.h"

namespace flocke::storage {

VerifyReport BrainRegistry::verify_chunks() {
  const auto use = impl_->db.use();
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
  const auto use = impl_->db.use();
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
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kCorrupt) throw;
      report.problems.push_back(e.what());
    }
  }
  return report;
}

StoreSize BrainRegistry::size() {
  const auto use = impl_->db.use();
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
    for (int i = 0; i < t.ints_size(); ++i) {
      // In double, so two far-apart integers do not overflow.
      account(static_cast<double>(t.ints(i)) - static_cast<double>(old->ints(i)));
    }
    for (int i = 0; i < t.words_size(); ++i) account(t.words(i) == old->words(i) ? 0.0 : 1.0);
    d.mean_abs_delta = d.changed ? sum / static_cast<double>(d.changed) : 0.0;
    out.push_back(d);
  }
  return out;
}

RetentionReport BrainRegistry::apply_retention(const RetentionPolicy& policy) {
  const auto use = impl_->db.use();
  Database& db = impl_->db;
  RetentionReport report;
  WriteTransaction tx(db);
  const StoreSize before = size();  // inside the transaction: no other writer in between
  db.exec("CREATE TEMP TABLE IF NOT EXISTS keep_versions (id TEXT PRIMARY KEY)");
  db.exec("CREATE TEMP TABLE IF NOT EXISTS keep_chunks (hash BLOB PRIMARY KEY)");
  db.exec("DELETE FROM keep_versions");
  db.exec("DELETE FROM keep_chunks");
  // The roots: refs, the ref log (so undo works), sessions of any status (DESIGN.md:
  // nothing a session reaches), jobs, and anything young; then all their ancestors.
  const std::int64_t now = impl_->now();
  db.exec("INSERT OR IGNORE INTO keep_versions SELECT version_id FROM refs");
  {
    const std::int64_t since =
        policy.ref_log_window ? now - policy.ref_log_window->count() : INT64_MIN;
    auto q = db.prepare(
        "INSERT OR IGNORE INTO keep_versions SELECT new_version FROM ref_log WHERE at_ms >= ?1 "
        "UNION SELECT old_version FROM ref_log WHERE old_version IS NOT NULL AND at_ms >= ?1");
    q.bind(1, since).run();
  }
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT start_version FROM sessions WHERE start_version "
      "IS "
      "NOT NULL");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT end_version FROM sessions WHERE end_version IS "
      "NOT "
      "NULL");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT base_version FROM jobs WHERE base_version IS NOT "
      "NULL");
  db.exec(
      "INSERT OR IGNORE INTO keep_versions SELECT result_version FROM jobs WHERE result_version IS "
      "NOT NULL");
  {
    auto young = db.prepare(
        "INSERT OR IGNORE INTO keep_versions SELECT id FROM versions WHERE created_ms >= ?");
    young.bind(1, now - policy.min_age.count()).run();
  }
  db.exec(
      "INSERT OR IGNORE INTO keep_versions WITH RECURSIVE up(id) AS (SELECT id FROM keep_versions "
      "UNION SELECT p.parent_id FROM version_parents p JOIN up ON p.version_id = up.id) SELECT id "
      "FROM up");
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
    const auto keep = [&add](const ChunkHash& h) {
      add.reset();
      add.bind_blob(1, h).run();
    };
    for (const std::string& id : kept) {
      const VersionContent content = impl_->load_content(id);
      for (const ChunkHash& h : content.manifest_chunks) keep(h);
      for (const ChunkHash& h : content.manifest.stream_chunks) keep(h);
      for (const TensorEntry& t : content.manifest.tensors) {
        for (const ChunkHash& h : t.chunks) keep(h);
      }
    }
  }
  db.exec(
      "INSERT OR IGNORE INTO keep_chunks WITH RECURSIVE down(hash) AS (SELECT hash FROM "
      "keep_chunks "
      "UNION SELECT c.base FROM chunks c JOIN down ON c.hash = down.hash WHERE c.base IS NOT NULL) "
      "SELECT hash FROM down");
  db.exec("DELETE FROM chunks WHERE hash NOT IN (SELECT hash FROM keep_chunks)");
  const StoreSize after = size();
  tx.commit();
  report.chunks_removed = before.chunks - after.chunks;
  report.bytes_freed = before.chunk_payload_bytes - after.chunk_payload_bytes;
  return report;
}

}  // namespace flocke::storage
