// Reward-modulated STDP (reference §2 with decision 2): once per control step the plastic
// synapses move by their eligibility times a modulation of reward and prediction error.
#pragma once

#include "core/spiking_network.h"

namespace flocke {

struct RStdpConfig {
  float base_rate = 0.01f;        // lr = base_rate * (1 + ACh)
  float error_threshold = 0.05f;  // |PE| above this blends the error into M
  float reward_share = 0.1f;      // M = reward_share * R + error_share * (-PE)
  float error_share = 0.9f;
  float max_weight_step = 0.05f;  // |dw| per step
  float eligibility_clip = 1.0f;  // |e| used per step
  float eligibility_keep = 0.3f;  // e *= keep after each update
  float min_reward = 1e-6f;       // below both minima the update is skipped
  float min_error = 0.01f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

// M = 0.1 R + 0.9 (-PE) if |PE| > 0.05, else R.
float rstdp_modulation(float reward, float prediction_error, const RStdpConfig& config);

struct RStdpResult {
  int synapses_changed = 0;
  float mean_abs_change = 0.0f;
};

// Applies one update to the network's plastic synapses and decays their eligibility.
// Weights stay on their source's side of zero: [0, 1] excitatory, [-1, 0] inhibitory.
// Protected synapses are never touched. Allocates nothing.
RStdpResult apply_rstdp(SpikingNetwork& network, float reward, float prediction_error,
                        float acetylcholine, const RStdpConfig& config);

}  // namespace flocke
