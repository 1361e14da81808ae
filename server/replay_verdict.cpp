// The replay, page by page from the store.
#include "server/replay_verdict.h"

#include <fmt/format.h>

#include <optional>

#include "client/lib/session_replay.h"
#include "server/wire_convert.h"

namespace flocke::server {

namespace {
constexpr std::size_t kPageFrames = 20000;
}

proto::ReplayVerdict replay_stored_session(storage::BrainRegistry& reg,
                                           const storage::SessionInfo& session) {
  if (session.status == storage::SessionStatus::kLive ||
      session.status == storage::SessionStatus::kInterrupted) {
    throw Error(ErrorKind::kInvalidArgument, "session " + std::to_string(session.id) +
                                                 " is still live: replay it once it has ended");
  }
  const storage::BrainInfo info = reg.brain(session.brain);
  proto::Brain brain;
  brain.set_name(info.name);
  brain.set_body(info.body);
  brain.set_preset(info.topology_preset);
  const client::SessionStart start = client::session_start(to_wire(session), brain);
  std::optional<proto::BrainState> start_state;
  if (!start.start_version.empty()) start_state = reg.checkout(start.start_version);
  Brain replayed = client::make_session_brain(start.spec, start_state ? &*start_state : nullptr);
  start_state.reset();

  client::SessionReplayer replayer(replayed);
  const storage::SessionLog::BulkRead mapped(reg.sessions());
  storage::FrameRange range;
  proto::FrameBatch page;
  try {
    for (;;) {
      page.Clear();
      reg.sessions().frames_into(session.id, range, kPageFrames, page);
      if (page.frames_size() == 0) break;
      for (const proto::Frame& frame : page.frames()) replayer.step(frame);
      range.first_sequence = page.frames(page.frames_size() - 1).sequence() + 1;
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kInvalidArgument) throw;
    throw Error(ErrorKind::kInvalidArgument,
                "session " + std::to_string(session.id) + " cannot be replayed: " + e.what());
  }
  std::optional<proto::BrainState> end_state;
  if (!session.end_version.empty()) end_state = reg.checkout(session.end_version);
  const client::ReplayReport report = replayer.finish(end_state ? &*end_state : nullptr);

  proto::ReplayVerdict out;
  out.set_session_id(session.id);
  out.set_frames(report.steps);
  const auto& diff = report.first_difference;
  out.set_bit_exact(!diff && report.end_state_matches.value_or(true));
  if (diff) {
    out.set_has_difference(true);
    out.set_first_difference_sequence(diff->step);
    out.set_joint(diff->joint);
    out.set_recorded(diff->recorded);
    out.set_replayed(diff->replayed);
  }
  out.set_end_state(!report.end_state_matches   ? "none"
                    : *report.end_state_matches ? "matches"
                                                : "differs");
  const std::string steps =
      diff ? fmt::format("step {} differs (joint {}: recorded {}, replayed {})", diff->step,
                         diff->joint, diff->recorded, diff->replayed)
           : fmt::format("all {} steps match", report.steps);
  const std::string end = !report.end_state_matches ? "no end version to compare"
                          : *report.end_state_matches
                              ? "the end state equals version " + session.end_version.substr(0, 12)
                              : "the end state differs from version " +
                                    session.end_version.substr(0, 12) + ": " +
                                    report.end_state_difference;
  out.set_message(steps + "; " + end);
  return out;
}

}  // namespace flocke::server
