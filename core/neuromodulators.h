// Neuromodulator levels (reference §7): dopamine, serotonin, norepinephrine and
// acetylcholine from a valence and an arousal EMA, updated once per control step.
#pragma once

namespace flocke {

struct NeuromodulatorConfig {
  float valence_smoothing = 0.05f;  // EMA 0.95
  float arousal_smoothing = 0.08f;  // EMA 0.92
  float reward_scale = 5.0f;        // valence input = tanh(R / reward_scale)

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct NeuromodulatorState {
  float dopamine = 0.3f;
  float serotonin = 0.5f;
  float norepinephrine = 0.2f;
  float acetylcholine = 0.3f;
  float valence = 0.0f;
  float arousal = 0.0f;
};

class Neuromodulators {
 public:
  explicit Neuromodulators(const NeuromodulatorConfig& config = {}) : config_(config) {}

  // `arousal_input` in [0, 1]: surprise and instability of this step.
  void update(float reward, float arousal_input);

  const NeuromodulatorState& state() const { return state_; }
  NeuromodulatorState& mutable_state() { return state_; }

 private:
  NeuromodulatorConfig config_;
  NeuromodulatorState state_;
};

}  // namespace flocke
