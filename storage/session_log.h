// Sessions and their telemetry: one run of one robot with one brain (start and end
// version, kind, status, times, summary) and its frames in zstd batches keyed by
// (session, first sequence number). Appending a batch twice stores it once.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "proto/error.h"
#include "proto/frame.pb.h"
#include "storage/registry_options.h"

namespace flocke::storage {

class Database;

enum class SessionKind { kSim, kHardware };
// kInterrupted: live when the server shut down; its frames are kept and its robot may
// resume() it.
enum class SessionStatus { kLive, kEnded, kAborted, kInterrupted };
std::string_view session_kind_name(SessionKind kind);
std::string_view session_status_name(SessionStatus status);

struct SessionInfo {
  std::int64_t id = 0;
  std::string brain;
  std::string robot;
  SessionKind kind = SessionKind::kSim;
  SessionStatus status = SessionStatus::kLive;
  std::string start_version;
  std::string end_version;  // empty until it ends with a pushed brain
  std::int64_t started_unix_ms = 0;
  std::int64_t ended_unix_ms = 0;  // 0 while live
  std::string summary_json;        // metrics written at the end, "{}" until then
  std::int64_t frame_count = 0;
  std::int64_t stored_bytes = 0;  // compressed frame batches
};

// Which frames to read: sequence numbers [first, last], and times [from, to] in seconds
// when given. The default reads every stored frame.
struct FrameRange {
  std::uint64_t first_sequence = 0;
  std::uint64_t last_sequence = UINT64_MAX;
  std::optional<double> from_s = std::nullopt;
  std::optional<double> to_s = std::nullopt;
};

// Frames a single batch may hold, so one bad client cannot make a huge row.
inline constexpr int kMaxFramesPerBatch = 10000;
// Sequence numbers run from 0 to this (stored as SQLite's signed 64-bit integers).
inline constexpr std::uint64_t kMaxFrameSequence = (1ull << 62);
// A frame's time_s is seconds since its session started: 0 to this (31 years), so it is
// a time every reader can hold (MCAP's nanoseconds in 64 bits, CSV, a range query).
inline constexpr double kMaxFrameTimeS = 1e9;

// Which sessions list() returns (newest first): all fields are optional filters.
struct SessionFilter {
  std::string brain;
  std::string robot;
  bool live_only = false;  // live or interrupted
  int limit = 1000;
  // frame_count and stored_bytes are sums over the session's batches, whose cost grows
  // with the sessions' length: false leaves them 0 (the fleet, the live count).
  bool with_counts = true;
};

// Frames [from, to) of a batch, by their index in it.
struct FrameSpan {
  int from = 0;
  int to = 0;
  bool operator==(const FrameSpan&) const = default;
};

// One batch of append_all(): what it returned (stored, or a resend) or the error it threw,
// and which of its frames were new (the rest were stored already).
struct BatchAppend {
  std::int64_t session = 0;
  const proto::FrameBatch* batch = nullptr;
  bool stored = false;
  std::vector<FrameSpan> new_frames;
  std::optional<Error> error;
};

class SessionLog {
 public:
  // Made by BrainRegistry, on its connection, clock and limits (sessions()).
  SessionLog(Database& db, Clock clock, const RegistryLimits& limits);
  ~SessionLog();
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

  // While one lives, this log's frame reads go through a memory map of the store instead
  // of a pread per 1 kB page: for a scan of a whole long session (a series, a replay),
  // several times faster. Not the default: while the store grows (frames being stored)
  // SQLite maps it again at each transaction, which costs the ingest more than it gains.
  class BulkRead {
   public:
    explicit BulkRead(SessionLog& log);
    ~BulkRead();
    BulkRead(const BulkRead&) = delete;
    BulkRead& operator=(const BulkRead&) = delete;

   private:
    SessionLog& log_;
  };

  // A live session of `brain` on `robot`, starting from `start_version` (a version of it).
  std::int64_t start(std::string_view brain, std::string_view robot, SessionKind kind,
                     std::string_view start_version);
  // Stores a batch (frames with consecutive sequence numbers from batch.first_sequence,
  // each at most kMaxFrameSequence, with times from 0 to kMaxFrameTimeS that never go
  // back). Frames already stored are compared, not stored again: the batch returns false
  // when it held no new frame, whatever batches its frames were first sent in; a frame
  // that differs from the stored one of its sequence is Error(kConflict) naming
  // that sequence, and nothing of the batch is stored. A session that is not live is
  // kInvalidArgument.
  bool append(std::int64_t session, const proto::FrameBatch& batch);
  // append() of many batches (of any sessions) in one transaction, so one fsync covers
  // them all (the server's group commit). Each batch gets its own result or error; if
  // the commit itself fails, every batch has that error and none is stored.
  void append_all(std::vector<BatchAppend>& batches);
  // Ends a live session (ended or aborted), with the version its brain was pushed as
  // (may be empty) and summary metrics as a JSON object.
  void end(std::int64_t session, SessionStatus status, std::string_view end_version,
           std::string_view summary_json);

  // A server shutting down marks every live session interrupted; returns how many.
  int interrupt_live();
  // An interrupted session goes on as live (its robot came back); a live one is a no-op;
  // an ended or aborted one is kInvalidArgument.
  void resume(std::int64_t session);

  // with_counts: as SessionFilter's.
  SessionInfo info(std::int64_t session, bool with_counts = true);
  // Sessions of a brain, newest first.
  std::vector<SessionInfo> of_brain(std::string_view brain);
  std::vector<SessionInfo> list(const SessionFilter& filter);
  std::vector<proto::Frame> frames(std::int64_t session, const FrameRange& range = {});
  // The same frames appended to `out`, at most `max_frames` of them: a page of a long
  // session without a copy of each frame on the way.
  void frames_into(std::int64_t session, const FrameRange& range, std::size_t max_frames,
                   proto::FrameBatch& out);
  // One header line, then one line per frame.
  void export_csv(std::int64_t session, std::ostream& out, const FrameRange& range = {});

 private:
  // The session's status name; Error(kNotFound) for an unknown session.
  std::string status_of(std::int64_t session);
  // append() inside the caller's write transaction, the new frames' spans to `stored`;
  // throws with nothing of the batch written.
  bool append_locked(std::int64_t session, const proto::FrameBatch& batch,
                     std::vector<FrameSpan>& stored);
  // Throws unless the session takes frames (live, not interrupted).
  void require_takes_frames(std::int64_t session);
  // Writes frames [from, to) of `batch` as one stored batch (no check of what is stored).
  void insert_frames(std::int64_t session, const proto::FrameBatch& batch, int from, int to);
  // The frames of a stored batch's payload; Error(kCorrupt) if it does not decode.
  void decode_batch(std::int64_t session, std::span<const std::uint8_t> payload,
                    std::int64_t first_sequence, proto::FrameBatch& out);

  struct Codec;
  Database& db_;
  Clock now_;
  RegistryLimits limits_;
  std::unique_ptr<Codec> codec_;
  int bulk_reads_ = 0;  // BulkReads alive
};

}  // namespace flocke::storage
