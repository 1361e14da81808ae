// The brain's reward (reference §7): forward progress, uprightness and a stability bonus,
// a recovery term while fallen, and the obstacle penalty of the wall task (§6).
#pragma once

#include "core/body_conventions.h"

namespace flocke {

struct RewardConfig {
  float progress_gain = 15.0f;       // per metre of heading-aligned displacement
  float backward_extra_gain = 5.0f;  // extra weight on backward steps
  float upright_gain = 2.0f;
  float stable_bonus_above = 0.9f;  // +30 (up - 0.9) above
  float stable_bonus_gain = 30.0f;
  float unstable_penalty_below = 0.7f;  // -5 (0.7 - up) below
  float unstable_penalty_gain = 5.0f;
  float recovery_gain = 30.0f;   // fallen: 30 max(0, d upright)
  bool obstacle_penalty = true;  // the wall task's range shaping

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct RewardState {
  float previous_upright = 1.0f;
};

class RewardFunction {
 public:
  explicit RewardFunction(const RewardConfig& config = {}) : config_(config) {}

  float compute(const Sensors& sensors);

  const RewardState& state() const { return state_; }
  RewardState& mutable_state() { return state_; }

 private:
  RewardConfig config_;
  RewardState state_;
};

// The obstacle reward of the wall task: < 0.15 m -15, < 0.30 m -3 (0.30 - d) / 0.15,
// < 0.80 m -0.5 (0.80 - d) / 0.5, else +0.2; 0 with nothing in range.
float obstacle_reward(float range_m);

}  // namespace flocke
