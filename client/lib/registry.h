// libflocke-client's typed API: every verb of the wire as a call with named arguments and a
// typed answer, so no program builds a request by hand. A Registry is one authenticated
// link (ServerConnection); its calls may come from any thread. Each call throws the
// server's flocke::Error (its kind and message), Error(kUnavailable) for a lost link, and
// Error(kProtocol) for an answer of another kind than the verb's (proto/README.md, "Who
// may send what", is the table this follows). Lists come as the wire's list messages
// (BrainList, ...), which the CLI's --json prints as they are.
#pragma once

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "client/lib/server_connection.h"
#include "proto/api.pb.h"
#include "proto/brain_state.pb.h"
#include "proto/frame.pb.h"

namespace flocke::client {

// Each struct names what a call needs in its constructor; the rest are fields to set.
struct NewBrain {
  explicit NewBrain(std::string name_, std::string body_ = "freenove")
      : name(std::move(name_)), body(std::move(body_)) {}
  std::string name;
  std::string body = "freenove";  // freenove | go2
  std::string preset;             // "" = the body's default
  std::uint64_t seed = 0;         // 0 = 1
  std::string cpg;                // "" = sine
};

struct Push {
  Push(std::string brain_, const proto::BrainState& state_, std::string parent_)
      : brain(std::move(brain_)), state(&state_), parent(std::move(parent_)) {}
  std::string brain;
  const proto::BrainState* state;  // not copied: it must outlive the call
  std::string parent;              // the version it grew from; "" for the first
  std::string message;
  std::int64_t session_id = 0;     // 0 = none
  std::string branch_on_conflict;  // keep a losing push under this ref instead of refusing it
  std::string branch;              // move this ref instead of head ("" = head)
};

struct NewSession {
  explicit NewSession(std::string brain_) : brain(std::move(brain_)) {}
  std::string brain;
  std::string kind = "sim";  // sim | hardware
  std::string spec;          // start version; "" = head
  bool with_state = false;   // the answer carries the start state (a pull in the same trip)
  bool fresh = false;        // a fresh brain: no start version
};

struct EndSession {
  explicit EndSession(std::int64_t session_id_) : session_id(session_id_) {}
  std::int64_t session_id;
  bool aborted = false;
  std::string end_version;   // the version the brain was pushed as ("" = none)
  std::string summary_json;  // "" = {}
};

struct SessionQuery {
  std::string brain;  // "" = any
  std::string robot;  // "" = any
  bool live_only = false;
  std::uint32_t limit = 0;  // 0 = 100
};

struct JobSpec {
  JobSpec(std::string brain_, std::int64_t steps_) : brain(std::move(brain_)), steps(steps_) {}
  std::string brain;
  std::string scene;  // flat | wall | light | ball; "" = flat
  std::int64_t steps;
  std::uint64_t seed = 0;  // 0 = 1
  std::string base;        // version spec; "" = head
  bool fresh = false;
  std::vector<std::string> without;
  std::string course;  // seeded | reference; "" = seeded
};

class Registry {
 public:
  using EventHandler = ServerConnection::EventHandler;

  // Connects (with the options' retries) and says Hello.
  static Registry connect(const ConnectOptions& options);
  explicit Registry(std::shared_ptr<ServerConnection> connection);

  ServerConnection& connection() { return *connection_; }
  // Who the token is, as the server's Hello answered.
  const proto::HelloReply& hello() const { return connection_->hello(); }

  // The server.
  void ping();
  proto::ServerStatus server_status();

  // Brains and their versions. A `spec` is a version id, a prefix, a ref or ref~N.
  proto::Brain create_brain(const NewBrain& brain);
  proto::BrainList brains();
  proto::Brain brain(const std::string& name);
  void delete_brain(const std::string& name);
  proto::VersionList log(const std::string& brain, std::uint32_t limit = 0);  // newest first
  proto::Diff diff(const std::string& brain, const std::string& from, const std::string& to);
  proto::RefPosition tag(const std::string& brain, const std::string& tag,
                         const std::string& target = "");
  proto::RefPosition rollback(const std::string& brain, const std::string& target,
                              const std::string& ref = "", const std::string& why = "");
  proto::RefPosition undo(const std::string& brain, const std::string& ref = "");
  proto::RefLog ref_log(const std::string& brain, const std::string& ref = "");
  proto::Pulled pull(const std::string& brain, const std::string& spec = "");
  proto::Pushed push(const Push& push);
  proto::Pushed import_brain(const std::string& name, const proto::BrainState& state,
                             const std::string& body = "", const std::string& message = "");

  // Sessions.
  proto::SessionStarted start_session(const NewSession& session);
  proto::FramesAck append_frames(std::int64_t session_id, const proto::FrameBatch& batch);
  // The same without waiting, for a window of batches in flight: the future holds the
  // answer (a FramesAck) or the error.
  std::future<proto::Response> send_frames(std::int64_t session_id, const proto::FrameBatch& batch);
  proto::Session end_session(const EndSession& end);
  proto::Session resume_session(std::int64_t session_id);
  proto::SessionList sessions(const SessionQuery& query = {});
  proto::Session session(std::int64_t session_id);
  proto::Session stop_session(std::int64_t session_id, const std::string& reason = "");
  std::string export_csv(std::int64_t session_id);
  // One page of stored frames from `from_sequence` on (empty: no more); every_frame pages
  // through them all, `page_frames` a page (0 = the server's default).
  proto::FrameBatch read_frames(std::int64_t session_id, std::uint64_t from_sequence = 0,
                                std::uint32_t limit = 0);
  void every_frame(std::int64_t session_id, const std::function<void(const proto::Frame&)>& each,
                   std::uint32_t page_frames = 0);
  proto::Series series(std::int64_t session_id, std::uint32_t buckets = 0,
                       const std::vector<std::string>& columns = {});
  proto::ReplayVerdict replay(std::int64_t session_id);
  // Watches a live session: `on_event` gets its frames and its end (on the link's thread)
  // until the watch ends or the link closes. Returns the session as the watch began.
  proto::Session watch_session(std::int64_t session_id, EventHandler on_event);

  // Training jobs.
  proto::Job submit_job(const JobSpec& job);
  proto::JobList jobs();
  proto::Job job(std::int64_t job_id);
  proto::Job cancel_job(std::int64_t job_id);
  // `on_event` gets the job's progress until it ends; returns the job as the watch began.
  proto::Job watch_job(std::int64_t job_id, EventHandler on_event);

  // Robots and users.
  std::string add_principal(const std::string& name, const std::string& kind,
                            const std::string& role = "");  // the new token
  proto::PrincipalList principals();
  proto::RobotList robots();
  void grant(const std::string& name, const std::string& brain);
  void revoke(const std::string& name, const std::string& brain);
  std::string rotate_token(const std::string& name);  // the new token
  void remove_principal(const std::string& name);

 private:
  std::shared_ptr<ServerConnection> connection_;
};

}  // namespace flocke::client
