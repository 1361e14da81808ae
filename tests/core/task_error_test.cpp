// The ball task prediction error.
#include "core/task_error.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace flocke
