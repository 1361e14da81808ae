// One robot session, online or offline. Online: start a session on the server (pulling
// the brain's head, or none for a fresh brain), run the control loop streaming every frame
// through a SessionStream, autosave every few minutes, then stand, count the session into
// the brain's counters and push it on the version it grew from: head if head is still
// there, else the branch <robot>/<session> (said so, never overwriting another robot's
// push). Offline: the brain from and to a folder, frames spooled there, uploaded later by
// sync_offline() as normal sessions, each once.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include "client/lib/server_connection.h"
#include "client/lib/session_brain.h"
#include "client/robot/control_loop.h"

namespace flocke::robot {

struct RobotSessionOptions {
  client::ConnectOptions connect;
  std::string brain;                    // the brain's name on the server
  client::SessionBrainSpec brain_spec;  // body; preset and seed for a fresh brain
  bool fresh = false;                   // a fresh brain instead of the head
  std::string start_spec;               // "" = head; a version or ref to start from
  // "" = head (or <robot>/<session> if head moved on); set: every push goes to this branch.
  std::string push_branch;
  LoopOptions loop;
  std::chrono::seconds autosave_every{300};  // 0 = no autosave
  std::filesystem::path spool_dir = "flocke-spool";
  std::chrono::milliseconds finish_deadline{60'000};  // for the end's push, link loss included
  // Called now and then from the loop's thread (about 1 % of the steps, and at autosaves).
  std::function<void(const std::string& line)> log;
};

struct RobotSessionResult {
  std::int64_t session_id = 0;
  std::string start_version;    // "" for a fresh brain
  std::string end_version;      // "" when the end is still spooled (the server was not reached)
  std::string ref;              // where the push went: "head", a branch, or ""
  bool kept_as_branch = false;  // head had moved on: the learning is on a branch
  bool spooled = false;         // the server was not back in time; recover() finishes it
  SessionFigures figures;
  BrainCounters prior;  // the start brain's counters
  BrainCounters after;  // the pushed brain's
  std::int64_t frames_stored = 0;
  nlohmann::ordered_json summary;  // as stored with the session
};

// Runs one online session. Error(kUnavailable) if the server cannot be reached to start;
// once started, a lost link is reconnected and nothing is lost.
RobotSessionResult run_robot_session(RobotBackend& backend, const RobotSessionOptions& options,
                                     StopFlag& stop);

// Finishes what earlier runs left in `spool_dir` (a robot killed before its end's push
// landed); returns how many sessions it finished.
int finish_unfinished_sessions(const RobotSessionOptions& options);

// The session summary stored with the session: the figures, the start (for replay: fresh
// seed, body, preset), the counters, and the backend's own figures.
nlohmann::ordered_json session_summary(const SessionFigures& figures,
                                       const RobotSessionOptions& options,
                                       const std::string& start_version, const BrainCounters& prior,
                                       const BrainCounters& after, const RobotBackend& backend);

// ---- offline ----
struct OfflineOptions {
  std::filesystem::path dir;  // brain.pb (the brain as it stands), origin, sessions/
  client::SessionBrainSpec brain_spec;
  bool fresh = false;  // a fresh brain even if dir has one
  LoopOptions loop;
  std::function<void(const std::string& line)> log;
};

struct OfflineResult {
  std::filesystem::path session_dir;  // empty: stopped before the first step, nothing kept
  SessionFigures figures;
  BrainCounters prior, after;
  nlohmann::ordered_json summary;  // as written to the session's summary.json
};

// A session with no server: the brain from dir/brain.pb (fresh if there is none), frames
// to dir/sessions/NNNN/frames.log, the learnt brain back to dir/brain.pb.
OfflineResult run_offline_session(RobotBackend& backend, const OfflineOptions& options,
                                  StopFlag& stop);

// Writes `brain`'s `spec` version into dir (brain.pb and origin) for offline sessions.
std::string pull_for_offline(const client::ConnectOptions& connect, const std::string& brain,
                             const std::string& spec, const std::filesystem::path& dir);

struct SyncReport {
  int uploaded = 0;  // sessions uploaded now
  int already = 0;   // uploaded by an earlier sync
  std::vector<std::int64_t> session_ids;
  std::vector<std::string> refs;  // where each one's brain went
};

// Uploads every offline session of dir not yet uploaded, in order, as a normal session of
// `brain`: its frames, and its end brain pushed on the version it started from.
SyncReport sync_offline(const client::ConnectOptions& connect, const std::string& brain,
                        const std::filesystem::path& dir,
                        const std::function<void(const std::string&)>& log = {});

}  // namespace flocke::robot
