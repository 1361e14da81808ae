// The brain a body gets by default, shared by flocke-train and the server's training jobs
// so neither keeps its own copy: the body's topology preset, and the BrainConfig fields
// that follow from the body (its mass scales the posture reflexes, its standing height is
// the olive's reference).
#pragma once

#include <cstdint>
#include <string>

#include "core/brain.h"
#include "models/body_description.h"

namespace flocke {

struct BrainChoice {
  std::string preset;  // empty: the body's own (BodyDescription::brain_preset)
  std::uint64_t seed = 1;
  CpgKind cpg = CpgKind::kSine;
};

// Throws Error(kInvalidArgument) for an unknown preset.
BrainConfig default_brain_config(const BodyDescription& body, const BrainChoice& choice = {});

}  // namespace flocke
