// Rate-deviation decoding of the output population.
#include "core/motor_decoder.h"

#include <algorithm>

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

}  // namespace flocke
