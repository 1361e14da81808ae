// Per-body brain defaults.
#include "models/brain_defaults.h"

#include "core/topology.h"

namespace flocke {

BrainConfig default_brain_config(const BodyDescription& body, const BrainChoice& choice) {
  BrainConfig config;
  config.preset = choice.preset.empty() ? body.brain_preset : choice.preset;
  preset_by_name(config.preset);  // a clear error for an unknown name
  config.seed = choice.seed;
  config.cpg = choice.cpg;
  config.body_mass_kg = body.mass_kg;
  config.standing_height_m = body.stand_height_m;
  return config;
}

}  // namespace flocke
