// Reward computation.
#include "core/reward.h"

#include <algorithm>

#include "core/config_check.h"

namespace flocke {

float obstacle_reward(float range_m) {
  if (range_m < 0.0f || range_m >= kRangeMaxM) return 0.0f;
  if (range_m < 0.15f) return -15.0f;
  if (range_m < 0.30f) return -3.0f * (0.30f - range_m) / 0.15f;
  if (range_m < 0.80f) return -0.5f * (0.80f - range_m) / 0.5f;
  return 0.2f;
}

float RewardFunction::compute(const Sensors& sensors) {
  const float up = std::clamp(sensors.upright, 0.0f, 1.0f);
  const float change = up - state_.previous_upright;
  state_.previous_upright = up;
  float reward;
  if (sensors.fallen) {
    reward = config_.recovery_gain * std::max(0.0f, change) + (up + 1.0f) * 0.5f - 0.05f;
  } else {
    const float progress = sensors.forward_progress_m;
    reward = config_.progress_gain * progress + config_.upright_gain * up;
    if (progress < -0.001f) reward += config_.backward_extra_gain * progress;
    if (up > config_.stable_bonus_above) {
      reward += config_.stable_bonus_gain * (up - config_.stable_bonus_above);
    } else if (up < config_.unstable_penalty_below) {
      reward -= config_.unstable_penalty_gain * (config_.unstable_penalty_below - up);
    }
  }
  if (config_.obstacle_penalty) reward += obstacle_reward(sensors.range_m);
  return reward;
}

void RewardConfig::validate() const {
  ConfigCheck("reward")
      .finite_non_negative("progress_gain", progress_gain)
      .finite_non_negative("backward_extra_gain", backward_extra_gain)
      .finite_non_negative("upright_gain", upright_gain)
      .in_range("stable_bonus_above", stable_bonus_above, 0, 1)
      .finite_non_negative("stable_bonus_gain", stable_bonus_gain)
      .in_range("unstable_penalty_below", unstable_penalty_below, 0, 1)
      .not_above("unstable_penalty_below", unstable_penalty_below, "stable_bonus_above",
                 stable_bonus_above)
      .finite_non_negative("unstable_penalty_gain", unstable_penalty_gain)
      .finite_non_negative("recovery_gain", recovery_gain);
}

}  // namespace flocke
