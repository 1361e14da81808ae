// SpinalCpg: phase, leg offsets, steering sign, maturation, gait shape and persistence.
#include "core/spinal_cpg.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace flocke {
namespace {

constexpr float kTwoPi = 6.28318531f;
constexpr float kDt = 0.005f;

// Peak |value| of one joint over one full cycle at the default 1 Hz.
float peak_over_cycle(SpinalCpg& cpg, const CpgDrive& drive, int joint) {
  JointArray out{};
  float peak = 0.0f;
  const int steps = static_cast<int>(std::round(1.0f / (cpg.config().frequency_hz * kDt)));
  for (int i = 0; i < steps; ++i) {
    cpg.step(drive, kDt, out);
    peak = std::max(peak, std::fabs(out[joint]));
  }
  return peak;
}

float phase_distance(float a, float b) {
  const float d = std::fabs(std::remainder(a - b, kTwoPi));
  return d;
}

TEST(SpinalCpg, PhaseAdvancesAtTheConfiguredFrequencyForAnyControlPeriod) {
  SpinalCpgConfig config;
  config.frequency_hz = 1.7f;
  for (float dt : {0.005f, 0.02f}) {
    SpinalCpg cpg(config);
    JointArray out{};
    const int steps = static_cast<int>(std::round(0.3f / dt));
    for (int i = 0; i < steps; ++i) cpg.step(CpgDrive{}, dt, out);
    const float expected = std::fmod(kTwoPi * 1.7f * steps * dt, kTwoPi);
    EXPECT_LT(phase_distance(cpg.phase_rad(), expected), 1e-3f) << "dt " << dt;
  }
}

TEST(SpinalCpg, FrequencyScaleSpeedsUpAndReverseRunsThePhaseBackwards) {
  SpinalCpg normal, doubled, reversed;
  CpgDrive fast;
  fast.frequency_scale = 2.0f;
  CpgDrive back;
  back.reverse = true;
  JointArray out{};
  for (int i = 0; i < 25; ++i) {  // 0.125 s: an eighth of a cycle at 1 Hz
    normal.step(CpgDrive{}, kDt, out);
    doubled.step(fast, kDt, out);
    reversed.step(back, kDt, out);
  }
  EXPECT_NEAR(normal.phase_rad(), kTwoPi / 8.0f, 1e-4f);
  EXPECT_NEAR(doubled.phase_rad(), kTwoPi / 4.0f, 1e-4f);
  EXPECT_NEAR(reversed.phase_rad(), kTwoPi - kTwoPi / 8.0f, 1e-4f);
}

TEST(SpinalCpg, LegsFollowTheirPhaseOffsets) {
  // A leg with offset k cycles moves like FL does k cycles later.
  const SpinalCpgConfig config;
  for (int leg : {kFrontRight, kRearLeft, kRearRight}) {
    SpinalCpg reference(config), shifted(config);
    shifted.mutable_state().phase_rad = kTwoPi * config.phase_offset_cycles[leg];
    JointArray a{}, b{};
    for (int i = 0; i < 150; ++i) {
      reference.step(CpgDrive{}, kDt, a);
      shifted.step(CpgDrive{}, kDt, b);
      for (int kind = 0; kind < kJointsPerLeg; ++kind) {
        ASSERT_NEAR(a[joint_index(leg, kind)], b[joint_index(kFrontLeft, kind)], 1e-5f)
            << "leg " << leg << " kind " << kind << " step " << i;
      }
    }
  }
}

// brainstem_gain says how steering and inhibition scale the pattern: the steered, braked
// output is the gain times the straight, unbraked one, joint by joint.
TEST(SpinalCpg, TheBrainstemGainIsTheRatioOfTheSteeredToTheStraightOutput) {
  for (const auto& [steer, inhibition] :
       {std::pair{0.3f, 1.0f}, std::pair{-0.2f, 0.5f}, std::pair{0.6f, 0.2f}}) {
    SpinalCpg straight, steered;
    CpgDrive plain, drive;
    drive.steer = steer;
    drive.inhibition = inhibition;
    JointArray a{}, b{}, gain{};
    steered.brainstem_gain(drive, gain);
    for (int i = 0; i < 150; ++i) {
      straight.step(plain, kDt, a);
      steered.step(drive, kDt, b);
      for (int j = 0; j < kMotorCount; ++j) ASSERT_NEAR(b[j], gain[j] * a[j], 1e-5f) << j;
    }
  }
}

TEST(SpinalCpg, SteeringLeftShortensTheLeftStrideAndKeepsTheRightFull) {
  CpgDrive straight, left;
  left.steer = 0.3f;
  SpinalCpg a, b, straight_cpg;
  const float full = peak_over_cycle(straight_cpg, straight, joint_index(kFrontRight, kPitch));
  const float fl = peak_over_cycle(a, left, joint_index(kFrontLeft, kPitch));
  const float fr = peak_over_cycle(b, left, joint_index(kFrontRight, kPitch));
  // A stride longer than the full one does not turn the Freenove, so the outside stays
  // full and the inside shortens by 2 |steer|.
  EXPECT_NEAR(fr / full, 1.0f, 1e-4f);
  EXPECT_NEAR(fl / fr, 1.0f - 2.0f * 0.3f, 0.01f);

  CpgDrive right;
  right.steer = -0.3f;
  SpinalCpg c, d;
  EXPECT_GT(peak_over_cycle(c, right, joint_index(kRearLeft, kKnee)),
            1.5f * peak_over_cycle(d, right, joint_index(kRearRight, kKnee)));
}

TEST(SpinalCpg, ABrakedGaitStillTurnsDownToPivotingOnTheInsideLegs) {
  CpgDrive braked;
  braked.inhibition = 0.3f;
  braked.steer = -0.2f;  // right: the right legs are inside
  SpinalCpg a, b;
  const float left = peak_over_cycle(a, braked, joint_index(kRearLeft, kPitch));
  const float right = peak_over_cycle(b, braked, joint_index(kRearRight, kPitch));
  EXPECT_NEAR(right / left, (0.5f - 0.4f) / 0.5f, 0.01f);  // outside 0.3 + 0.2, inside 0.1

  braked.steer = -0.6f;  // the inside stride would be negative: it stops at zero
  SpinalCpg c, d;
  EXPECT_GT(peak_over_cycle(c, braked, joint_index(kRearLeft, kPitch)), 0.1f);
  EXPECT_EQ(peak_over_cycle(d, braked, joint_index(kRearRight, kPitch)), 0.0f);
}

TEST(SpinalCpg, SteeringIsClippedAtPointSix) {
  CpgDrive hard, limit;
  hard.steer = 3.0f;
  limit.steer = 0.6f;
  SpinalCpg a, b;
  JointArray out_a{}, out_b{};
  for (int i = 0; i < 100; ++i) {
    a.step(hard, kDt, out_a);
    b.step(limit, kDt, out_b);
    ASSERT_EQ(out_a, out_b);
  }
}

TEST(SpinalCpg, AmplitudeMaturesFromHalfToPointEightOverFiveThousandSteps) {
  SpinalCpg cpg;
  const CpgDrive drive;
  const float arousal = 0.7f + 0.6f * drive.norepinephrine;
  EXPECT_NEAR(cpg.amplitude(drive), 0.5f * arousal, 1e-6f);
  JointArray out{};
  for (int i = 0; i < 2500; ++i) cpg.step(drive, kDt, out);
  EXPECT_NEAR(cpg.amplitude(drive), 0.65f * arousal, 1e-4f);
  for (int i = 0; i < 2500; ++i) cpg.step(drive, kDt, out);
  EXPECT_NEAR(cpg.amplitude(drive), 0.8f * arousal, 1e-6f);
  const float mature_knee = peak_over_cycle(cpg, drive, joint_index(kFrontLeft, kKnee));
  EXPECT_NEAR(mature_knee, 0.5f * 0.8f * arousal, 1e-3f);
}

TEST(SpinalCpg, MaturityLimitKeepsTheAmplitudeSmallAfterAFall) {
  SpinalCpg cpg;
  CpgDrive drive;
  JointArray out{};
  for (int i = 0; i < 5000; ++i) cpg.step(drive, kDt, out);  // fully matured
  const float arousal = 0.7f + 0.6f * drive.norepinephrine;
  drive.maturity_limit = 0.0f;  // no competence left
  EXPECT_NEAR(cpg.amplitude(drive), 0.5f * arousal, 1e-6f);
  drive.maturity_limit = 0.5f;
  EXPECT_NEAR(cpg.amplitude(drive), 0.65f * arousal, 1e-5f);
  drive.maturity_limit = 1.0f;
  EXPECT_NEAR(cpg.amplitude(drive), 0.8f * arousal, 1e-6f);
}

TEST(SpinalCpg, NorepinephrineAndAmplitudeScaleRaiseTheAmplitude) {
  SpinalCpg calm, aroused, half;
  CpgDrive high_ne;
  high_ne.norepinephrine = 0.9f;
  CpgDrive halved;
  halved.amplitude_scale = 0.5f;
  const int knee = joint_index(kFrontRight, kKnee);
  const float base = peak_over_cycle(calm, CpgDrive{}, knee);
  EXPECT_NEAR(peak_over_cycle(aroused, high_ne, knee) / base, (0.7f + 0.54f) / (0.7f + 0.12f),
              0.01f);
  EXPECT_NEAR(peak_over_cycle(half, halved, knee) / base, 0.5f, 0.01f);
}

TEST(SpinalCpg, KneeFlexesWhileTheLegSwingsForward) {
  SpinalCpg cpg;
  JointArray out{};
  cpg.step(CpgDrive{}, kDt, out);
  int agree = 0, moving = 0;
  for (int i = 0; i < 400; ++i) {
    const JointArray before = out;
    cpg.step(CpgDrive{}, kDt, out);
    for (int leg = 0; leg < kLegCount; ++leg) {
      const float forward = out[joint_index(leg, kPitch)] - before[joint_index(leg, kPitch)];
      const float knee = out[joint_index(leg, kKnee)];
      if (std::fabs(forward) < 1e-3f || std::fabs(knee) < 0.05f) continue;
      ++moving;
      if ((forward > 0.0f) == (knee > 0.0f)) ++agree;
    }
  }
  ASSERT_GT(moving, 500);
  EXPECT_EQ(agree, moving);
}

TEST(SpinalCpg, RearwardStanceExcursionIsLongerThanTheForwardSwing) {
  SpinalCpg cpg;
  cpg.mutable_state().maturation_step = cpg.config().maturation_steps;  // constant A
  JointArray out{};
  float most_forward = 0.0f, most_rearward = 0.0f;
  for (int i = 0; i < 200; ++i) {
    cpg.step(CpgDrive{}, kDt, out);
    most_forward = std::max(most_forward, out[joint_index(kFrontLeft, kPitch)]);
    most_rearward = std::min(most_rearward, out[joint_index(kFrontLeft, kPitch)]);
  }
  EXPECT_NEAR(-most_rearward / most_forward, 1.3f / 0.8f, 0.01f);
}

TEST(SpinalCpg, FullInhibitionHoldsTheStandPose) {
  SpinalCpg cpg;
  CpgDrive stopped;
  stopped.inhibition = 0.0f;
  JointArray out{};
  out.fill(0.5f);
  for (int i = 0; i < 50; ++i) {
    cpg.step(stopped, kDt, out);
    for (float u : out) ASSERT_EQ(u, 0.0f);
  }
}

TEST(SpinalCpg, OutputStaysInsideTheUnitRange) {
  SpinalCpg cpg;
  CpgDrive extreme;
  extreme.amplitude_scale = 10.0f;
  extreme.norepinephrine = 1.0f;
  extreme.steer = -1.0f;
  JointArray out{};
  float largest = 0.0f;
  for (int i = 0; i < 400; ++i) {
    cpg.step(extreme, kDt, out);
    for (float u : out) {
      ASSERT_LE(std::fabs(u), 1.0f);
      largest = std::max(largest, std::fabs(u));
    }
  }
  EXPECT_EQ(largest, 1.0f);  // it did saturate, so the clip was exercised
}

TEST(SpinalCpg, RestoredStateContinuesBitIdentically) {
  SpinalCpg original;
  CpgDrive drive;
  drive.steer = 0.2f;
  JointArray out{};
  for (int i = 0; i < 777; ++i) original.step(drive, kDt, out);
  SpinalCpg restored;
  restored.mutable_state() = original.state();
  JointArray a{}, b{};
  for (int i = 0; i < 500; ++i) {
    original.step(drive, kDt, a);
    restored.step(drive, kDt, b);
    ASSERT_EQ(a, b);
  }
  EXPECT_EQ(original.phase_rad(), restored.phase_rad());
}

}  // namespace
}  // namespace flocke
