// A robot's session on the server with an on-disk spool: frames are batched, written to
// the spool (fsync) and streamed with a bounded window of unacknowledged batches; a lost
// link is reconnected with backoff, the session resumed and every unacknowledged batch
// sent again (the server stores a resent batch once). The end of the session (the learnt
// brain and the summary) is spooled too, so a robot restarted before the server came
// back finishes it with recover(). Nothing acknowledged is sent again after a restart
// except the batches after the last recorded ack, which the server recognises.
//
// Threads: add() and the getters from the control loop; one sender thread does the disk
// and the network, so add() never waits for either.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/lib/env.h"
#include "client/lib/registry.h"
#include "client/lib/server_connection.h"
#include "proto/brain_state.pb.h"
#include "proto/frame.pb.h"

namespace flocke::client {

class SessionSpool;

struct SessionOptions {
  ConnectOptions
      connect;  // attempts is per reconnection round; rounds go on until finish's deadline
  std::string brain;
  std::string kind = "sim";         // sim | hardware
  std::filesystem::path spool_dir;  // required; one folder per session is made inside
  int frames_per_batch = 50;
  int window = 16;  // unacknowledged batches in flight
  // "": pushes go to head on the start version, or, if head moved on meanwhile, to the
  // branch <robot>/<session id>. Set: every push moves this branch and never head.
  std::string push_branch;
  bool fresh = false;           // the robot runs a fresh brain: no start version, nothing to pull
  Env* env = &Env::standard();  // the spool's files (a power-cut one in tests)
};

struct SessionStats {
  std::uint64_t frames_added = 0;
  std::uint64_t batches_spooled = 0;
  std::uint64_t frames_spooled = 0;  // synced to the spool: safe from a power cut
  std::uint64_t batches_acked = 0;
  std::uint64_t batches_resent = 0;  // sent again after a reconnect
  std::uint64_t reconnects = 0;
  std::uint64_t autosaves = 0;  // autosave pushes that landed
  std::string last_push_ref;    // where the last push went: "head", a branch, or ""
  bool link_up = false;
  std::string last_error;  // the last refusal or failure, for the robot's log ("" = none)
};

struct SessionEnd {
  std::string version;  // the version the learnt brain was pushed as
  std::string ref;      // "head", a branch (<robot>/<id>) if head moved on, or ""
  std::int64_t frames_stored = 0;
};

class SessionStream {
 public:
  // Starts a session of options.brain at `start_spec` ("" = head); needs the server now.
  // The start version's state is returned through `start_state` if given. `link`: a
  // connection the caller already holds, which the session then streams on (one link per
  // robot session); else it connects with options.connect.
  static std::unique_ptr<SessionStream> start(const SessionOptions& options,
                                              proto::BrainState* start_state = nullptr,
                                              const std::string& start_spec = "",
                                              std::optional<Registry> link = std::nullopt);
  // The sessions a previous run left unfinished in options.spool_dir.
  static std::vector<std::filesystem::path> unfinished(const std::filesystem::path& spool_dir);
  // Picks one of them up: sends what was not acknowledged and, if its end was spooled,
  // finishes it (wait with finish_spooled()).
  static std::unique_ptr<SessionStream> recover(const SessionOptions& options,
                                                const std::filesystem::path& session_dir);

  // Stops the sender; what is not sent stays in the spool for recover().
  ~SessionStream();
  SessionStream(const SessionStream&) = delete;
  SessionStream& operator=(const SessionStream&) = delete;

  std::int64_t id() const { return id_; }
  const std::string& start_version() const { return start_version_; }
  std::filesystem::path folder() const { return folder_; }

  // One control step's frame; its sequence must be the next (from 0). Never blocks.
  void add(const proto::Frame& frame);
  // Spools the end, waits until every frame is acknowledged, pushes `learned` on the start
  // version and ends the session. Error(kUnavailable) if the server is not back by the
  // deadline: the spool keeps everything and recover() finishes it later.
  SessionEnd finish(const proto::BrainState& learned, const std::string& summary_json,
                    std::chrono::milliseconds deadline, bool aborted = false);
  // Pushes `state` as the brain stands (on the last version pushed), without waiting and
  // without ending the session: the next push, and the end's, grow from it. A save not
  // yet sent is replaced by a newer one; one the link loses is sent once it is back.
  void autosave(const proto::BrainState& state, const std::string& message);
  // Ends a recovered session whose robot died before its end was spooled: every frame
  // of the spool is sent, then the session ends as aborted with `reason` and no push
  // (its brain was lost with the robot; an autosave, if any, is on the server).
  SessionEnd abandon(const std::string& reason, std::chrono::milliseconds deadline);
  // Ends the session once every frame is acknowledged, with `summary_json` and no push:
  // frames that carry no brain (an uploaded telemetry file). abandon() is this, aborted.
  SessionEnd end_without_brain(const std::string& summary_json, bool aborted,
                               std::chrono::milliseconds deadline);
  // For a recovered session whose end was spooled before the restart.
  SessionEnd finish_spooled(std::chrono::milliseconds deadline);
  bool has_spooled_end() const;

  // What the server said of this session: an admin asked it to stop (flocke session
  // stop): end it soon; somebody watches it: its frames carry the spikes.
  struct ServerSays {
    std::atomic<bool> stop_requested{false};
    std::atomic<bool> watched{false};
  };
  bool stop_requested() const { return server_says_->stop_requested; }
  bool watched() const { return server_says_->watched.load(std::memory_order_relaxed); }
  SessionStats stats() const;

 private:
  struct Sender;  // the sender thread, the link and the spool (session_stream.cpp)
  SessionStream(const SessionOptions& options, SessionSpool spool);
  SessionEnd wait_for_end(std::chrono::milliseconds deadline);
  // The frames of a batch not yet full, to the sender.
  void hand_over_pending();

  SessionOptions options_;
  std::int64_t id_;
  std::string start_version_;
  std::filesystem::path folder_;
  proto::FrameBatch pending_;
  std::uint64_t next_sequence_ = 0;
  std::shared_ptr<ServerSays> server_says_ = std::make_shared<ServerSays>();
  std::unique_ptr<Sender> sender_;
};

}  // namespace flocke::client
