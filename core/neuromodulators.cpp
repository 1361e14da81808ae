// Neuromodulator update.
#include "core/neuromodulators.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {

void Neuromodulators::update(float reward, float arousal_input) {
  auto& s = state_;
  s.valence += config_.valence_smoothing * (std::tanh(reward / config_.reward_scale) - s.valence);
  s.arousal += config_.arousal_smoothing * (std::clamp(arousal_input, 0.0f, 1.0f) - s.arousal);
  const float v = s.valence, a = s.arousal;
  s.dopamine = std::clamp(0.3f + 0.4f * v, 0.05f, 0.9f);
  s.serotonin = std::clamp(0.5f + 0.2f * v - 0.1f * a, 0.1f, 0.8f);
  s.norepinephrine = std::clamp(0.2f + 0.5f * a, 0.1f, 0.9f);
  s.acetylcholine = std::clamp(0.3f + 0.3f * a - 0.2f * v, 0.1f, 0.9f);
}

void NeuromodulatorConfig::validate() const {
  ConfigCheck("neuromodulators")
      .in_range("valence_smoothing", valence_smoothing, 0, 1)
      .in_range("arousal_smoothing", arousal_smoothing, 0, 1)
      .positive("reward_scale", reward_scale);
}

}  // namespace flocke
