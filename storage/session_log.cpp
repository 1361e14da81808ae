// Sessions and frame batches on SQLite.
#include "storage/session_log.h"

#include <cmath>

#include <fmt/core.h>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <zstd.h>

#include "storage/brain_registry.h"
#include "storage/internal/chunk_store.h"
#include "storage/internal/database.h"
#include "storage/internal/lookups.h"

namespace flocke::storage {
namespace {

constexpr std::int64_t kBulkMapBytes = std::int64_t{1} << 30;  // BulkRead's map window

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

Error invalid(const std::string& message) { return Error(ErrorKind::kInvalidArgument, message); }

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

  // The buffers stay for the next batch, unless a large one grew them: a registry of the
  // pool then holds megabytes it rarely needs.
  void shrink() {
    constexpr std::size_t kKeepBytes = 256 * 1024;
    if (serialized.capacity() > kKeepBytes) std::string().swap(serialized);
    if (compressed.capacity() > kKeepBytes) std::vector<std::uint8_t>().swap(compressed);
    if (plain.capacity() > kKeepBytes) std::string().swap(plain);
  }
  struct ShrinkAfter {
    Codec& codec;
    ~ShrinkAfter() { codec.shrink(); }
  };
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
  const Codec::ShrinkAfter shrink{*codec_};
  WriteTransaction tx(db_);
  std::vector<FrameSpan> spans;
  const bool stored = append_locked(session, batch, spans);
  if (stored) tx.commit();
  return stored;
}

void SessionLog::append_all(std::vector<BatchAppend>& batches) {
  const auto use = db_.use();
  const Codec::ShrinkAfter shrink{*codec_};
  WriteTransaction tx(db_);
  for (BatchAppend& b : batches) {
    try {
      b.stored = append_locked(b.session, *b.batch, b.new_frames);
    } catch (const Error& e) {
      b.error = e;  // nothing of this batch was written; the others go on
    }
  }
  try {
    tx.commit();
  } catch (const Error& e) {
    for (BatchAppend& b : batches) {
      b.stored = false;
      b.new_frames.clear();
      b.error = e;
    }
  }
}

void SessionLog::require_takes_frames(std::int64_t session) {
  auto s = db_.cached("SELECT status, interrupted_ms IS NOT NULL FROM sessions WHERE id = ?");
  s->bind(1, session);
  if (!s->step()) throw Error(ErrorKind::kNotFound, "no session " + std::to_string(session));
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

bool SessionLog::append_locked(std::int64_t session, const proto::FrameBatch& batch,
                               std::vector<FrameSpan>& stored_spans) {
  stored_spans.clear();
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
    const double t = batch.frames(i).time_s();
    if (!(t >= 0 && t <= kMaxFrameTimeS)) {  // NaN fails both
      throw invalid(fmt::format(
          "frame {} of the batch from {} has time_s {}: a frame's time is seconds since its "
          "session started, 0 to {:g}",
          i, first, t, kMaxFrameTimeS));
    }
    // Reads by time pick batches by their first and last frame's times.
    if (i > 0 && t < batch.frames(i - 1).time_s()) {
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
  require_takes_frames(session);

  // Stored batches never overlap one another, so the ones this batch overlaps are the one
  // that starts at or before it (if it reaches into it) and those that start inside it: one
  // statement, two seeks on the key, usually no row.
  struct Stored {
    std::uint64_t first, last;
    std::vector<std::uint8_t> hash, payload;
  };
  std::vector<Stored> overlapping;
  {
    auto q = db_.cached(
        "SELECT first_sequence, last_sequence, hash, payload FROM frame_batches WHERE "
        "session_id = ?1 AND last_sequence >= ?2 AND first_sequence <= ?3 AND first_sequence >= "
        "coalesce((SELECT first_sequence FROM frame_batches WHERE session_id = ?1 AND "
        "first_sequence <= ?2 ORDER BY first_sequence DESC LIMIT 1), ?2) ORDER BY first_sequence");
    q->bind(1, session).bind(2, static_cast<std::int64_t>(first));
    q->bind(3, static_cast<std::int64_t>(last));
    while (q->step()) {
      overlapping.push_back(Stored{static_cast<std::uint64_t>(q->column_int(0)),
                                   static_cast<std::uint64_t>(q->column_int(1)),
                                   {q->column_blob_view(2).begin(), q->column_blob_view(2).end()},
                                   {q->column_blob_view(3).begin(), q->column_blob_view(3).end()}});
    }
  }
  if (overlapping.empty()) {
    insert_frames(session, batch, 0, n);
    stored_spans.push_back(FrameSpan{0, n});
    return true;
  }

  // The common resend: the very batch again. Compared by hash, without decoding.
  Codec& c = *codec_;
  if (overlapping.size() == 1 && overlapping[0].first == first && overlapping[0].last == last) {
    c.serialized.clear();
    batch.SerializeToString(&c.serialized);
    const ChunkHash hash =
        sha256({reinterpret_cast<const std::uint8_t*>(c.serialized.data()), c.serialized.size()});
    if (std::equal(hash.begin(), hash.end(), overlapping[0].hash.begin(),
                   overlapping[0].hash.end()))
      return false;
  }
  // Otherwise every frame both hold must be the same, byte for byte (NaN payloads too).
  proto::FrameBatch stored;
  for (const Stored& s : overlapping) {
    decode_batch(session, s.payload, static_cast<std::int64_t>(s.first), stored);
    for (const proto::Frame& old : stored.frames()) {
      const std::uint64_t seq = old.sequence();
      if (seq < first || seq > last) continue;
      const proto::Frame& mine = batch.frames(static_cast<int>(seq - first));
      if (mine.SerializeAsString() != old.SerializeAsString()) {
        throw Error(ErrorKind::kConflict,
                    fmt::format("session {}: frame {} differs from the stored frame {} "
                                "(the batch of frames {}-{} overlaps stored frames {}-{})",
                                session, seq, seq, first, last, s.first, s.last));
      }
    }
  }
  // The frames no stored batch holds, as batches of their own.
  std::uint64_t next = first;  // the first sequence not yet covered
  for (const Stored& s : overlapping) {
    if (s.first > next)
      stored_spans.push_back(
          FrameSpan{static_cast<int>(next - first), static_cast<int>(s.first - first)});
    next = std::max(next, s.last + 1);
  }
  if (next <= last) stored_spans.push_back(FrameSpan{static_cast<int>(next - first), n});
  // Several inserts are one batch's: all of them, or (an error half way) none.
  db_.exec("SAVEPOINT new_frames");
  try {
    for (const FrameSpan& span : stored_spans) insert_frames(session, batch, span.from, span.to);
  } catch (...) {
    stored_spans.clear();
    db_.exec("ROLLBACK TO new_frames");
    db_.exec("RELEASE new_frames");
    throw;
  }
  db_.exec("RELEASE new_frames");
  return !stored_spans.empty();
}

void SessionLog::insert_frames(std::int64_t session, const proto::FrameBatch& batch, int from,
                               int to) {
  Codec& c = *codec_;
  const proto::FrameBatch* whole = &batch;
  proto::FrameBatch part;
  if (from != 0 || to != batch.frames_size()) {
    part.set_first_sequence(batch.frames(from).sequence());
    for (int i = from; i < to; ++i) *part.add_frames() = batch.frames(i);
    whole = &part;
  }
  const int n = to - from;
  c.serialized.clear();
  whole->SerializeToString(&c.serialized);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(c.serialized.data());
  const ChunkHash hash = sha256({bytes, c.serialized.size()});
  c.compressed.resize(ZSTD_compressBound(c.serialized.size()));
  const std::size_t size =
      ZSTD_compressCCtx(c.cctx, c.compressed.data(), c.compressed.size(), c.serialized.data(),
                        c.serialized.size(), kFrameZstdLevel);
  if (ZSTD_isError(size))
    throw Error(ErrorKind::kIo, std::string("zstd: ") + ZSTD_getErrorName(size));
  const std::uint64_t first = whole->first_sequence();
  auto insert = db_.cached(
      "INSERT INTO frame_batches (session_id, first_sequence, last_sequence, frame_count, "
      "first_time_s, last_time_s, "
      "hash, payload, payload_bytes) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert->bind(1, session)
      .bind(2, static_cast<std::int64_t>(first))
      .bind(3, static_cast<std::int64_t>(first + static_cast<std::uint64_t>(n) - 1));
  insert->bind(4, static_cast<std::int64_t>(n))
      .bind(5, whole->frames(0).time_s())
      .bind(6, whole->frames(n - 1).time_s());
  insert->bind_blob(7, hash).bind_blob(8, {c.compressed.data(), size});
  insert->bind(9, static_cast<std::int64_t>(size));
  insert->run();
}

void SessionLog::decode_batch(std::int64_t session, std::span<const std::uint8_t> payload,
                              std::int64_t first_sequence, proto::FrameBatch& out) {
  Codec& c = *codec_;
  const unsigned long long size = ZSTD_getFrameContentSize(payload.data(), payload.size());
  if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > (1ull << 30)) {
    throw Error(ErrorKind::kCorrupt, "session " + std::to_string(session) + ": frame batch from " +
                                         std::to_string(first_sequence) + " does not decompress");
  }
  c.plain.resize(size);
  const std::size_t n =
      ZSTD_decompressDCtx(c.dctx, c.plain.data(), c.plain.size(), payload.data(), payload.size());
  if (ZSTD_isError(n) || n != size || !out.ParseFromString(c.plain)) {
    throw Error(ErrorKind::kCorrupt, "session " + std::to_string(session) + ": frame batch from " +
                                         std::to_string(first_sequence) + " does not decode");
  }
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
  if (!s.step()) throw Error(ErrorKind::kNotFound, "no session " + std::to_string(session));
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
  if (!s->step()) throw Error(ErrorKind::kNotFound, "no session " + std::to_string(session));
  return s->column_text(0);
}

SessionInfo SessionLog::info(std::int64_t session, bool with_counts) {
  const auto use = db_.use();
  auto q = db_.cached(
      "SELECT s.id, b.name, s.robot, s.kind, s.status, coalesce(s.start_version, ''), "
      "coalesce(s.end_version, ''), "
      "s.started_ms, coalesce(s.ended_ms, 0), s.summary, s.interrupted_ms IS NOT NULL, "
      "CASE WHEN ?2 THEN (SELECT coalesce(sum(frame_count), 0) FROM frame_batches f "
      "WHERE f.session_id = s.id) ELSE 0 END, "
      "CASE WHEN ?2 THEN (SELECT coalesce(sum(payload_bytes), 0) FROM frame_batches f "
      "WHERE f.session_id = s.id) ELSE 0 END "
      "FROM sessions s JOIN brains b ON b.id = s.brain_id WHERE s.id = ?1");
  q->bind(1, session).bind(2, std::int64_t{with_counts ? 1 : 0});
  if (!q->step()) throw Error(ErrorKind::kNotFound, "no session " + std::to_string(session));
  SessionInfo i;
  i.id = q->column_int(0);
  i.brain = q->column_text(1);
  i.robot = q->column_text(2);
  i.kind = kind_from(q->column_text(3));
  i.status = status_from(q->column_text(4));
  i.start_version = q->column_text(5);
  i.end_version = q->column_text(6);
  i.started_unix_ms = q->column_int(7);
  i.ended_unix_ms = q->column_int(8);
  i.summary_json = q->column_text(9);
  if (i.status == SessionStatus::kLive && q->column_int(10) != 0)
    i.status = SessionStatus::kInterrupted;
  i.frame_count = q->column_int(11);
  i.stored_bytes = q->column_int(12);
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
  for (std::int64_t id : ids) out.push_back(info(id, filter.with_counts));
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
  proto::FrameBatch all;
  frames_into(session, range, SIZE_MAX, all);
  std::vector<proto::Frame> out;
  out.reserve(static_cast<std::size_t>(all.frames_size()));
  for (proto::Frame& f : *all.mutable_frames()) out.push_back(std::move(f));
  return out;
}

SessionLog::BulkRead::BulkRead(SessionLog& log) : log_(log) {
  const auto use = log_.db_.use();
  if (log_.bulk_reads_++ == 0) log_.db_.exec("PRAGMA mmap_size=" + std::to_string(kBulkMapBytes));
}

SessionLog::BulkRead::~BulkRead() {
  const auto use = log_.db_.use();
  if (--log_.bulk_reads_ == 0) {
    try {
      log_.db_.exec("PRAGMA mmap_size=0");
    } catch (...) {  // a destructor must not throw; the map costs only address space
    }
  }
}

void SessionLog::frames_into(std::int64_t session, const FrameRange& range, std::size_t max_frames,
                             proto::FrameBatch& out) {
  const auto use = db_.use();
  const Codec::ShrinkAfter shrink{*codec_};
  ReadTransaction snapshot(db_);
  status_of(session);  // a clear error for an unknown session
  // A batch holds consecutive sequences, at most kMaxFramesPerBatch of them, so none that
  // starts before from - (kMaxFramesPerBatch - 1) reaches `from`: ?6 lets the key seek
  // there instead of scanning every earlier batch (a page of a long session read in order
  // would otherwise cost the whole session before it).
  auto q = db_.prepare(
      "SELECT payload, first_sequence FROM frame_batches WHERE session_id = ?1 AND "
      "first_sequence >= ?6 AND last_sequence >= ?2 AND first_sequence <= ?3 AND "
      "(?4 IS NULL OR last_time_s >= ?4) AND (?5 IS NULL OR first_time_s <= ?5) "
      "ORDER BY first_sequence");
  const auto clamp64 = [](std::uint64_t v) {
    return static_cast<std::int64_t>(std::min<std::uint64_t>(v, INT64_MAX));
  };
  q.bind(1, session).bind(2, clamp64(range.first_sequence)).bind(3, clamp64(range.last_sequence));
  const auto bind_time = [&q](int index, const std::optional<double>& t) {
    if (t)
      q.bind(index, *t);
    else
      q.bind_null(index);
  };
  bind_time(4, range.from_s);
  bind_time(5, range.to_s);
  constexpr std::uint64_t kReach = kMaxFramesPerBatch - 1;
  q.bind(6, clamp64(range.first_sequence > kReach ? range.first_sequence - kReach : 0));
  proto::FrameBatch batch;
  std::size_t taken = 0;
  while (taken < max_frames && q.step()) {
    decode_batch(session, q.column_blob_view(0), q.column_int(1), batch);
    for (proto::Frame& f : *batch.mutable_frames()) {
      if (taken == max_frames) break;
      if (f.sequence() < range.first_sequence || f.sequence() > range.last_sequence) continue;
      if (range.from_s && f.time_s() < *range.from_s) continue;
      if (range.to_s && f.time_s() > *range.to_s) continue;
      *out.add_frames() = std::move(f);
      ++taken;
    }
  }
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
        case FieldDescriptor::CPPTYPE_STRING: {  // bytes (the spike bits): hex, two a byte
          static constexpr char kHex[] = "0123456789abcdef";
          for (const unsigned char c : reflection->GetString(frame, f))
            out << kHex[c >> 4] << kHex[c & 15];
          break;
        }
        default: break;
      }
    }
    out << "\n";
  }
}

}  // namespace flocke::storage
