// FreenoveIk: the kit's stand angles, IK/FK consistency, servo mapping, channel map and
// the anatomical joint-offset conversion.
#include "core/freenove_ik.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace flocke {
namespace {

FreenoveIk exact_ik() {
  FreenoveIkConfig config;
  config.round_like_kit = false;
  return FreenoveIk(config);
}

TEST(FreenoveIk, StandFootPointGivesTheKitStandAngles) {
  const FreenoveIk ik;
  const FreenoveLegAngles left = ik.solve({10.0f, 99.0f, 10.0f});
  const FreenoveLegAngles right = ik.solve({10.0f, 99.0f, -10.0f});
  EXPECT_EQ(left.a_deg, 84.0f);
  EXPECT_EQ(right.a_deg, 96.0f);
  for (const FreenoveLegAngles& angles : {left, right}) {
    EXPECT_EQ(angles.b_deg, -38.0f);
    EXPECT_EQ(angles.c_deg, 91.0f);
  }
  EXPECT_EQ(ik.stand_angles(kFrontLeft).a_deg, 84.0f);
  EXPECT_EQ(ik.stand_angles(kRearRight).a_deg, 96.0f);
}

TEST(FreenoveIk, KitRoundingGivesWholeDegrees) {
  const FreenoveIk ik;
  const FreenoveLegAngles angles = ik.solve({17.3f, 91.7f, 12.9f});
  for (float deg : {angles.a_deg, angles.b_deg, angles.c_deg}) {
    EXPECT_EQ(deg, std::round(deg));
  }
  // The exact solution is not whole, so the rounding did something.
  const FreenoveLegAngles exact = exact_ik().solve({17.3f, 91.7f, 12.9f});
  EXPECT_NE(exact.b_deg, std::round(exact.b_deg));
}

TEST(FreenoveIk, ForwardKinematicsInvertsTheExactSolution) {
  const FreenoveIk ik = exact_ik();
  for (float x : {-20.0f, 0.0f, 10.0f, 25.0f}) {
    for (float y : {80.0f, 93.0f, 99.0f, 105.0f}) {
      for (float z : {-15.0f, -10.0f, 10.0f, 20.0f}) {
        const FootPointMm back = ik.foot_point(ik.solve({x, y, z}));
        EXPECT_NEAR(back.x_mm, x, 1e-3f);
        EXPECT_NEAR(back.y_mm, y, 1e-3f);
        EXPECT_NEAR(back.z_mm, z, 1e-3f);
      }
    }
  }
}

TEST(FreenoveIk, KitSolutionLandsWithinTwoMillimetres) {
  const FreenoveIk ik;
  for (float x : {-15.0f, 10.0f, 22.0f}) {
    for (float y : {93.0f, 99.0f}) {
      const FootPointMm back = ik.foot_point(ik.solve({x, y, 10.0f}));
      EXPECT_NEAR(back.x_mm, x, 2.0f);
      EXPECT_NEAR(back.y_mm, y, 2.0f);
      EXPECT_NEAR(back.z_mm, 10.0f, 2.0f);
    }
  }
}

TEST(FreenoveIk, UnreachablePointsAreClampedNotNan) {
  const FreenoveIk ik;
  const FreenoveLegAngles angles = ik.solve({0.0f, 300.0f, 0.0f});
  EXPECT_TRUE(std::isfinite(angles.a_deg));
  EXPECT_TRUE(std::isfinite(angles.b_deg));
  EXPECT_EQ(angles.c_deg, 0.0f);  // straight leg toward the point
}

TEST(FreenoveIk, ServoMappingMirrorsTheRightLegs) {
  const FreenoveIk ik;
  const auto left = FreenoveIk::servo_angles_deg(kFrontLeft, ik.stand_angles(kFrontLeft));
  const auto right = FreenoveIk::servo_angles_deg(kFrontRight, ik.stand_angles(kFrontRight));
  EXPECT_EQ(left[0], 84.0f);
  EXPECT_EQ(left[1], 90.0f + 38.0f);  // 90 - b
  EXPECT_EQ(left[2], 91.0f);          // c
  EXPECT_EQ(right[0], 96.0f);
  EXPECT_EQ(right[1], 90.0f - 38.0f);  // 90 + b
  EXPECT_EQ(right[2], 180.0f - 91.0f);
  const auto clamped = FreenoveIk::servo_angles_deg(kRearRight, {200.0f, 120.0f, -30.0f});
  EXPECT_EQ(clamped[0], 180.0f);
  EXPECT_EQ(clamped[1], 180.0f);
  EXPECT_EQ(clamped[2], 180.0f);
}

TEST(FreenoveIk, ServoFrameUsesTheHardwareChannelMap) {
  FreenoveServoFrame frame{};
  frame.fill(-1.0f);
  // Distinct angles per leg so a swapped channel shows.
  const FreenoveLegAngles fl{10.0f, 20.0f, 30.0f}, fr{40.0f, 10.0f, 60.0f}, rl{70.0f, 30.0f, 90.0f},
      rr{100.0f, 40.0f, 120.0f};
  FreenoveIk::write_servo_frame(kFrontLeft, fl, frame);
  FreenoveIk::write_servo_frame(kFrontRight, fr, frame);
  FreenoveIk::write_servo_frame(kRearLeft, rl, frame);
  FreenoveIk::write_servo_frame(kRearRight, rr, frame);
  // FL 4/3/2, RL 7/6/5 as (a, 90 - b, c); RR 8/9/10, FR 11/12/13 as (a, 90 + b, 180 - c).
  EXPECT_EQ(frame[4], 10.0f);
  EXPECT_EQ(frame[3], 70.0f);
  EXPECT_EQ(frame[2], 30.0f);
  EXPECT_EQ(frame[7], 70.0f);
  EXPECT_EQ(frame[6], 60.0f);
  EXPECT_EQ(frame[5], 90.0f);
  EXPECT_EQ(frame[8], 100.0f);
  EXPECT_EQ(frame[9], 130.0f);
  EXPECT_EQ(frame[10], 60.0f);
  EXPECT_EQ(frame[11], 40.0f);
  EXPECT_EQ(frame[12], 100.0f);
  EXPECT_EQ(frame[13], 120.0f);
  for (int unused : {0, 1, 14, 15}) EXPECT_EQ(frame[unused], -1.0f);
}

TEST(FreenoveIk, ChannelMapUsesTwelveDistinctChannelsTwoToThirteen) {
  std::set<int> channels;
  for (const auto& leg : kFreenoveServoChannel) channels.insert(leg.begin(), leg.end());
  EXPECT_EQ(channels.size(), 12u);
  EXPECT_EQ(*channels.begin(), 2);
  EXPECT_EQ(*channels.rbegin(), 13);
}

TEST(FreenoveIk, StandPoseIsZeroOffset) {
  const FreenoveIk ik;
  for (int leg = 0; leg < kLegCount; ++leg) {
    const auto offsets = ik.joint_offsets_rad(leg, ik.solve(ik.stand_point(leg)));
    for (float offset : offsets) EXPECT_EQ(offset, 0.0f) << "leg " << leg;
  }
}

TEST(FreenoveIk, OffsetsFollowTheAnatomicalSigns) {
  const FreenoveIk ik = exact_ik();
  for (int leg = 0; leg < kLegCount; ++leg) {
    const FootPointMm stand = ik.stand_point(leg);
    FootPointMm forward = stand, lifted = stand, outward = stand;
    forward.x_mm += 8.0f;
    lifted.y_mm -= 8.0f;
    outward.z_mm += side_sign(leg) * 8.0f;  // away from the midline
    EXPECT_GT(ik.joint_offsets_rad(leg, ik.solve(forward))[kPitch], 0.05f) << "leg " << leg;
    EXPECT_GT(ik.joint_offsets_rad(leg, ik.solve(lifted))[kKnee], 0.05f) << "leg " << leg;
    EXPECT_GT(ik.joint_offsets_rad(leg, ik.solve(outward))[kYaw], 0.03f) << "leg " << leg;
  }
}

TEST(FreenoveIk, MirroredFeetGiveEqualAnatomicalOffsets) {
  const FreenoveIk ik = exact_ik();
  const auto left = ik.joint_offsets_rad(kFrontLeft, ik.solve({18.0f, 94.0f, 14.0f}));
  const auto right = ik.joint_offsets_rad(kFrontRight, ik.solve({18.0f, 94.0f, -14.0f}));
  for (int kind = 0; kind < kJointsPerLeg; ++kind) EXPECT_NEAR(left[kind], right[kind], 1e-5f);
}

TEST(FreenoveIk, OffsetsAndAnglesRoundTrip) {
  const FreenoveIk ik;
  const std::array<float, kJointsPerLeg> offsets{0.1f, -0.3f, 0.25f};
  for (int leg = 0; leg < kLegCount; ++leg) {
    const auto back = ik.joint_offsets_rad(leg, ik.angles_from_offsets(leg, offsets));
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      EXPECT_NEAR(back[kind], offsets[kind], 1e-5f) << "leg " << leg << " kind " << kind;
    }
  }
}

}  // namespace
}  // namespace flocke
