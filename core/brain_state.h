// Saving a Brain to a BrainState message and restoring it (decisions 8 and 10): all of
// its learnt and running state, so a restored brain continues bit-identically.
#pragma once

#include <stdexcept>
#include <string>

#include "core/brain.h"
#include "proto/brain_state.pb.h"

namespace flocke {

// A BrainState that cannot become a brain: another topology, missing or malformed
// tensors. The message names what is wrong.
class BrainStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kBrainStateFormatVersion = 1;

proto::BrainState save_brain_state(const Brain& brain);

// Rebuilds the brain from `state` with the given configuration. The configuration's
// preset must be the state's (else BrainStateError); its cpg kind is taken from the
// state. Throws BrainStateError on any mismatch.
Brain restore_brain(const proto::BrainState& state, BrainConfig config);

// Serialised size of a brain's state in bytes.
std::size_t brain_state_bytes(const Brain& brain);

}  // namespace flocke
