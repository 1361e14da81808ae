// Decoding of the 12 output neurons into the SNN actor command, one value per actuator.
#pragma once

#include <Eigen/Core>

#include "core/body_conventions.h"

namespace flocke {

struct MotorDecoderConfig {
  float rate_smoothing = 0.2f;        // rate EMA weight of the new step
  float baseline_smoothing = 0.001f;  // slow per-neuron mean (about 1,000 steps)
  float gain = 2.0f;                  // actor = clip(gain * (rate - baseline), +-1)

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

// The actor is each output neuron's spike rate (spikes per substep, smoothed) minus its
// own slow mean, so a silent or steadily firing network commands nothing and learning
// shapes the deviations. (The reference bridge's clip(2 (count/3 - 0.5)) commands -1
// from a silent neuron, which the decision-1 blend would send straight to the motors.)
struct MotorDecoderState {
  JointArray rate{};
  JointArray baseline{};
};

class MotorDecoder {
 public:
  explicit MotorDecoder(const MotorDecoderConfig& config = {}) : config_(config) {}

  // `output_spikes` are the step's spike counts of the OUT population (12 neurons).
  void decode(const float* output_spikes, int substeps, JointArray& actor);

  const MotorDecoderState& state() const { return state_; }
  MotorDecoderState& mutable_state() { return state_; }

 private:
  MotorDecoderConfig config_;
  MotorDecoderState state_;
};

}  // namespace flocke
