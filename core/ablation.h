// Ablations: switch one mechanism of the brain off for a run, to measure what it does
// (the control arm of an experiment: the wall without the avoidance microzone's learning,
// the light course with no phototaxis steering). An ablation changes the BrainConfig only,
// never the brain's state; but a brain saved after an ablated run learnt under it, and the
// file does not record that (flocke-train warns).
#pragma once

#include <span>
#include <string_view>

#include "core/brain.h"

namespace flocke {

// The mechanisms that can be switched off, with what switching them off means.
struct AblatableMechanism {
  std::string_view name;
  std::string_view effect;
};
std::span<const AblatableMechanism> ablatable_mechanisms();

// Switches `name` off in `config`. Throws Error(kInvalidArgument) naming the known mechanisms.
void disable_mechanism(BrainConfig& config, std::string_view name);

}  // namespace flocke
