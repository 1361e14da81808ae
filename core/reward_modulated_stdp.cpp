// R-STDP weight update over the plastic synapse list.
#include "core/reward_modulated_stdp.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {

float rstdp_modulation(float reward, float prediction_error, const RStdpConfig& config) {
  if (std::abs(prediction_error) > config.error_threshold) {
    return config.reward_share * reward + config.error_share * (-prediction_error);
  }
  return reward;
}

namespace {

// One synapse: the eligibility-weighted step, clamped, applied within the weight bounds.
inline float updated_weight(float weight, float eligibility, float gain, float lo, float hi,
                            const RStdpConfig& config) {
  const float e = std::clamp(eligibility, -config.eligibility_clip, config.eligibility_clip);
  const float dw = std::clamp(gain * e, -config.max_weight_step, config.max_weight_step);
  return std::clamp(weight + dw, lo, hi);
}

}  // namespace

RStdpResult apply_rstdp(SpikingNetwork& network, float reward, float prediction_error,
                        float acetylcholine, const RStdpConfig& config) {
  RStdpResult result;
  auto& eligibility = network.mutable_state().eligibility;
  const bool skip =
      std::abs(reward) <= config.min_reward && std::abs(prediction_error) <= config.min_error;
  if (!skip) {
    const float gain = config.base_rate * (1.0f + acetylcholine) *
                       rstdp_modulation(reward, prediction_error, config);
    const float* __restrict e = eligibility.data();
    const float* __restrict lo = network.plastic_weight_min().data();
    const float* __restrict hi = network.plastic_weight_max().data();
    const std::size_t count = network.plastic_synapses().size();
    int changed = 0;
    float total_change = 0.0f;
    if (network.plastic_first_synapse() >= 0) {
      // The usual case: a contiguous run, which the compiler vectorises.
      float* __restrict w = network.weights().data() + network.plastic_first_synapse();
      for (std::size_t k = 0; k < count; ++k) {
        const float before = w[k];
        const float after = updated_weight(before, e[k], gain, lo[k], hi[k], config);
        w[k] = after;
        changed += after != before ? 1 : 0;
        total_change += std::abs(after - before);
      }
    } else {
      const auto& synapse = network.plastic_synapses();
      auto& w = network.weights();
      for (std::size_t k = 0; k < count; ++k) {
        const float before = w[synapse[k]];
        const float after = updated_weight(before, e[k], gain, lo[k], hi[k], config);
        w[synapse[k]] = after;
        changed += after != before ? 1 : 0;
        total_change += std::abs(after - before);
      }
    }
    result.synapses_changed = changed;
    if (changed > 0) result.mean_abs_change = total_change / static_cast<float>(changed);
  }
  eligibility *= config.eligibility_keep;
  return result;
}

void RStdpConfig::validate() const {
  ConfigCheck("rstdp")
      .in_range("base_rate", base_rate, 0, 1)
      .non_negative("error_threshold", error_threshold)
      .in_range("reward_share", reward_share, 0, 1)
      .in_range("error_share", error_share, 0, 1)
      .in_range("max_weight_step", max_weight_step, 0, 1)
      .non_negative("eligibility_clip", eligibility_clip)
      .in_range("eligibility_keep", eligibility_keep, 0, 1)
      .non_negative("min_reward", min_reward)
      .non_negative("min_error", min_error);
}

}  // namespace flocke
