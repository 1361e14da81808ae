// Joint indexing and the upright measure that every body and the brain share.
#include "core/body_conventions.h"

#include <gtest/gtest.h>

namespace flocke {
namespace {

TEST(BodyConventions, JointIndexIsLegMajor) {
  EXPECT_EQ(joint_index(kFrontLeft, kYaw), 0);
  EXPECT_EQ(joint_index(kFrontRight, kPitch), 4);
  EXPECT_EQ(joint_index(kRearRight, kKnee), 11);
  EXPECT_TRUE(is_left_leg(kRearLeft));
  EXPECT_FALSE(is_left_leg(kFrontRight));
}

TEST(BodyConventions, UprightIsOneLevelAndZeroAtFortyFiveDegrees) {
  EXPECT_FLOAT_EQ(upright_from_tilt(0.0f, 0.0f), 1.0f);
  EXPECT_NEAR(upright_from_tilt(0.3927f, 0.0f), 0.5f, 1e-4f);
  EXPECT_FLOAT_EQ(upright_from_tilt(0.0f, 1.0f), 0.0f);
}

}  // namespace
}  // namespace flocke
