// Sessions and frame batches on SQLite.
#include "storage/session_log.h"

#include <cmath>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <zstd.h>

#include "storage/brain_registry.h"
#include "storage/internal/chunk_store.h"
#include "storage/internal/database.h"
#include "storage/internal/lookups.h"

namespace flocke::storage {
namespace {

constexpr int kFrameZstdLevel = 1;  // telemetry is written often and read rarely
constexpr int kCsvArrayWidth = 12;  // joint angles and commands: one column per joint

SessionKind kind_from(std::string_view name) {
  return name == "hardware" ? SessionKind::kHardware : SessionKind::kSim;
}

SessionStatus status_from(std::string_view name) {
  if (name == "ended") return SessionStatus::kEnded;
  if (name == "aborted") return SessionStatus::kAborted;
  return SessionStatus::kLive;
}

StorageError invalid(const std::string& message) {
  return StorageError(StorageErrorKind::kInvalidArgument, message);
}

}  // namespace

std::string_view session_kind_name(SessionKind kind) {
  return kind == SessionKind::kHardware ? "hardware" : "sim";
}

std::string_view session_status_name(SessionStatus status) {
  switch (status) {
    case SessionStatus::kLive: return "live";
    case SessionStatus::kEnded: return "ended";
    case SessionStatus::kAborted: return "aborted";
    case SessionStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

struct SessionLog::Codec {
  Codec() : cctx(ZSTD_createCCtx()), dctx(ZSTD_createDCtx()) {}
  ~Codec() {
    ZSTD_freeCCtx(cctx);
    ZSTD_freeDCtx(dctx);
  }
  ZSTD_CCtx* cctx;
  ZSTD_DCtx* dctx;
  std::string serialized;
  std::vector<std::uint8_t> compressed;
  std::string plain;
};

SessionLog::SessionLog(Database& db, Clock clock, const RegistryLimits& limits)
    : db_(db), now_(std::move(clock)), limits_(limits), codec_(std::make_unique<Codec>()) {}
SessionLog::~SessionLog() = default;

std::int64_t SessionLog::start(std::string_view brain, std::string_view robot, SessionKind kind,
                               std::string_view start_version) {
  const auto use = db_.use();
  require_name("robot", robot);
  WriteTransaction tx(db_);
  const std::int64_t brain_id = brain_id_by_name(db_, brain);
  if (!start_version.empty()) require_version_of(db_, brain_id, brain, start_version);
  auto q = db_.prepare(
      "INSERT INTO sessions (brain_id, robot, kind, start_version, status, started_ms, summary) "
      "VALUES (?, ?, ?, ?, "
      "'live', ?, '{}')");
  q.bind(1, brain_id).bind(2, robot).bind(3, session_kind_name(kind));
  if (start_version.empty()) {
    q.bind_null(4);
  } else {
    q.bind(4, start_version);
  }
  q.bind(5, now_()).run();
  const std::int64_t id = db_.last_insert_id();
  tx.commit();
  return id;
}

bool SessionLog::append(std::int64_t session, const proto::FrameBatch& batch) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  const bool stored = append_locked(session, batch);
  if (stored) tx.commit();
  return stored;
}

void SessionLog::append_all(std::vector<BatchAppend>& batches) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  for (BatchAppend& b : batches) {
    try {
      b.stored = append_locked(b.session, *b.batch);
    } catch (const Error& e) {
      b.error = e;  // nothing of this batch was written; the others go on
    }
  }
  try {
    tx.commit();
  } catch (const Error& e) {
    for (BatchAppend& b : batches) {
      b.stored = false;
      b.error = e;
    }
  }
}

void SessionLog::require_takes_frames(std::int64_t session) {
  auto s = db_.cached("SELECT status, interrupted_ms IS NOT NULL FROM sessions WHERE id = ?");
  s->bind(1, session);
  if (!s->step())
    throw StorageError(StorageErrorKind::kNotFound, "no session " + std::to_string(session));
  const std::string status = s->column_text(0);
  if (status != "live") {
    throw invalid("session " + std::to_string(session) + " has " + status +
                  ": it takes no more frames");
  }
  if (s->column_int(1) != 0) {
    throw invalid("session " + std::to_string(session) +
                  " was interrupted by a server shutdown: resume it before sending frames");
  }
}

bool SessionLog::append_locked(std::int64_t session, const proto::FrameBatch& batch) {
  const int n = batch.frames_size();
  if (n == 0 || n > kMaxFramesPerBatch) {
    throw invalid("a frame batch holds 1 to " + std::to_string(kMaxFramesPerBatch) +
                  " frames, not " + std::to_string(n));
  }
  const std::uint64_t first = batch.first_sequence();
  // Checked before any sum, so first + i cannot wrap.
  if (first > kMaxFrameSequence || static_cast<std::uint64_t>(n - 1) > kMaxFrameSequence - first) {
    throw invalid("a frame batch from sequence " + std::to_string(first) + " with " +
                  std::to_string(n) + " frames runs past the last sequence number " +
                  std::to_string(kMaxFrameSequence));
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(batch.frames(i).time_s())) {
      throw invalid("frame " + std::to_string(i) + " of the batch from " + std::to_string(first) +
                    " has a time that is not a finite number");
    }
    // Reads by time pick batches by their first and last frame's times.
    if (i > 0 && batch.frames(i).time_s() < batch.frames(i - 1).time_s()) {
      throw invalid("frame " + std::to_string(i) + " of the batch from " + std::to_string(first) +
                    " is earlier than the frame before it");
    }
    if (batch.frames(i).sequence() != first + static_cast<std::uint64_t>(i)) {
      throw invalid("frame " + std::to_string(i) + " of the batch from " + std::to_string(first) +
                    " has sequence " + std::to_string(batch.frames(i).sequence()) + ", not " +
                    std::to_string(first + i));
    }
  }
  const std::uint64_t last = first + static_cast<std::uint64_t>(n) - 1;
  Codec& c = *codec_;
  c.serialized.clear();
  batch.SerializeToString(&c.serialized);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(c.serialized.data());
  const ChunkHash hash = sha256({bytes, c.serialized.size()});

  require_takes_frames(session);
  {
    // The stored batch that starts at or before this one, and any that starts inside it.
    auto before = db_.cached(
        "SELECT first_sequence, last_sequence, hash FROM frame_batches WHERE session_id = ? AND "
        "first_sequence <= ? "
        "ORDER BY first_sequence DESC LIMIT 1");
    before->bind(1, session).bind(2, static_cast<std::int64_t>(last));
    if (before->step() && static_cast<std::uint64_t>(before->column_int(1)) >= first) {
      const auto stored = before->column_blob_view(2);
      if (static_cast<std::uint64_t>(before->column_int(0)) == first &&
          stored.size() == hash.size() && std::equal(stored.begin(), stored.end(), hash.begin())) {
        return false;  // a resend: already stored, nothing written
      }
      throw StorageError(StorageErrorKind::kConflict,
                         "session " + std::to_string(session) + ": frames " +
                             std::to_string(first) + "-" + std::to_string(last) +
                             " overlap stored frames " + std::to_string(before->column_int(0)) +
                             "-" + std::to_string(before->column_int(1)) + " with other content");
    }
  }
  c.compressed.resize(ZSTD_compressBound(c.serialized.size()));
  const std::size_t size =
      ZSTD_compressCCtx(c.cctx, c.compressed.data(), c.compressed.size(), c.serialized.data(),
                        c.serialized.size(), kFrameZstdLevel);
  if (ZSTD_isError(size))
    throw StorageError(StorageErrorKind::kIo, std::string("zstd: ") + ZSTD_getErrorName(size));
  auto insert = db_.cached(
      "INSERT INTO frame_batches (session_id, first_sequence, last_sequence, frame_count, "
      "first_time_s, last_time_s, "
      "hash, payload) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  insert->bind(1, session)
      .bind(2, static_cast<std::int64_t>(first))
      .bind(3, static_cast<std::int64_t>(last));
  insert->bind(4, static_cast<std::int64_t>(n))
      .bind(5, batch.frames(0).time_s())
      .bind(6, batch.frames(n - 1).time_s());
  insert->bind_blob(7, hash).bind_blob(8, {c.compressed.data(), size});
  insert->run();
  return true;
}

void SessionLog::end(std::int64_t session, SessionStatus status, std::string_view end_version,
                     std::string_view summary_json) {
  const auto use = db_.use();
  if (status == SessionStatus::kLive) throw invalid("a session ends as ended or aborted");
  require_json_object("the session summary", summary_json, limits_.max_json_bytes);
  WriteTransaction tx(db_);
  auto s = db_.prepare(
      "SELECT s.status, s.brain_id, b.name FROM sessions s JOIN brains b ON b.id = s.brain_id "
      "WHERE s.id = ?");
  s.bind(1, session);
  if (!s.step())
    throw StorageError(StorageErrorKind::kNotFound, "no session " + std::to_string(session));
  if (s.column_text(0) != "live")
    throw invalid("session " + std::to_string(session) + " has already " + s.column_text(0));
  if (!end_version.empty()) require_version_of(db_, s.column_int(1), s.column_text(2), end_version);
  auto u = db_.prepare(
      "UPDATE sessions SET status = ?, end_version = ?, ended_ms = ?, summary = ?, "
      "interrupted_ms = NULL WHERE id = ?");
  u.bind(1, session_status_name(status));
  if (end_version.empty()) {
    u.bind_null(2);
  } else {
    u.bind(2, end_version);
  }
  u.bind(3, now_()).bind(4, summary_json).bind(5, session).run();
  tx.commit();
}

std::string SessionLog::status_of(std::int64_t session) {
  auto s = db_.cached("SELECT status FROM sessions WHERE id = ?");
  s->bind(1, session);
  if (!s->step())
    throw StorageError(StorageErrorKind::kNotFound, "no session " + std::to_string(session));
  return s->column_text(0);
}

SessionInfo SessionLog::info(std::int64_t session) {
  const auto use = db_.use();
  auto q = db_.prepare(
      "SELECT s.id, b.name, s.robot, s.kind, s.status, coalesce(s.start_version, ''), "
      "coalesce(s.end_version, ''), "
      "s.started_ms, coalesce(s.ended_ms, 0), s.summary, s.interrupted_ms IS NOT NULL, "
      "(SELECT coalesce(sum(frame_count), 0) FROM frame_batches f WHERE f.session_id = s.id), "
      "(SELECT coalesce(sum(length(payload)), 0) FROM frame_batches f WHERE f.session_id = s.id) "
      "FROM sessions s JOIN brains b ON b.id = s.brain_id WHERE s.id = ?");
  q.bind(1, session);
  if (!q.step())
    throw StorageError(StorageErrorKind::kNotFound, "no session " + std::to_string(session));
  SessionInfo i;
  i.id = q.column_int(0);
  i.brain = q.column_text(1);
  i.robot = q.column_text(2);
  i.kind = kind_from(q.column_text(3));
  i.status = status_from(q.column_text(4));
  i.start_version = q.column_text(5);
  i.end_version = q.column_text(6);
  i.started_unix_ms = q.column_int(7);
  i.ended_unix_ms = q.column_int(8);
  i.summary_json = q.column_text(9);
  if (i.status == SessionStatus::kLive && q.column_int(10) != 0)
    i.status = SessionStatus::kInterrupted;
  i.frame_count = q.column_int(11);
  i.stored_bytes = q.column_int(12);
  return i;
}

std::vector<SessionInfo> SessionLog::of_brain(std::string_view brain) {
  const auto use = db_.use();
  auto q = db_.prepare(
      "SELECT s.id FROM sessions s JOIN brains b ON b.id = s.brain_id WHERE b.name = ? ORDER BY "
      "s.id DESC");
  q.bind(1, brain);
  std::vector<std::int64_t> ids;
  while (q.step()) ids.push_back(q.column_int(0));
  std::vector<SessionInfo> out;
  for (std::int64_t id : ids) out.push_back(info(id));
  return out;
}

std::vector<SessionInfo> SessionLog::list(const SessionFilter& filter) {
  const auto use = db_.use();
  auto q = db_.prepare(
      "SELECT s.id FROM sessions s JOIN brains b ON b.id = s.brain_id WHERE (?1 = '' OR b.name = "
      "?1) AND (?2 = '' OR s.robot = ?2) AND (?3 = 0 OR s.status = 'live') ORDER BY s.id DESC "
      "LIMIT ?4");
  q.bind(1, filter.brain).bind(2, filter.robot);
  q.bind(3, std::int64_t{filter.live_only ? 1 : 0}).bind(4, std::int64_t{filter.limit});
  std::vector<std::int64_t> ids;
  while (q.step()) ids.push_back(q.column_int(0));
  std::vector<SessionInfo> out;
  for (std::int64_t id : ids) out.push_back(info(id));
  return out;
}

int SessionLog::interrupt_live() {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  auto q = db_.prepare(
      "UPDATE sessions SET interrupted_ms = ? WHERE status = 'live' AND interrupted_ms IS NULL");
  q.bind(1, now_()).run();
  const int n = db_.changes();
  tx.commit();
  return n;
}

void SessionLog::resume(std::int64_t session) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  if (const std::string status = status_of(session); status != "live") {
    throw invalid("session " + std::to_string(session) + " has " + status +
                  ": it cannot be resumed");
  }
  auto q = db_.prepare("UPDATE sessions SET interrupted_ms = NULL WHERE id = ?");
  q.bind(1, session).run();
  tx.commit();
}

std::vector<proto::Frame> SessionLog::frames(std::int64_t session, const FrameRange& range) {
  const auto use = db_.use();
  ReadTransaction snapshot(db_);
  status_of(session);  // a clear error for an unknown session
  auto q = db_.prepare(
      "SELECT payload, first_sequence FROM frame_batches WHERE session_id = ? AND last_sequence >= "
      "? AND "
      "first_sequence <= ? AND last_time_s >= ? AND first_time_s <= ? ORDER BY first_sequence");
  const auto clamp64 = [](std::uint64_t v) {
    return static_cast<std::int64_t>(std::min<std::uint64_t>(v, INT64_MAX));
  };
  q.bind(1, session).bind(2, clamp64(range.first_sequence)).bind(3, clamp64(range.last_sequence));
  q.bind(4, range.from_s).bind(5, range.to_s);
  std::vector<proto::Frame> out;
  Codec& c = *codec_;
  proto::FrameBatch batch;
  while (q.step()) {
    const auto payload = q.column_blob_view(0);
    const unsigned long long size = ZSTD_getFrameContentSize(payload.data(), payload.size());
    if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > (1ull << 30)) {
      throw StorageError(StorageErrorKind::kCorrupt,
                         "session " + std::to_string(session) + ": frame batch from " +
                             std::to_string(q.column_int(1)) + " does not decompress");
    }
    c.plain.resize(size);
    const std::size_t n =
        ZSTD_decompressDCtx(c.dctx, c.plain.data(), c.plain.size(), payload.data(), payload.size());
    if (ZSTD_isError(n) || n != size || !batch.ParseFromString(c.plain)) {
      throw StorageError(StorageErrorKind::kCorrupt,
                         "session " + std::to_string(session) + ": frame batch from " +
                             std::to_string(q.column_int(1)) + " does not decode");
    }
    for (const proto::Frame& f : batch.frames()) {
      if (f.sequence() < range.first_sequence || f.sequence() > range.last_sequence) continue;
      if (f.time_s() < range.from_s || f.time_s() > range.to_s) continue;
      out.push_back(f);
    }
  }
  return out;
}

void SessionLog::export_csv(std::int64_t session, std::ostream& out, const FrameRange& range) {
  const auto use = db_.use();
  using google::protobuf::FieldDescriptor;
  const auto* descriptor = proto::Frame::descriptor();
  const auto* reflection = proto::Frame::GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* f = descriptor->field(i);
    if (f->is_repeated()) {
      for (int k = 0; k < kCsvArrayWidth; ++k) out << (i ? "," : "") << f->name() << "_" << k;
    } else {
      out << (i ? "," : "") << f->name();
    }
  }
  out << "\n";
  out.precision(9);
  for (const proto::Frame& frame : frames(session, range)) {
    for (int i = 0; i < descriptor->field_count(); ++i) {
      const FieldDescriptor* f = descriptor->field(i);
      if (i) out << ",";
      if (f->is_repeated()) {
        const int size = reflection->FieldSize(frame, f);
        for (int k = 0; k < kCsvArrayWidth; ++k) {
          if (k) out << ",";
          if (k < size) out << reflection->GetRepeatedFloat(frame, f, k);
        }
        continue;
      }
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_UINT64: out << reflection->GetUInt64(frame, f); break;
        case FieldDescriptor::CPPTYPE_DOUBLE: out << reflection->GetDouble(frame, f); break;
        case FieldDescriptor::CPPTYPE_FLOAT: out << reflection->GetFloat(frame, f); break;
        case FieldDescriptor::CPPTYPE_BOOL: out << (reflection->GetBool(frame, f) ? 1 : 0); break;
        default: break;
      }
    }
    out << "\n";
  }
}

}  // namespace flocke::storage
