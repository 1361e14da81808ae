// Schema migrations of the registry store.
#include "storage/internal/schema.h"

#include <string>

#include "proto/error.h"

namespace flocke::storage {
namespace {

// kMigrations[i] takes the schema from version i to i + 1. Never edit a landed one: add.
constexpr const char* kMigrations[] = {
    R"sql(
CREATE TABLE brains (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  body TEXT NOT NULL,
  topology_preset TEXT NOT NULL,
  topology_fingerprint TEXT NOT NULL,
  created_ms INTEGER NOT NULL);
CREATE TABLE chunks (
  hash BLOB PRIMARY KEY,
  base BLOB REFERENCES chunks(hash),
  depth INTEGER NOT NULL,
  plain_size INTEGER NOT NULL,
  payload BLOB NOT NULL) WITHOUT ROWID;
CREATE TABLE versions (
  id TEXT PRIMARY KEY,
  brain_id INTEGER NOT NULL REFERENCES brains(id),
  manifest BLOB NOT NULL,
  manifest_size INTEGER NOT NULL,
  author_kind TEXT NOT NULL,
  author_name TEXT NOT NULL,
  session_id INTEGER,
  message TEXT NOT NULL,
  total_steps INTEGER NOT NULL,
  session_count INTEGER NOT NULL,
  created_ms INTEGER NOT NULL);
CREATE INDEX versions_by_brain ON versions(brain_id, created_ms);
CREATE TABLE version_parents (
  version_id TEXT NOT NULL REFERENCES versions(id),
  position INTEGER NOT NULL,
  parent_id TEXT NOT NULL REFERENCES versions(id),
  PRIMARY KEY (version_id, position)) WITHOUT ROWID;
CREATE TABLE refs (
  brain_id INTEGER NOT NULL REFERENCES brains(id),
  name TEXT NOT NULL,
  version_id TEXT NOT NULL REFERENCES versions(id),
  PRIMARY KEY (brain_id, name)) WITHOUT ROWID;
CREATE TABLE ref_log (
  id INTEGER PRIMARY KEY,
  brain_id INTEGER NOT NULL REFERENCES brains(id),
  ref TEXT NOT NULL,
  old_version TEXT,
  new_version TEXT NOT NULL,
  who TEXT NOT NULL,
  why TEXT NOT NULL,
  at_ms INTEGER NOT NULL);
CREATE INDEX ref_log_by_ref ON ref_log(brain_id, ref, id);
)sql",
    // 1 -> 2: sessions and their frames, robots and users, the job queue.
    R"sql(
CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  brain_id INTEGER NOT NULL REFERENCES brains(id),
  robot TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('sim', 'hardware')),
  start_version TEXT REFERENCES versions(id),
  end_version TEXT REFERENCES versions(id),
  status TEXT NOT NULL CHECK (status IN ('live', 'ended', 'aborted')),
  started_ms INTEGER NOT NULL,
  ended_ms INTEGER,
  summary TEXT NOT NULL);
CREATE INDEX sessions_by_brain ON sessions(brain_id, id);
CREATE TABLE frame_batches (
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  first_sequence INTEGER NOT NULL,
  last_sequence INTEGER NOT NULL,
  frame_count INTEGER NOT NULL,
  first_time_s REAL NOT NULL,
  last_time_s REAL NOT NULL,
  hash BLOB NOT NULL,
  payload BLOB NOT NULL,
  PRIMARY KEY (session_id, first_sequence)) WITHOUT ROWID;
CREATE TABLE principals (
  name TEXT PRIMARY KEY,
  kind TEXT NOT NULL CHECK (kind IN ('robot', 'user')),
  role TEXT NOT NULL CHECK (role IN ('admin', 'robot', 'viewer')),
  token_hash BLOB NOT NULL UNIQUE,
  created_ms INTEGER NOT NULL) WITHOUT ROWID;
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  brain_id INTEGER NOT NULL REFERENCES brains(id),
  spec TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress REAL NOT NULL DEFAULT 0,
  base_version TEXT REFERENCES versions(id),
  result_version TEXT REFERENCES versions(id),
  error TEXT NOT NULL DEFAULT '',
  worker TEXT NOT NULL DEFAULT '',
  lease_expires_ms INTEGER NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0,
  created_ms INTEGER NOT NULL,
  updated_ms INTEGER NOT NULL);
CREATE INDEX jobs_by_status ON jobs(status, id);
)sql",
    // 2 -> 3: versions named like git commits (their content hash and how their id was
    // made: 1 = brain and manifest, as schema 2 did; 2 = commit object); chunks in a rowid
    // table, so a payload of up to a page stays in its leaf instead of spilling most of
    // an overflow page (a WITHOUT ROWID row keeps about 1 kB local), with the lineage
    // that skip-deltas follow (generation, previous piece). New stores get 1 kB pages.
    R"sql(
ALTER TABLE versions ADD COLUMN content_hash TEXT;
ALTER TABLE versions ADD COLUMN id_scheme INTEGER NOT NULL DEFAULT 1;
CREATE TABLE chunks_by_rowid (
  id INTEGER PRIMARY KEY,
  hash BLOB NOT NULL UNIQUE,
  base BLOB,
  depth INTEGER NOT NULL,
  plain_size INTEGER NOT NULL,
  payload BLOB NOT NULL,
  generation INTEGER NOT NULL DEFAULT 0,
  previous BLOB);
INSERT INTO chunks_by_rowid (hash, base, depth, plain_size, payload)
  SELECT hash, base, depth, plain_size, payload FROM chunks;
DROP TABLE chunks;
ALTER TABLE chunks_by_rowid RENAME TO chunks;
)sql",
    // 3 -> 4: what the server needs: brains a robot is granted, a session a server
    // shutdown interrupted (still resumable by its robot, so it stays 'live' underneath),
    // and deleted brains (kept under a name no lookup matches; name_in_ids keeps the name
    // their version ids were made with).
    R"sql(
CREATE TABLE grants (
  principal TEXT NOT NULL REFERENCES principals(name) ON DELETE CASCADE,
  brain_id INTEGER NOT NULL REFERENCES brains(id),
  created_ms INTEGER NOT NULL,
  PRIMARY KEY (principal, brain_id)) WITHOUT ROWID;
ALTER TABLE sessions ADD COLUMN interrupted_ms INTEGER;
ALTER TABLE brains ADD COLUMN deleted_ms INTEGER;
ALTER TABLE brains ADD COLUMN name_in_ids TEXT;
CREATE INDEX sessions_by_status ON sessions(status, id);
)sql",
    // 4 -> 5: a session's frame count and stored bytes from an index, not from every
    // batch's row (the fleet page lists hundreds of live sessions with their counts).
    // SQLite 3.40 cannot cover length(payload) from an index on it: a column of its own.
    R"sql(
ALTER TABLE frame_batches ADD COLUMN payload_bytes INTEGER;
UPDATE frame_batches SET payload_bytes = length(payload);
CREATE INDEX frame_batches_counts ON frame_batches(session_id, frame_count, payload_bytes);
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion);

int user_version(Database& db) {
  auto q = db.prepare("PRAGMA user_version");
  q.step();
  return static_cast<int>(q.column_int(0));
}

}  // namespace

void migrate(Database& db) {
  if (user_version(db) == kSchemaVersion) return;
  WriteTransaction tx(db);
  const int found = user_version(db);  // again, now under the write lock
  if (found > kSchemaVersion) {
    throw Error(ErrorKind::kSchema, db.path().string() + " has schema version " +
                                        std::to_string(found) + ", this flocke reads up to " +
                                        std::to_string(kSchemaVersion) +
                                        ": upgrade flocke to open it");
  }
  for (int v = found; v < kSchemaVersion; ++v) db.exec(kMigrations[v]);
  db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  tx.commit();
}

}  // namespace flocke::storage
