// Rate-deviation decoding of the output population.
#include "core/motor_decoder.h"

#include <algorithm>

#include "core/config_check.h"

namespace flocke {

void MotorDecoder::decode(const float* output_spikes, int substeps, JointArray& actor) {
  const float per_substep = 1.0f / static_cast<float>(std::max(1, substeps));
  for (int j = 0; j < kMotorCount; ++j) {
    float& rate = state_.rate[j];
    float& baseline = state_.baseline[j];
    rate += config_.rate_smoothing * (output_spikes[j] * per_substep - rate);
    baseline += config_.baseline_smoothing * (rate - baseline);
    actor[j] = std::clamp(config_.gain * (rate - baseline), -1.0f, 1.0f);
  }
}

void MotorDecoderConfig::validate() const {
  ConfigCheck("decoder")
      .in_range("rate_smoothing", rate_smoothing, 0, 1)
      .in_range("baseline_smoothing", baseline_smoothing, 0, 1)
      .finite_non_negative("gain", gain);
}

}  // namespace flocke
