// Saving a Brain to a BrainState message and restoring it (decisions 8 and 10): all of
// its learnt and running state, so a restored brain continues bit-identically.
#pragma once

#include <string>

#include "core/brain.h"
#include "proto/brain_state.pb.h"
#include "proto/error.h"

namespace flocke {

inline constexpr std::uint32_t kBrainStateFormatVersion = 1;

proto::BrainState save_brain_state(const Brain& brain);

// Rebuilds the brain from `state` with the given configuration. The configuration's
// preset must be the state's (else Error); its cpg kind is taken from the
// state. Throws Error on any mismatch.
Brain restore_brain(const proto::BrainState& state, BrainConfig config);

// Throws the Error that restore_brain would throw for `state` on its own preset
// with the default configuration (a non-finite value, a wrong shape, a missing tensor,
// another format), naming the tensor. Writers call it so nothing unloadable is stored.
void check_brain_state(const proto::BrainState& state);

// Serialised size of a brain's state in bytes.
std::size_t brain_state_bytes(const Brain& brain);

}  // namespace flocke
