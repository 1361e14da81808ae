// A robot session's spool: the folder on the robot that holds what the server does not
// have yet, so a lost link, a restart or a power cut loses nothing the robot was told is
// safe. Its on-disk format is written down here and nowhere else; every write goes
// through the client's Env (client/lib/env.h).
//
//   session-<id>/      one folder per session, inside the robot's spool folder
//     meta             brain, session id, start version, robot, push branch, server:
//                      a line each, written durably once, at the start
//     lock             held by the one process that streams the session
//     frames.log       every batch of frames as a record ([u32 length][FrameBatch], as in
//                      telemetry files), synced before it is sent; a record the power cut
//                      short (or filled with zeros) ends the log
//     acked            the first sequence the server has not acknowledged: a hint written
//                      without a sync, so a cut may lose it or cut it short, which only
//                      means batches are sent again (the server stores a resent batch once)
//     pushed           the version the last push (an autosave) made, written durably: the
//                      parent of the next push
//     end.brain        the learnt brain and, in end.meta, "1" if aborted, then the summary
//                      JSON: the session's end, written durably by finish() (end.meta last,
//                      so an end.meta means the end is whole)
//     *.tmp.*          a durable write a crash interrupted: ignored
// The folder is removed once the server has the session's end.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/lib/env.h"
#include "proto/brain_state.pb.h"
#include "proto/frame.pb.h"

namespace flocke::client {

class SessionSpool {
 public:
  struct Meta {
    std::string brain;
    std::int64_t session_id = 0;
    std::string start_version;
    std::string robot;
    std::string push_branch;
    std::string server;  // HOST:PORT of the server the session lives on
  };
  struct End {
    proto::BrainState state;
    std::string summary_json;
    bool aborted = false;
  };
  // What recovery reads back: every whole batch the log holds, in order.
  struct Log {
    std::vector<proto::FrameBatch> batches;
    std::uint64_t next_sequence = 0;  // past the last frame of the log
  };

  // The folder of a new session in `spool_dir`, meta written and the lock taken. A folder of
  // the same id from another server (a spool carried between servers) is moved aside,
  // never mixed in.
  static SessionSpool create(const std::filesystem::path& spool_dir, const Meta& meta,
                             Env& env = Env::standard());
  // An unfinished session's folder: its meta read (Error(kCorrupt) if it is no spool's) and
  // the lock taken (Error(kConflict) while another process streams it).
  static SessionSpool open(const std::filesystem::path& session_dir, Env& env = Env::standard());
  // The session folders in `spool_dir` that hold a meta, oldest id first.
  static std::vector<std::filesystem::path> unfinished(const std::filesystem::path& spool_dir);

  SessionSpool(SessionSpool&&) noexcept;
  SessionSpool& operator=(SessionSpool&&) noexcept;
  ~SessionSpool();

  const Meta& meta() const { return meta_; }
  const std::filesystem::path& folder() const { return folder_; }

  // Appends the batch to frames.log and syncs it: once this returns it survives a power
  // cut. Error(kIo) if not (the log then ends at the last whole batch).
  void append(const proto::FrameBatch& batch);
  Log read_log() const;

  std::uint64_t acked() const;  // 0 when the hint is missing or cut short
  void set_acked(std::uint64_t next_sequence);
  std::string pushed() const;  // "" when no push has landed
  void set_pushed(const std::string& version);
  void write_end(const End& end);
  std::optional<End> read_end() const;
  // The server has everything: the folder goes.
  void remove();

 private:
  SessionSpool(Env& env, std::filesystem::path folder, Meta meta);
  void lock();

  Env* env_;
  std::filesystem::path folder_;
  Meta meta_;
  std::unique_ptr<FileLock> lock_;
  std::unique_ptr<AppendFile> log_;
};

}  // namespace flocke::client
