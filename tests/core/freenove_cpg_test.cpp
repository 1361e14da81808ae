// FreenoveCpg: diagonal pairs, left/right alternation, steering sign, frequency for any
// control period, foot paths, stop and persistence.
#include "core/freenove_cpg.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "test_statistics.h"

namespace flocke {
namespace {

constexpr float kTwoPi = 6.28318531f;
constexpr float kDt = 0.02f;  // the bridge's 50 Hz loop

using testing::pearson;

// Per joint, the commands of `steps` control steps.
std::vector<std::vector<float>> run(FreenoveCpg& cpg, const CpgDrive& drive, int steps,
                                    float dt = kDt) {
  std::vector<std::vector<float>> trace(kMotorCount);
  JointArray out{};
  for (int i = 0; i < steps; ++i) {
    cpg.step(drive, dt, out);
    for (int j = 0; j < kMotorCount; ++j) trace[j].push_back(out[j]);
  }
  return trace;
}

float range_of(const std::vector<float>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

TEST(FreenoveCpg, StartsAtNinetyDegreesWithEveryFootAtTheStandX) {
  FreenoveCpg cpg;
  EXPECT_NEAR(cpg.phase_rad(), kTwoPi / 4.0f, 1e-6f);
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_NEAR(cpg.foot_target(leg, CpgDrive{}).x_mm, 10.0f, 1e-4f);
  }
  // The (FL, RR) pair stands on the ground, the other pair is at the top of its lift.
  EXPECT_EQ(cpg.foot_target(kFrontLeft, CpgDrive{}).y_mm, 99.0f);
  EXPECT_NEAR(cpg.foot_target(kFrontRight, CpgDrive{}).y_mm, 93.0f, 1e-4f);
}

TEST(FreenoveCpg, PhaseAdvancesAtTheConfiguredFrequencyForAnyControlPeriod) {
  FreenoveCpgConfig config;
  config.frequency_hz = 0.56f;
  for (float dt : {0.005f, 0.02f, 0.027f}) {
    FreenoveCpg cpg(config);
    const float start = cpg.phase_rad();
    const int steps = static_cast<int>(std::round(0.54f / dt));
    run(cpg, CpgDrive{}, steps, dt);
    const float advanced = std::remainder(cpg.phase_rad() - start, kTwoPi);
    EXPECT_NEAR(advanced, std::remainder(kTwoPi * 0.56f * steps * dt, kTwoPi), 1e-3f)
        << "dt " << dt;
  }
}

TEST(FreenoveCpg, SpeedScalesFrequencyAndReverseRunsBackwards) {
  FreenoveCpgConfig slow;
  slow.speed = 0.5f;
  FreenoveCpg half(slow), full, back;
  CpgDrive reverse;
  reverse.reverse = true;
  const float start = full.phase_rad();
  run(half, CpgDrive{}, 10);
  run(full, CpgDrive{}, 10);
  run(back, reverse, 10);
  const float step = kTwoPi * 0.8f * 10 * kDt;
  EXPECT_NEAR(full.phase_rad() - start, step, 1e-4f);
  EXPECT_NEAR(half.phase_rad() - start, 0.5f * step, 1e-4f);
  EXPECT_NEAR(back.phase_rad() - start, -step, 1e-4f);
}

TEST(FreenoveCpg, DiagonalPairsMoveInPhase) {
  FreenoveCpg cpg;
  const auto trace = run(cpg, CpgDrive{}, 200);
  for (int kind = 0; kind < kJointsPerLeg; ++kind) {
    for (size_t t = 0; t < trace[0].size(); ++t) {
      ASSERT_NEAR(trace[joint_index(kFrontLeft, kind)][t], trace[joint_index(kRearRight, kind)][t],
                  1e-4f);
      ASSERT_NEAR(trace[joint_index(kFrontRight, kind)][t], trace[joint_index(kRearLeft, kind)][t],
                  1e-4f);
    }
  }
  EXPECT_GT(range_of(trace[joint_index(kFrontLeft, kPitch)]), 0.1f);  // and they do move
}

TEST(FreenoveCpg, LeftAndRightAlternate) {
  FreenoveCpg cpg;
  const auto trace = run(cpg, CpgDrive{}, 250);  // 4 cycles
  EXPECT_LT(
      pearson(trace[joint_index(kFrontLeft, kPitch)], trace[joint_index(kFrontRight, kPitch)]),
      -0.95);
  EXPECT_LT(pearson(trace[joint_index(kRearLeft, kKnee)], trace[joint_index(kRearRight, kKnee)]),
            -0.5);
}

TEST(FreenoveCpg, FootIsLiftedWhileItSwingsForward) {
  FreenoveCpg cpg;
  float previous_x = cpg.foot_target(kFrontLeft, CpgDrive{}).x_mm;
  JointArray out{};
  int swings = 0;
  for (int i = 0; i < 125; ++i) {
    cpg.step(CpgDrive{}, kDt, out);
    const FootPointMm foot = cpg.foot_target(kFrontLeft, CpgDrive{});
    if (foot.x_mm > previous_x + 0.05f) {
      ++swings;
      EXPECT_LT(foot.y_mm, 99.0f);  // off the ground while moving forward
    } else if (foot.x_mm < previous_x - 0.05f) {
      EXPECT_EQ(foot.y_mm, 99.0f);  // on the ground while pushing back
    }
    previous_x = foot.x_mm;
  }
  EXPECT_GT(swings, 20);
}

TEST(FreenoveCpg, SteeringLeftLengthensTheOutsideRightStride) {
  CpgDrive left;
  left.steer = 0.4f;
  FreenoveCpg cpg;
  const auto trace = run(cpg, left, 125);
  for (int kind : {kPitch, kKnee}) {
    EXPECT_GT(range_of(trace[joint_index(kFrontRight, kind)]),
              1.2f * range_of(trace[joint_index(kFrontLeft, kind)]));
    EXPECT_GT(range_of(trace[joint_index(kRearRight, kind)]),
              1.2f * range_of(trace[joint_index(kRearLeft, kind)]));
  }
  // The foot paths say the same in millimetres: 12 (1 + 0.4) against 12 (1 - 0.4).
  FreenoveCpg at_zero;
  at_zero.mutable_state().phase_rad = 0.0f;
  EXPECT_NEAR(at_zero.foot_target(kRearRight, left).x_mm - 10.0f, 12.0f * 1.4f, 1e-4f);
  EXPECT_NEAR(at_zero.foot_target(kFrontLeft, left).x_mm - 10.0f, 12.0f * 0.6f, 1e-4f);

  CpgDrive right;
  right.steer = -0.4f;
  FreenoveCpg other;
  const auto mirrored = run(other, right, 125);
  EXPECT_GT(range_of(mirrored[joint_index(kFrontLeft, kPitch)]),
            1.2f * range_of(mirrored[joint_index(kFrontRight, kPitch)]));
}

TEST(FreenoveCpg, FullInhibitionHoldsTheStandPose) {
  FreenoveCpg cpg;
  CpgDrive stopped;
  stopped.inhibition = 0.0f;
  JointArray out{};
  for (int i = 0; i < 60; ++i) {
    cpg.step(stopped, kDt, out);
    for (float u : out) ASSERT_EQ(u, 0.0f);
  }
}

TEST(FreenoveCpg, OutputIsInMotorCommandUnits) {
  FreenoveCpg cpg;
  cpg.mutable_state().phase_rad = 0.0f - kTwoPi * 0.8f * kDt;  // lands on phi = 0
  JointArray out{};
  cpg.step(CpgDrive{}, kDt, out);
  const FreenoveIk& ik = cpg.ik();
  const auto offsets =
      ik.joint_offsets_rad(kFrontLeft, ik.solve(cpg.foot_target(kFrontLeft, CpgDrive{})));
  const JointUnits units;
  EXPECT_NEAR(out[joint_index(kFrontLeft, kPitch)], offsets[kPitch] / units.pitch_rad, 1e-6f);
  EXPECT_NEAR(out[joint_index(kFrontLeft, kKnee)], offsets[kKnee] / units.knee_rad, 1e-6f);
  EXPECT_GT(out[joint_index(kFrontLeft, kPitch)], 0.0f);  // foot 12 mm forward: leg forward
  for (float u : out) EXPECT_LE(std::fabs(u), 1.0f);
}

TEST(FreenoveCpg, RestoredStateContinuesBitIdentically) {
  FreenoveCpg original;
  CpgDrive drive;
  drive.steer = -0.25f;
  run(original, drive, 333);
  FreenoveCpg restored;
  restored.mutable_state() = original.state();
  JointArray a{}, b{};
  for (int i = 0; i < 300; ++i) {
    original.step(drive, kDt, a);
    restored.step(drive, kDt, b);
    ASSERT_EQ(a, b);
  }
}

}  // namespace
}  // namespace flocke
