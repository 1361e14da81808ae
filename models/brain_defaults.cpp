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
  config.spinal_cpg.amplitude_start = body.sine_cpg_amplitude_start;
  config.spinal_cpg.amplitude_mature = body.sine_cpg_amplitude_mature;
  config.spinal_cpg.frequency_hz = body.sine_cpg_frequency_hz;
  config.decoder.reward_rate = body.gait_reward_rate;
  config.mogli_cpg.gain_start = body.mogli_gain_start;
  config.mogli_cpg.gain_mature = body.mogli_gain_mature;
  return config;
}

}  // namespace flocke
