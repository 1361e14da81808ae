// The reward: progress and uprightness pay, tilt and obstacles cost.
#include "core/reward.h"

#include <gtest/gtest.h>

namespace flocke {
namespace {

TEST(Reward, UprightProgressPaysMoreThanStandingStill) {
  RewardFunction reward;
  Sensors standing;
  Sensors walking;
  walking.forward_progress_m = 0.001f;
  const float still = reward.compute(standing);
  EXPECT_GT(reward.compute(walking), still);
  Sensors tilted;
  tilted.upright = 0.5f;
  RewardFunction fresh;
  EXPECT_LT(fresh.compute(tilted), still);
}

TEST(Reward, ObstacleCloseIsPunished) {
  EXPECT_FLOAT_EQ(obstacle_reward(0.1f), -15.0f);
  EXPECT_LT(obstacle_reward(0.25f), 0.0f);
  EXPECT_GT(obstacle_reward(0.25f), -3.0f);
  EXPECT_FLOAT_EQ(obstacle_reward(1.0f), 0.2f);
  EXPECT_FLOAT_EQ(obstacle_reward(kRangeMaxM), 0.0f);
}

}  // namespace
}  // namespace flocke
