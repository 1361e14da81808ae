// The sessions noun: start, end, resume, list, show, export, read frames, stop, watch.
#include "server/handlers/handlers.h"

#include <optional>
#include <sstream>

#include "proto/wire_defaults.h"
#include "server/replay_verdict.h"
#include "server/session_series.h"
#include "server/wire_convert.h"

namespace flocke::server {

using storage::Role;
namespace {

using wire::kDefaultReadFrames;  // ReadFrames' caps (proto/wire_defaults.h)
using wire::kMaxReadFrames;
// From this many frames a page is read as a scan.
constexpr std::uint64_t kBulkReadFrames = 2000;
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
  // A page of thousands of frames is a scan (a bulk reader paging through a session): read
  // through the memory map rather than a pread per 1 kB page (SessionLog::BulkRead).
  std::optional<storage::SessionLog::BulkRead> mapped;
  if (limit >= kBulkReadFrames) mapped.emplace(reg.sessions());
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

}  // namespace

proto::Response handle_sessions(const HandlerCall& call, const proto::Request& request) {
  using R = proto::Request;
  storage::BrainRegistry& reg = call.reg;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kStartSession: {
      const auto& r = request.start_session();
      require_write(reg, call.caller, r.brain());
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
      const std::int64_t id = reg.sessions().start(r.brain(), call.caller.name, kind, start);
      auto* out = response.mutable_session_started();
      *out->mutable_session() = to_wire(reg.sessions().info(id));
      if (r.with_state() && !start.empty()) *out->mutable_state() = reg.checkout(start);
      call.context.hub.attach_robot(id,
                                    WatchHub::Watcher{call.origin.sink, call.origin.request_id});
      proto::FleetEvent started = fleet_event(call, "session_started", r.brain());
      started.set_session_id(id);
      started.set_version(start);
      call.context.hub.publish_fleet(std::move(started));
      return response;
    }
    case R::kEndSession: {
      const auto& r = request.end_session();
      const auto s = session_for(reg, call.caller, r.session_id());
      if (call.caller.role == Role::kViewer) throw denied(call.caller, "end sessions");
      reg.sessions().end(
          r.session_id(),
          r.aborted() ? storage::SessionStatus::kAborted : storage::SessionStatus::kEnded,
          r.end_version(), r.summary_json().empty() ? "{}" : r.summary_json());
      call.context.hub.end_session_watch(r.session_id(), r.aborted() ? "aborted" : "ended");
      *response.mutable_session() = to_wire(reg.sessions().info(s.id));
      proto::FleetEvent ended = fleet_event(call, "session_ended", s.brain);
      ended.set_robot(s.robot);
      ended.set_session_id(s.id);
      ended.set_version(r.end_version());
      ended.set_why(response.session().status());
      call.context.hub.publish_fleet(std::move(ended));
      return response;
    }
    case R::kResumeSession: {
      const std::int64_t id = request.resume_session().session_id();
      const auto s = session_for(reg, call.caller, id);
      if (s.robot != call.caller.name) throw denied(call.caller, "resume another robot's session");
      reg.sessions().resume(id);
      call.context.hub.attach_robot(id,
                                    WatchHub::Watcher{call.origin.sink, call.origin.request_id});
      *response.mutable_session() = to_wire(reg.sessions().info(id));
      proto::FleetEvent resumed = fleet_event(call, "session_started", s.brain);
      resumed.set_session_id(id);
      call.context.hub.publish_fleet(std::move(resumed));
      return response;
    }
    case R::kListSessions: {
      const auto& r = request.list_sessions();
      storage::SessionFilter filter;
      filter.brain = r.brain();
      filter.robot = call.caller.role == Role::kRobot ? call.caller.name : r.robot();
      filter.live_only = r.live_only();
      filter.limit = r.limit() == 0 ? 100 : static_cast<int>(std::min(r.limit(), 100000u));
      response.mutable_sessions();  // the reply kind, also for an empty list
      for (const auto& s : reg.sessions().list(filter))
        *response.mutable_sessions()->add_sessions() = to_wire(s);
      return response;
    }
    case R::kShowSession: {
      *response.mutable_session() =
          to_wire(session_for(reg, call.caller, request.show_session().session_id()));
      return response;
    }
    case R::kExportSession: {
      const std::int64_t id = request.export_session().session_id();
      session_for(reg, call.caller, id);
      std::ostringstream csv;
      reg.sessions().export_csv(id, csv);
      if (csv.tellp() > static_cast<std::streamoff>(call.context.config.max_frame_bytes) - 1024) {
        throw Error(ErrorKind::kTooLarge, "session " + std::to_string(id) +
                                              " is too long to export over the wire in one piece");
      }
      response.mutable_csv()->set_csv(csv.str());
      return response;
    }
    case R::kReadFrames: {
      const auto& r = request.read_frames();
      session_for(reg, call.caller, r.session_id());
      *response.mutable_frames() = read_frame_page(reg, r, call.context.config.max_frame_bytes);
      return response;
    }
    case R::kStopSession: {
      const auto& r = request.stop_session();
      require_admin(call.caller, "stop sessions");
      const auto s = reg.sessions().info(r.session_id());
      if (s.status != storage::SessionStatus::kLive &&
          s.status != storage::SessionStatus::kInterrupted) {
        throw invalid("session " + std::to_string(s.id) + " has " +
                      std::string(storage::session_status_name(s.status)) + ": nothing to stop");
      }
      proto::StopRequested stop;
      stop.set_session_id(s.id);
      stop.set_reason(r.reason().empty() ? "stopped by " + call.caller.name : r.reason());
      stop.set_by(call.caller.name);
      call.context.hub.request_stop(s.id, stop);
      *response.mutable_session() = to_wire(s);
      return response;
    }
    case R::kReadSeries: {
      const auto& r = request.read_series();
      const auto s = session_for(reg, call.caller, r.session_id());
      *response.mutable_series() =
          read_series(reg.sessions(), s.id, static_cast<std::uint64_t>(s.frame_count), r);
      return response;
    }
    case R::kReplaySession: {
      const auto s = session_for(reg, call.caller, request.replay_session().session_id());
      *response.mutable_replay() = replay_stored_session(reg, s);
      return response;
    }
    case R::kWatchSession: {
      const std::int64_t id = request.watch_session().session_id();
      const auto s = session_for(reg, call.caller, id);
      if (s.status != storage::SessionStatus::kLive &&
          s.status != storage::SessionStatus::kInterrupted) {
        throw invalid("session " + std::to_string(id) + " has " +
                      std::string(storage::session_status_name(s.status)) +
                      ": there is nothing live to watch (export it instead)");
      }
      call.context.hub.watch_session(id,
                                     WatchHub::Watcher{call.origin.sink, call.origin.request_id});
      *response.mutable_session() = to_wire(s);
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a session request");
}

}  // namespace flocke::server
