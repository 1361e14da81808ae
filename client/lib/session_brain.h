// The brain a robot session runs, built the same way by flocke-robot and by `flocke session
// replay`, so a replay starts from exactly the robot's brain: the body's defaults
// (models/brain_defaults.h) with either the start version's state or a fresh seed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/brain.h"
#include "proto/brain_state.pb.h"

namespace flocke::client {

// What a session's summary records so its start can be rebuilt: the body, and for a fresh
// brain ("start": "fresh") its preset and seed.
struct SessionBrainSpec {
  std::string body = "freenove";  // a known body name (freenove, go2)
  std::string preset;             // "" = the body's own; taken from the state when loaded
  std::uint64_t fresh_seed = 1;   // a fresh brain's seed
  CpgKind cpg = CpgKind::kSine;   // a fresh brain's CPG; taken from the state when loaded
};

// The configuration a session's brain gets: the body's defaults and the spec's preset and
// seed. Throws Error(kInvalidArgument) for an unknown body or preset.
BrainConfig session_brain_config(const SessionBrainSpec& spec);

// A fresh brain from the spec, or the start version's state restored into the body's
// configuration (Error if the state does not fit it).
Brain make_session_brain(const SessionBrainSpec& spec, const proto::BrainState* start_state);

}  // namespace flocke::client
