// The ball task prediction error and the neuromodulator response to reward.
#include "core/task_error.h"

#include <gtest/gtest.h>

#include "core/neuromodulators.h"
#include "core/reward.h"

namespace flocke {
namespace {

TEST(BallTaskError, FarBallIsPositiveErrorNearBallIsNone) {
  BallTaskError tpe;
  EXPECT_NEAR(tpe.compute(true, 6.0f, 0.0f), 1.0f, 1e-6f);
  tpe.reset();
  EXPECT_FLOAT_EQ(tpe.compute(true, 0.3f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(tpe.compute(false, 9.0f, 0.0f), 0.0f);
}

TEST(BallTaskError, MovingAwayDoublesTheErrorAndHeadingAddsToIt) {
  BallTaskError tpe;
  tpe.compute(true, 4.5f, 0.0f);
  EXPECT_NEAR(tpe.compute(true, 4.8f, 0.0f), 2.0f * 1.8f / 3.0f, 1e-5f);
  BallTaskError other;
  EXPECT_NEAR(other.compute(true, 4.5f, 0.5f), 0.5f + 0.15f, 1e-5f);
  BallTaskError near;
  near.compute(true, 0.30f, 0.0f);
  EXPECT_NEAR(near.compute(true, 0.35f, 0.0f), 0.5f, 1e-5f);  // 10 x the increase
}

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

TEST(Neuromodulators, RewardRaisesDopamineAndSurpriseRaisesNorepinephrine) {
  Neuromodulators good, bad;
  for (int i = 0; i < 200; ++i) {
    good.update(5.0f, 0.0f);
    bad.update(-5.0f, 1.0f);
  }
  EXPECT_GT(good.state().dopamine, 0.5f);
  EXPECT_LT(bad.state().dopamine, 0.15f);
  EXPECT_GT(bad.state().norepinephrine, 0.6f);
  EXPECT_LT(good.state().norepinephrine, 0.25f);
}

}  // namespace
}  // namespace flocke
