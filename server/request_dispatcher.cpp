// Request handlers over the registry, with the role checks in front of each.
#include "server/request_dispatcher.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>

#include "core/ablation.h"
#include "core/brain.h"
#include "core/brain_diff.h"
#include "core/brain_state.h"
#include "models/brain_defaults.h"
#include "models/training.h"
#include "server/job_spec.h"
#include "server/wire_convert.h"

namespace flocke::server {
namespace {

using storage::Role;

Error denied(const Caller& caller, const std::string& what) {
  return Error(ErrorKind::kPermissionDenied, "'" + caller.name + "' (" +
                                                 std::string(storage::role_name(caller.role)) +
                                                 ") may not " + what);
}

Error invalid(const std::string& message) { return Error(ErrorKind::kInvalidArgument, message); }

void require_admin(const Caller& caller, const std::string& what) {
  if (caller.role != Role::kAdmin) throw denied(caller, what);
}

// Reads of a brain: admins and viewers read all; a robot its granted brains.
void require_read(storage::BrainRegistry& reg, const Caller& caller, const std::string& brain) {
  if (caller.role == Role::kRobot && !reg.accounts().is_granted(caller.name, brain)) {
    throw denied(caller, "reach brain '" + brain + "': it is not granted to it");
  }
}

// Pushes and sessions: admins, and robots on their granted brains.
void require_write(storage::BrainRegistry& reg, const Caller& caller, const std::string& brain) {
  if (caller.role == Role::kViewer) throw denied(caller, "change brain '" + brain + "'");
  require_read(reg, caller, brain);
}

// A session: an admin or viewer sees any; a robot only its own.
storage::SessionInfo session_for(storage::BrainRegistry& reg, const Caller& caller,
                                 std::int64_t id) {
  storage::SessionInfo s = reg.sessions().info(id);
  if (caller.role == Role::kRobot && s.robot != caller.name) {
    throw denied(caller, "reach session " + std::to_string(id) + " of robot '" + s.robot + "'");
  }
  return s;
}

storage::Author author_of(const Caller& caller) {
  return storage::Author{
      caller.role == Role::kRobot ? storage::AuthorKind::kRobot : storage::AuthorKind::kUser,
      caller.name};
}

std::string or_head(const std::string& ref) { return ref.empty() ? "head" : ref; }

proto::Brain brain_detail(storage::BrainRegistry& reg, const storage::BrainInfo& info) {
  proto::Brain out;
  out.set_name(info.name);
  out.set_body(info.body);
  out.set_preset(info.topology_preset);
  out.set_fingerprint(info.topology_fingerprint);
  out.set_created_unix_ms(info.created_unix_ms);
  for (const auto& [ref, version] : reg.refs(info.name)) (*out.mutable_refs())[ref] = version;
  if (const auto head = reg.ref(info.name, "head"))
    *out.mutable_head() = to_wire(reg.version(*head));
  return out;
}

std::int64_t job_session(storage::BrainRegistry& reg, std::int64_t job) {
  storage::SessionFilter filter;
  filter.robot = job_robot_name(job);
  filter.limit = 1;
  const auto sessions = reg.sessions().list(filter);
  return sessions.empty() ? 0 : sessions.front().id;
}

proto::Job job_detail(storage::BrainRegistry& reg, const storage::JobInfo& info) {
  proto::Job out = to_wire(info);
  out.set_session_id(job_session(reg, info.id));
  return out;
}

// ReadFrames' caps: ~350 bytes a frame makes 20000 about 7 MB, far under the default 64 MiB
// frame; a smaller configured max_frame_bytes is honoured by counting bytes too.
constexpr std::uint32_t kDefaultReadFrames = 5000;
constexpr std::uint32_t kMaxReadFrames = 20000;
// The Envelope, Response and FrameBatch around the frames, generously.
constexpr std::size_t kReadFramesOverheadBytes = 1024;

// The frames of one ReadFrames answer: those from r.from_sequence() on, at most the limit
// and what fits in `max_frame_bytes`.
proto::FrameBatch read_frame_page(storage::BrainRegistry& reg, const proto::ReadFrames& r,
                                  std::uint32_t max_frame_bytes) {
  const std::uint64_t limit =
      r.limit() == 0 ? kDefaultReadFrames : std::min(r.limit(), kMaxReadFrames);
  const std::uint64_t from = r.from_sequence();
  const std::uint64_t last_possible = storage::kMaxFrameSequence;
  proto::FrameBatch out;
  // Sequences are dense in a normal session, so [from, from + limit) holds the page; past a
  // gap the window doubles, so the work grows with the gap, not with the rest of the session.
  for (std::uint64_t width = limit; from <= last_possible; width *= 2) {
    storage::FrameRange range;
    range.first_sequence = from;
    range.last_sequence = width - 1 >= last_possible - from ? last_possible : from + width - 1;
    reg.sessions().frames_into(r.session_id(), range, limit, out);
    if (out.frames_size() > 0 || range.last_sequence == last_possible) break;
  }
  if (out.frames_size() == 0) {
    out.set_first_sequence(from);
    return out;
  }
  out.set_first_sequence(out.frames(0).sequence());
  const std::size_t budget_bytes = max_frame_bytes - kReadFramesOverheadBytes;
  std::size_t bytes = 0;
  for (int i = 0; i < out.frames_size(); ++i) {
    bytes += out.frames(i).ByteSizeLong() + 6;  // its tag and length prefix, at most
    if (bytes > budget_bytes) {
      if (i == 0) {
        throw Error(ErrorKind::kTooLarge, "frame " + std::to_string(out.frames(0).sequence()) +
                                              " of session " + std::to_string(r.session_id()) +
                                              " does not fit in one wire frame of this server");
      }
      out.mutable_frames()->DeleteSubrange(i, out.frames_size() - i);
      break;
    }
  }
  return out;
}

// A fresh brain of `body`, saved: what `brain create` stores as the first version.
proto::BrainState fresh_brain_state(const proto::CreateBrain& request) {
  const BodyDescription body = body_description_by_name(request.body());
  BrainChoice choice;
  choice.preset = request.preset();
  choice.seed = request.seed() == 0 ? 1 : request.seed();
  choice.cpg = cpg_kind_from_name(request.cpg().empty() ? "sine" : request.cpg());
  const Brain brain(default_brain_config(body, choice));
  return save_brain_state(brain);
}

}  // namespace

Caller RequestDispatcher::authenticate(const proto::Hello& hello) {
  if (hello.protocol_version() != proto::PROTOCOL_VERSION) {
    throw Error(ErrorKind::kProtocol,
                "this server speaks protocol version " + std::to_string(proto::PROTOCOL_VERSION) +
                    ", the client sent version " + std::to_string(hello.protocol_version()) +
                    ": use a flocke client of the same release");
  }
  auto reg = context_.pool.acquire();
  const auto who = reg->accounts().authenticate(hello.token());
  if (!who) {
    throw Error(ErrorKind::kUnauthenticated,
                hello.token().empty() ? "no token: pass --token or set FLOCKE_TOKEN"
                                      : "the token is not valid (revoked, rotated or mistyped)");
  }
  return Caller{who->name, who->role};
}

proto::Response RequestDispatcher::handle(const Caller& caller, const proto::Request& request,
                                          const RequestOrigin& origin) {
  using R = proto::Request;
  auto reg_lease = context_.pool.acquire();
  storage::BrainRegistry& reg = *reg_lease;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kServerStatus: {
      auto* s = response.mutable_server_status();
      s->set_server("flocke-server " FLOCKE_VERSION);
      s->set_uptime_s(context_.uptime_s());
      s->set_connections(static_cast<std::uint32_t>(context_.metrics.connections.load()));
      storage::SessionFilter live;
      live.live_only = true;
      live.limit = 1'000'000;
      s->set_live_sessions(static_cast<std::uint32_t>(reg.sessions().list(live).size()));
      const JobCounts jobs = count_jobs(reg);
      s->set_queued_jobs(jobs.queued);
      s->set_running_jobs(jobs.running);
      s->set_brains(reg.brains().size());
      s->set_store_bytes(context_.store_bytes());
      if (caller.role == Role::kAdmin) s->set_data_dir(context_.config.data_dir.string());
      break;
    }

    // ---- brains and versions ----
    case R::kCreateBrain: {
      const auto& r = request.create_brain();
      require_admin(caller, "create brains");
      if (!storage::is_valid_name(r.name())) {
        throw invalid("'" + r.name() +
                      "' is not a brain name (1-64 of a-z 0-9 . _ -, starting with a letter or "
                      "digit)");
      }
      const proto::BrainState state = fresh_brain_state(r);
      reg.create_brain(r.name(), r.body(), state.topology_preset(), state.topology_fingerprint());
      storage::PushOptions push;
      push.author = author_of(caller);
      push.message = "created";
      try {
        reg.push(r.name(), state, push);
      } catch (const Error&) {
        // No brain without its first version (a full disk between the two): take it back.
        try {
          reg.delete_brain(r.name());
        } catch (const Error&) {
        }
        throw;
      }
      *response.mutable_brain() = brain_detail(reg, reg.brain(r.name()));
      break;
    }
    case R::kListBrains: {
      auto* list = response.mutable_brains();
      for (const auto& b : reg.brains()) {
        if (caller.role == Role::kRobot && !reg.accounts().is_granted(caller.name, b.name))
          continue;
        *list->add_brains() = brain_detail(reg, b);
      }
      break;
    }
    case R::kShowBrain: {
      const std::string& name = request.show_brain().name();
      require_read(reg, caller, name);
      *response.mutable_brain() = brain_detail(reg, reg.brain(name));
      break;
    }
    case R::kBrainLog: {
      const auto& r = request.brain_log();
      require_read(reg, caller, r.brain());
      auto* list = response.mutable_versions();
      for (const auto& v : reg.versions(r.brain())) {
        if (r.limit() != 0 && list->versions_size() >= static_cast<int>(r.limit())) break;
        *list->add_versions() = to_wire(v);
      }
      break;
    }
    case R::kDiff: {
      const auto& r = request.diff();
      require_read(reg, caller, r.brain());
      const std::string from = reg.resolve(r.brain(), r.from().empty() ? "head~1" : r.from());
      const std::string to = reg.resolve(r.brain(), or_head(r.to()));
      proto::Diff diff = to_wire(diff_brain_states(reg.checkout(from), reg.checkout(to)));
      diff.set_from(from);
      diff.set_to(to);
      *response.mutable_diff() = std::move(diff);
      break;
    }
    case R::kTag: {
      const auto& r = request.tag();
      require_admin(caller, "tag versions");
      if (r.tag() == "head") throw invalid("'head' moves by push and rollback, not by tag");
      const std::string target = reg.resolve(r.brain(), or_head(r.target()));
      const std::string current = reg.ref(r.brain(), r.tag()).value_or("");
      reg.move_ref(r.brain(), r.tag(), current, target, caller.name, "tag");
      response.mutable_ref()->set_ref(r.tag());
      response.mutable_ref()->set_version(target);
      break;
    }
    case R::kRollback: {
      const auto& r = request.rollback();
      require_admin(caller, "roll back refs");
      if (r.target().empty()) throw invalid("a rollback needs a target version (id, ref or ref~N)");
      const std::string ref = or_head(r.ref());
      const std::string now = reg.rollback(r.brain(), ref, r.target(), caller.name,
                                           r.why().empty() ? "rollback to " + r.target() : r.why());
      response.mutable_ref()->set_ref(ref);
      response.mutable_ref()->set_version(now);
      break;
    }
    case R::kUndo: {
      const auto& r = request.undo();
      require_admin(caller, "undo ref moves");
      const std::string ref = or_head(r.ref());
      response.mutable_ref()->set_ref(ref);
      response.mutable_ref()->set_version(reg.undo(r.brain(), ref, caller.name));
      break;
    }
    case R::kDeleteBrain: {
      require_admin(caller, "delete brains");
      reg.delete_brain(request.delete_brain().name());
      response.mutable_done();
      break;
    }
    case R::kImportBrain: {
      const auto& r = request.import_brain();
      require_admin(caller, "import brains");
      check_brain_state(r.state());
      std::string parent;
      try {
        const auto info = reg.brain(r.name());
        if (info.topology_preset != r.state().topology_preset()) {
          throw invalid("brain '" + r.name() + "' is a " + info.topology_preset +
                        " brain; the file holds a " + r.state().topology_preset() + " one");
        }
        parent = reg.ref(r.name(), "head").value_or("");
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::kNotFound) throw;
        reg.create_brain(r.name(), r.body().empty() ? "freenove" : r.body(),
                         r.state().topology_preset(), r.state().topology_fingerprint());
      }
      storage::PushOptions push;
      push.parent = parent;
      push.author = storage::Author{storage::AuthorKind::kImport, caller.name};
      push.message = r.message().empty() ? "import" : r.message();
      *response.mutable_pushed() = to_wire(reg.push(r.name(), r.state(), push));
      break;
    }
    case R::kPull: {
      const auto& r = request.pull();
      require_read(reg, caller, r.brain());
      const std::string id = reg.resolve(r.brain(), or_head(r.spec()));
      auto* out = response.mutable_pulled();
      *out->mutable_version() = to_wire(reg.version(id));
      *out->mutable_state() = reg.checkout(id);
      context_.metrics.pulls.fetch_add(1, std::memory_order_relaxed);
      break;
    }
    case R::kPush: {
      const auto& r = request.push();
      require_write(reg, caller, r.brain());
      storage::PushOptions push;
      push.parent = r.parent();
      push.author = author_of(caller);
      push.message = r.message();
      if (r.session_id() != 0) {
        session_for(reg, caller, r.session_id());
        push.session = r.session_id();
      }
      push.branch_on_conflict = r.branch_on_conflict();
      push.branch = r.branch();
      *response.mutable_pushed() = to_wire(reg.push(r.brain(), r.state(), push));
      context_.metrics.pushes.fetch_add(1, std::memory_order_relaxed);
      break;
    }
    case R::kRefLog: {
      const auto& r = request.ref_log();
      require_read(reg, caller, r.brain());
      response.mutable_ref_log();
      for (const auto& m : reg.ref_log(r.brain(), or_head(r.ref())))
        *response.mutable_ref_log()->add_moves() = to_wire(m);
      break;
    }

    // ---- sessions ----
    case R::kStartSession: {
      const auto& r = request.start_session();
      require_write(reg, caller, r.brain());
      storage::SessionKind kind;
      if (r.kind() == "sim" || r.kind().empty())
        kind = storage::SessionKind::kSim;
      else if (r.kind() == "hardware")
        kind = storage::SessionKind::kHardware;
      else
        throw invalid("a session is of kind sim or hardware, not '" + r.kind() + "'");
      std::string start;
      if (r.fresh() && !r.spec().empty())
        throw invalid("a fresh session has no start version: give fresh or a spec, not both");
      if (!r.fresh() && (!r.spec().empty() || reg.ref(r.brain(), "head")))
        start = reg.resolve(r.brain(), or_head(r.spec()));
      const std::int64_t id = reg.sessions().start(r.brain(), caller.name, kind, start);
      auto* out = response.mutable_session_started();
      *out->mutable_session() = to_wire(reg.sessions().info(id));
      if (r.with_state() && !start.empty()) *out->mutable_state() = reg.checkout(start);
      context_.hub.attach_robot(id, WatchHub::Watcher{origin.sink, origin.request_id});
      break;
    }
    case R::kEndSession: {
      const auto& r = request.end_session();
      const auto s = session_for(reg, caller, r.session_id());
      if (caller.role == Role::kViewer) throw denied(caller, "end sessions");
      reg.sessions().end(
          r.session_id(),
          r.aborted() ? storage::SessionStatus::kAborted : storage::SessionStatus::kEnded,
          r.end_version(), r.summary_json().empty() ? "{}" : r.summary_json());
      context_.hub.end_session_watch(r.session_id(), r.aborted() ? "aborted" : "ended");
      *response.mutable_session() = to_wire(reg.sessions().info(s.id));
      break;
    }
    case R::kResumeSession: {
      const std::int64_t id = request.resume_session().session_id();
      const auto s = session_for(reg, caller, id);
      if (s.robot != caller.name) throw denied(caller, "resume another robot's session");
      reg.sessions().resume(id);
      context_.hub.attach_robot(id, WatchHub::Watcher{origin.sink, origin.request_id});
      *response.mutable_session() = to_wire(reg.sessions().info(id));
      break;
    }
    case R::kListSessions: {
      const auto& r = request.list_sessions();
      storage::SessionFilter filter;
      filter.brain = r.brain();
      filter.robot = caller.role == Role::kRobot ? caller.name : r.robot();
      filter.live_only = r.live_only();
      filter.limit = r.limit() == 0 ? 100 : static_cast<int>(std::min(r.limit(), 100000u));
      response.mutable_sessions();  // the reply kind, also for an empty list
      for (const auto& s : reg.sessions().list(filter))
        *response.mutable_sessions()->add_sessions() = to_wire(s);
      break;
    }
    case R::kShowSession: {
      *response.mutable_session() =
          to_wire(session_for(reg, caller, request.show_session().session_id()));
      break;
    }
    case R::kExportSession: {
      const std::int64_t id = request.export_session().session_id();
      session_for(reg, caller, id);
      std::ostringstream csv;
      reg.sessions().export_csv(id, csv);
      if (csv.tellp() > static_cast<std::streamoff>(context_.config.max_frame_bytes) - 1024) {
        throw Error(ErrorKind::kTooLarge, "session " + std::to_string(id) +
                                              " is too long to export over the wire in one piece");
      }
      response.mutable_csv()->set_csv(csv.str());
      break;
    }
    case R::kReadFrames: {
      const auto& r = request.read_frames();
      session_for(reg, caller, r.session_id());
      *response.mutable_frames() = read_frame_page(reg, r, context_.config.max_frame_bytes);
      break;
    }
    case R::kStopSession: {
      const auto& r = request.stop_session();
      require_admin(caller, "stop sessions");
      const auto s = reg.sessions().info(r.session_id());
      if (s.status != storage::SessionStatus::kLive &&
          s.status != storage::SessionStatus::kInterrupted) {
        throw invalid("session " + std::to_string(s.id) + " has " +
                      std::string(storage::session_status_name(s.status)) + ": nothing to stop");
      }
      proto::StopRequested stop;
      stop.set_session_id(s.id);
      stop.set_reason(r.reason().empty() ? "stopped by " + caller.name : r.reason());
      stop.set_by(caller.name);
      context_.hub.request_stop(s.id, stop);
      *response.mutable_session() = to_wire(s);
      break;
    }
    case R::kWatchSession: {
      const std::int64_t id = request.watch_session().session_id();
      const auto s = session_for(reg, caller, id);
      if (s.status != storage::SessionStatus::kLive &&
          s.status != storage::SessionStatus::kInterrupted) {
        throw invalid("session " + std::to_string(id) + " has " +
                      std::string(storage::session_status_name(s.status)) +
                      ": there is nothing live to watch (export it instead)");
      }
      context_.hub.watch_session(id, WatchHub::Watcher{origin.sink, origin.request_id});
      *response.mutable_session() = to_wire(s);
      break;
    }

    // ---- jobs ----
    case R::kSubmitJob: {
      const auto& r = request.submit_job();
      require_admin(caller, "submit jobs");
      const auto brain = reg.brain(r.brain());
      const JobSpec spec = job_spec_from_request(r, brain.body, context_.config.max_job_steps);
      std::string base;
      if (!r.fresh()) {
        if (!r.base().empty())
          base = reg.resolve(r.brain(), r.base());
        else
          base = reg.ref(r.brain(), "head").value_or("");
      }
      const std::int64_t id = reg.jobs().submit(r.brain(), job_spec_json(spec), base);
      if (context_.jobs) context_.jobs->job_submitted();
      *response.mutable_job() = job_detail(reg, reg.jobs().info(id));
      break;
    }
    case R::kListJobs: {
      if (caller.role == Role::kRobot) throw denied(caller, "list jobs");
      response.mutable_jobs();
      for (const auto& j : reg.jobs().list()) *response.mutable_jobs()->add_jobs() = to_wire(j);
      break;
    }
    case R::kShowJob: {
      if (caller.role == Role::kRobot) throw denied(caller, "see jobs");
      *response.mutable_job() = job_detail(reg, reg.jobs().info(request.show_job().job_id()));
      break;
    }
    case R::kWatchJob: {
      if (caller.role == Role::kRobot) throw denied(caller, "watch jobs");
      const std::int64_t id = request.watch_job().job_id();
      reg.jobs().info(id);  // kNotFound before anything is subscribed
      context_.hub.watch_job(id, WatchHub::Watcher{origin.sink, origin.request_id});
      // Read after subscribing, so an end in between is either seen here or published.
      const auto info = reg.jobs().info(id);
      if (info.status != storage::JobStatus::kQueued &&
          info.status != storage::JobStatus::kRunning) {
        proto::Event ended;
        ended.mutable_watch_ended()->set_reason(std::string(storage::job_status_name(info.status)));
        context_.hub.publish_job(id, ended, true);
      }
      *response.mutable_job() = job_detail(reg, info);
      break;
    }
    case R::kCancelJob: {
      require_admin(caller, "cancel jobs");
      const std::int64_t id = request.cancel_job().job_id();
      reg.jobs().cancel(id);
      if (context_.jobs) context_.jobs->job_cancelled(id);
      *response.mutable_job() = job_detail(reg, reg.jobs().info(id));
      break;
    }

    // ---- robots and users ----
    case R::kAddPrincipal: {
      const auto& r = request.add_principal();
      require_admin(caller, "add robots or users");
      storage::PrincipalKind kind;
      if (r.kind() == "robot")
        kind = storage::PrincipalKind::kRobot;
      else if (r.kind() == "user")
        kind = storage::PrincipalKind::kUser;
      else
        throw invalid("a principal is a robot or a user, not '" + r.kind() + "'");
      const Role role =
          r.role().empty() ? (kind == storage::PrincipalKind::kRobot ? Role::kRobot : Role::kViewer)
                           : storage::role_from_name(r.role());
      response.mutable_token()->set_name(r.name());
      response.mutable_token()->set_token(reg.accounts().add(r.name(), kind, role));
      break;
    }
    case R::kListPrincipals: {
      require_admin(caller, "list robots and users");
      response.mutable_principals();
      for (const auto& p : reg.accounts().list())
        *response.mutable_principals()->add_principals() =
            to_wire(p, reg.accounts().grants(p.name));
      break;
    }
    case R::kGrant: {
      require_admin(caller, "grant brains");
      reg.accounts().grant(request.grant().name(), request.grant().brain());
      response.mutable_done();
      break;
    }
    case R::kRevoke: {
      require_admin(caller, "revoke grants");
      reg.accounts().revoke(request.revoke().name(), request.revoke().brain());
      response.mutable_done();
      break;
    }
    case R::kRotateToken: {
      const std::string& name = request.rotate_token().name();
      if (name != caller.name) require_admin(caller, "rotate another's token");
      response.mutable_token()->set_name(name);
      response.mutable_token()->set_token(reg.accounts().rotate_token(name));
      break;
    }
    case R::kRemovePrincipal: {
      require_admin(caller, "remove robots or users");
      if (request.remove_principal().name() == caller.name)
        throw invalid("an admin cannot remove itself (another admin can)");
      reg.accounts().remove(request.remove_principal().name());
      response.mutable_done();
      break;
    }

    case R::kHello: throw Error(ErrorKind::kProtocol, "Hello comes once, first");
    case R::kPing:
    case R::kAppendFrames:
      throw Error(ErrorKind::kProtocol, "ping and frames are answered by the connection");
    case R::KIND_NOT_SET:
      throw Error(ErrorKind::kProtocol,
                  "a request of no kind this server knows (empty, or from a newer client)");
  }
  return response;
}

}  // namespace flocke::server
