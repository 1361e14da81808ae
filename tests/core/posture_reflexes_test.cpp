// Posture reflexes: k_r, the vestibulospinal correction signs, the righting chain and its
// minimum state durations, crossed extension, the fade and exact state restore.
#include "core/posture_reflexes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

namespace flocke {
namespace {

constexpr int kFL = joint_index(kFrontLeft, kKnee);
constexpr int kFR = joint_index(kFrontRight, kKnee);
constexpr int kRL = joint_index(kRearLeft, kKnee);
constexpr int kRR = joint_index(kRearRight, kKnee);

// k_r's mass factor is 1 at this mass, so patterns are clearly visible.
constexpr float kHeavyKg = 20.0f;

Sensors tilted(float roll, float pitch) {
  Sensors s;
  s.roll_rad = roll;
  s.pitch_rad = pitch;
  s.dt_s = 0.005f;
  return s;
}

// Roll (pitch 0) that gives R_zz = vertical.
Sensors with_vertical(float vertical) { return tilted(std::acos(vertical), 0.0f); }

TEST(PostureReflexes, ReflexGainGrowsWithTiltAndScalesWithMass) {
  const PostureReflexConfig c;
  EXPECT_NEAR(PostureReflexes::reflex_gain(c, kHeavyKg, 1.0f), 0.15f, 1e-6f);   // level
  EXPECT_NEAR(PostureReflexes::reflex_gain(c, kHeavyKg, 0.3f), 0.90f, 1e-6f);   // fall threshold
  EXPECT_NEAR(PostureReflexes::reflex_gain(c, kHeavyKg, -1.0f), 0.90f, 1e-6f);  // saturated
  EXPECT_NEAR(PostureReflexes::reflex_gain(c, kHeavyKg, 0.65f), 0.15f + 0.75f * 0.1225f / 0.49f,
              1e-6f);
  EXPECT_NEAR(PostureReflexes::reflex_gain(c, 10.0f, 1.0f), 0.075f, 1e-6f);
}

TEST(PostureReflexes, VerticalIsOneLevelAndNegativeOnTheBack) {
  EXPECT_FLOAT_EQ(PostureReflexes::vertical_from_imu(0.0f, 0.0f), 1.0f);
  EXPECT_LT(PostureReflexes::vertical_from_imu(3.0f, 0.0f), -0.9f);
  EXPECT_LT(PostureReflexes::vertical_from_imu(0.0f, 2.5f), -0.7f);
}

// roll > 0 = right side down: the right legs lengthen (knee extends, < 0), the left legs
// shorten (knee flexes, > 0), which lifts the low right side.
TEST(PostureReflexes, VestibulospinalRollRightSideDownExtendsRightKneesAndFlexesLeft) {
  PostureReflexes reflexes({}, kHeavyKg);
  const JointArray out = reflexes.update(tilted(0.2f, 0.0f));
  ASSERT_EQ(reflexes.posture(), Posture::kStanding);
  EXPECT_LT(out[kFR], 0.0f);
  EXPECT_LT(out[kRR], 0.0f);
  EXPECT_GT(out[kFL], 0.0f);
  EXPECT_GT(out[kRL], 0.0f);
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_EQ(out[joint_index(leg, kYaw)], 0.0f);
    EXPECT_EQ(out[joint_index(leg, kPitch)], 0.0f);
  }
}

TEST(PostureReflexes, VestibulospinalRollLeftSideDownExtendsLeftKnees) {
  PostureReflexes reflexes({}, kHeavyKg);
  const JointArray out = reflexes.update(tilted(-0.2f, 0.0f));
  EXPECT_LT(out[kFL], 0.0f);
  EXPECT_LT(out[kRL], 0.0f);
  EXPECT_GT(out[kFR], 0.0f);
  EXPECT_GT(out[kRR], 0.0f);
}

// pitch > 0 = nose down: the front legs lengthen, the rear legs shorten.
TEST(PostureReflexes, VestibulospinalNoseDownExtendsFrontKneesAndFlexesRear) {
  PostureReflexes reflexes({}, kHeavyKg);
  const JointArray out = reflexes.update(tilted(0.0f, 0.2f));
  EXPECT_LT(out[kFL], 0.0f);
  EXPECT_LT(out[kFR], 0.0f);
  EXPECT_GT(out[kRL], 0.0f);
  EXPECT_GT(out[kRR], 0.0f);
}

TEST(PostureReflexes, VestibulospinalCorrectionGrowsWithTilt) {
  PostureReflexes small({}, kHeavyKg);
  PostureReflexes large({}, kHeavyKg);
  const float a = small.update(tilted(0.1f, 0.0f))[kFR];
  const float b = large.update(tilted(0.25f, 0.0f))[kFR];
  EXPECT_LT(a, 0.0f);
  EXPECT_LT(b, a);
}

TEST(PostureReflexes, VestibulospinalIgnoresTiltInsideDeadZone) {
  PostureReflexes reflexes({}, kHeavyKg);
  const JointArray out = reflexes.update(tilted(0.04f, -0.04f));
  for (float u : out) EXPECT_EQ(u, 0.0f);
}

TEST(PostureReflexes, RightingEngagesOnTheBackAfterTheStandingStateIsHeld) {
  PostureReflexes reflexes({}, kHeavyKg);
  const Sensors on_back = tilted(2.9f, 0.0f);  // R_zz about -0.97
  const int min_steps = reflexes.config().min_steps_per_state;
  for (int i = 0; i < min_steps; ++i) {
    reflexes.update(on_back);
    EXPECT_EQ(reflexes.posture(), Posture::kStanding) << "step " << i;
  }
  const JointArray out = reflexes.update(on_back);
  EXPECT_EQ(reflexes.posture(), Posture::kSupine);
  // Supine (tonic labyrinthine reflex): every knee extends.
  for (int leg = 0; leg < kLegCount; ++leg) EXPECT_LT(out[joint_index(leg, kKnee)], 0.0f);
}

TEST(PostureReflexes, RollingPushesAsymmetricallyOverTheLowSide) {
  PostureReflexes reflexes({}, kHeavyKg);
  const Sensors on_back = tilted(2.9f, 0.0f);  // roll > 0: the right side is the lower
  JointArray out{};
  for (int i = 0; i < 200 && reflexes.posture() != Posture::kRolling; ++i) {
    out = reflexes.update(on_back);
  }
  ASSERT_EQ(reflexes.posture(), Posture::kRolling);
  EXPECT_GT(reflexes.state().roll_direction, 0.0f);
  // High (left) side extends and swings across; low (right) side tucks.
  EXPECT_LT(out[kFL], 0.0f);
  EXPECT_LT(out[kRL], 0.0f);
  EXPECT_GT(out[kFR], 0.0f);
  EXPECT_GT(out[kRR], 0.0f);
  EXPECT_LT(out[joint_index(kFrontLeft, kYaw)], 0.0f);
}

TEST(PostureReflexes, SupineKicksOscillateAfterOnset) {
  PostureReflexConfig c;
  c.min_steps_per_state = 200;  // keep it supine long enough to watch the kicks
  PostureReflexes reflexes(c, kHeavyKg);
  reflexes.mutable_state().posture = Posture::kSupine;
  const Sensors on_back = tilted(3.1f, 0.0f);
  float min_pitch = 0.0f, max_pitch = 0.0f;
  for (int i = 0; i < 150; ++i) {
    const JointArray out = reflexes.update(on_back);
    ASSERT_EQ(reflexes.posture(), Posture::kSupine);
    const float pitch = out[joint_index(kFrontLeft, kPitch)];
    if (i < c.kick_onset_steps) {
      EXPECT_EQ(pitch, 0.0f);
    }
    min_pitch = std::min(min_pitch, pitch);
    max_pitch = std::max(max_pitch, pitch);
  }
  EXPECT_LT(min_pitch, -0.05f);
  EXPECT_GT(max_pitch, 0.05f);
}

TEST(PostureReflexes, RecoveryChainRunsFromBackToStanding) {
  PostureReflexes reflexes({}, kHeavyKg);
  std::vector<Posture> visited;
  auto run = [&](float vertical, int steps) {
    for (int i = 0; i < steps; ++i) {
      reflexes.update(with_vertical(vertical));
      if (visited.empty() || visited.back() != reflexes.posture()) {
        visited.push_back(reflexes.posture());
      }
    }
  };
  run(-0.9f, 150);
  run(0.2f, 150);
  run(0.5f, 100);
  run(0.95f, 100);
  const Posture chain[] = {Posture::kSupine,    Posture::kRolling,   Posture::kProne,
                           Posture::kPushingUp, Posture::kCrouching, Posture::kRising,
                           Posture::kStanding};
  size_t next = 0;
  for (Posture p : visited) {
    if (next < std::size(chain) && p == chain[next]) ++next;
  }
  EXPECT_EQ(next, std::size(chain)) << "stopped before chain step " << next;
  EXPECT_EQ(reflexes.posture(), Posture::kStanding);
}

TEST(PostureReflexes, EveryPostureIsHeldForTheMinimumSteps) {
  PostureReflexes reflexes({}, kHeavyKg);
  const float jitter[] = {0.95f, 0.2f, -0.6f, 0.5f, 0.8f, 0.1f, 0.9f};
  std::vector<int> run_lengths;
  Posture last = reflexes.posture();
  int length = 0;
  for (int i = 0; i < 3000; ++i) {
    // The tilt jumps between posture bands every 3 steps: a naive classifier would chatter.
    reflexes.update(with_vertical(jitter[(i / 3) % std::size(jitter)]));
    if (reflexes.posture() == last) {
      ++length;
    } else {
      run_lengths.push_back(length);
      last = reflexes.posture();
      length = 1;
    }
  }
  ASSERT_GE(run_lengths.size(), 5u);  // it did change state, repeatedly
  for (int n : run_lengths) EXPECT_GE(n, reflexes.config().min_steps_per_state);
}

TEST(PostureReflexes, CrossedExtensionExtendsTheDiagonalKnee) {
  PostureReflexes reflexes({}, kHeavyKg);
  Sensors s = tilted(0.0f, 0.0f);
  s.joint_angle_rad[kFL] = 0.4f;  // FL flexes
  const JointArray out = reflexes.update(s);
  EXPECT_LT(out[kRR], 0.0f);
  EXPECT_EQ(out[kFL], 0.0f);
  EXPECT_EQ(out[kFR], 0.0f);
  EXPECT_EQ(out[kRL], 0.0f);
}

TEST(PostureReflexes, CrossedExtensionCanPairContralateralLegs) {
  PostureReflexConfig c;
  c.crossed_diagonal = false;
  PostureReflexes reflexes(c, kHeavyKg);
  Sensors s = tilted(0.0f, 0.0f);
  s.joint_angle_rad[kRR] = 0.4f;  // RR flexes
  const JointArray out = reflexes.update(s);
  EXPECT_LT(out[kRL], 0.0f);
  EXPECT_EQ(out[kFL], 0.0f);
  EXPECT_EQ(out[kFR], 0.0f);
  EXPECT_EQ(out[kRR], 0.0f);
}

TEST(PostureReflexes, CrossedExtensionIsSilentForSmallDifferences) {
  PostureReflexes reflexes({}, kHeavyKg);
  Sensors s = tilted(0.0f, 0.0f);
  s.joint_angle_rad[kFR] = 0.05f;
  const JointArray out = reflexes.update(s);
  for (float u : out) EXPECT_EQ(u, 0.0f);
}

TEST(PostureReflexes, ReflexesFadeAsTheBrainMatures) {
  PostureReflexes fresh({}, kHeavyKg);
  PostureReflexes mature({}, kHeavyKg);
  mature.mutable_state().total_steps = mature.config().fade_end_steps;
  const float a = fresh.update(tilted(0.2f, 0.0f))[kFR];
  const float b = mature.update(tilted(0.2f, 0.0f))[kFR];
  ASSERT_LT(a, 0.0f);
  EXPECT_NEAR(b / a, mature.config().fade_min, 1e-5f);
  EXPECT_FLOAT_EQ(PostureReflexes::fade(mature.config(), 275000), 0.55f);
}

TEST(PostureReflexes, OutputScalesWithBodyMass) {
  PostureReflexes heavy_reflexes({}, kHeavyKg);
  PostureReflexes light_reflexes({}, 5.0f);
  const float a = heavy_reflexes.update(tilted(0.2f, 0.1f))[kRR];
  const float b = light_reflexes.update(tilted(0.2f, 0.1f))[kRR];
  ASSERT_NE(a, 0.0f);
  EXPECT_NEAR(b / a, 0.25f, 1e-5f);
}

TEST(PostureReflexes, RestoredStateContinuesBitIdentically) {
  PostureReflexes original({}, kHeavyKg);
  auto input = [](int i) {
    Sensors s = tilted(2.5f * std::sin(0.004f * i), 0.3f * std::cos(0.01f * i));
    s.joint_angle_rad[kFL] = 0.3f * std::sin(0.05f * i);
    s.forward_velocity_m_s = 0.03f;
    return s;
  };
  for (int i = 0; i < 700; ++i) original.update(input(i));
  PostureReflexes restored({}, kHeavyKg);
  restored.mutable_state() = original.state();
  for (int i = 700; i < 2000; ++i) {
    const JointArray a = original.update(input(i));
    const JointArray b = restored.update(input(i));
    ASSERT_EQ(a, b) << "step " << i;
  }
}

}  // namespace
}  // namespace flocke
