// R-STDP weight update over the plastic synapse list.
#include "core/reward_modulated_stdp.h"

#include <algorithm>
#include <cmath>

namespace flocke {

float rstdp_modulation(float reward, float prediction_error, const RStdpConfig& config) {
  if (std::abs(prediction_error) > config.error_threshold) {
    return config.reward_share * reward + config.error_share * (-prediction_error);
  }
  return reward;
}

RStdpResult apply_rstdp(SpikingNetwork& network, float reward, float prediction_error,
                        float acetylcholine, const RStdpConfig& config) {
  RStdpResult result;
  auto& eligibility = network.mutable_state().eligibility;
  const bool skip = std::abs(reward) <= config.min_reward &&
                    std::abs(prediction_error) <= config.min_error;
  if (!skip) {
    const float modulation = rstdp_modulation(reward, prediction_error, config);
    const float rate = config.base_rate * (1.0f + acetylcholine);
    const auto& synapse = network.plastic_synapses();
    const auto& pre = network.plastic_pre();
    const auto& sign = network.topology().sign;
    auto& weight = network.weights();
    double total_change = 0.0;
    for (std::size_t k = 0; k < synapse.size(); ++k) {
      const float e = std::clamp(eligibility[static_cast<Eigen::Index>(k)], -config.eligibility_clip,
                                 config.eligibility_clip);
      const float dw = std::clamp(rate * modulation * e, -config.max_weight_step, config.max_weight_step);
      if (dw == 0.0f) continue;
      float& w = weight[synapse[k]];
      const float before = w;
      w = sign[pre[k]] > 0.0f ? std::clamp(w + dw, 0.0f, 1.0f) : std::clamp(w + dw, -1.0f, 0.0f);
      if (w != before) {
        ++result.synapses_changed;
        total_change += std::abs(w - before);
      }
    }
    if (result.synapses_changed > 0) {
      result.mean_abs_change = static_cast<float>(total_change / result.synapses_changed);
    }
  }
  eligibility *= config.eligibility_keep;
  return result;
}

}  // namespace flocke
