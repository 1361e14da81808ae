// Replaying a robot session bit for bit (`flocke session replay`): the session's brain,
// rebuilt from its start (session_brain.h), steps again on every recorded frame's sensors,
// with the recorded episode resets, and each command it makes is compared with the recorded
// one; at the end its state is compared with the version the robot pushed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "client/lib/session_brain.h"
#include "core/brain.h"
#include "proto/api.pb.h"
#include "proto/brain_state.pb.h"
#include "proto/frame.pb.h"

namespace flocke::client {

// Where a session's brain started, from its record.
struct SessionStart {
  SessionBrainSpec spec;
  std::string start_version;  // "" for a fresh brain (spec.fresh_seed)
};
// From the session's start_version and summary ("start", "fresh_seed", "body", "preset"),
// the brain's body and preset filling in what the summary lacks. Error(kInvalidArgument)
// when the start cannot be known: no start version and no "start": "fresh" with its seed
// (a session still live, or one that ended without its robot's summary).
SessionStart session_start(const proto::Session& session, const proto::Brain& brain);

struct ReplayDifference {
  std::uint64_t step = 0;  // the frame's sequence
  int joint = 0;           // the first joint whose command differs
  float recorded = 0.0f;
  float replayed = 0.0f;
};

struct ReplayReport {
  std::uint64_t steps = 0;  // frames replayed
  // The first step whose command differs (bitwise: NaN equals NaN by its bits, -0 is not 0).
  std::optional<ReplayDifference> first_difference;
  // Against the pushed end version, when there is one.
  std::optional<bool> end_state_matches;
  std::string end_state_difference;  // brain_state_difference(replayed, pushed); "" if equal
};

// The robot loop over recorded frames, one at a time, so a long session need not be held in
// memory: begin_session() on construction, then per frame step() (and reset_episode() where
// the frame says the robot reset), end_session() in finish().
class SessionReplayer {
 public:
  // `brain` is the session's start (make_session_brain); it must outlive the replayer.
  explicit SessionReplayer(Brain& brain);

  // One step. Frames must come in order from sequence 0: a gap or disorder is
  // Error(kInvalidArgument) naming the sequence, and so is a frame without the replay fields
  // (recorded before they existed), from sensors_from_frame.
  void step(const proto::Frame& frame);
  // Ends the session and, given the pushed end state, compares the brain's state with it.
  // Call once.
  ReplayReport finish(const proto::BrainState* end_state = nullptr);

  const ReplayReport& report() const { return report_; }

 private:
  Brain& brain_;
  MotorCommand command_;
  ReplayReport report_;
  bool finished_ = false;
};

// SessionReplayer over `frames`, in order from 0; with `end_state`, compares the end too.
ReplayReport replay_frames(Brain& brain, const std::vector<proto::Frame>& frames,
                           const proto::BrainState* end_state = nullptr);

// Compares two brain states: every typed field (preset, fingerprint, seed, counters, ...)
// and every tensor by name, shape and bytes. "" if equal, else what differs first, naming
// the field or tensor with both values ("tensor 'snn.v': float 17 is 0.25 vs 0.5").
std::string brain_state_difference(const proto::BrainState& a, const proto::BrainState& b);

}  // namespace flocke::client
