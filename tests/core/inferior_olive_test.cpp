// The inferior olive: obstacle zones and their asymmetric push/pull, the pulse
// schedules, the sign of every balance source in our body conventions, the velocity
// error, the learnt joint and steering forward models, and exact state restore.
#include "core/inferior_olive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/random.h"

namespace flocke {
namespace {

constexpr std::uint64_t kQuietStep = 7;  // no balance, velocity or forward-model pulse
constexpr std::uint64_t kBalanceStep = 50;
constexpr float kPi = 3.14159265f;

// A level robot standing at its height and walking as fast as desired: no error.
Sensors calm() {
  Sensors s;
  s.height_m = kFreenoveStandingHeightM;
  s.forward_velocity_m_s = 0.5f;
  return s;
}

ClimbingFibres olive_at(const Sensors& sensors, std::uint64_t step, float ne = 0.2f) {
  InferiorOlive olive;
  return olive.update(sensors, MotorCommand{}, 0.0f, step, ne);
}

ClimbingFibres at_range(float range_m) {
  Sensors s = calm();
  s.range_m = range_m;
  return olive_at(s, kQuietStep);
}

float push_cf(const ClimbingFibres& cf, int leg, int kind) {
  return cf[push_index(joint_index(leg, kind))];
}
float pull_cf(const ClimbingFibres& cf, int leg, int kind) {
  return cf[pull_index(joint_index(leg, kind))];
}

bool all_zero(const ClimbingFibres& cf) {
  for (float x : cf) {
    if (x != 0.0f) return false;
  }
  return true;
}

TEST(InferiorOlive, CalmBodyGivesNoClimbingFibre) {
  for (std::uint64_t step : {kQuietStep, kBalanceStep, std::uint64_t{100}}) {
    EXPECT_TRUE(all_zero(olive_at(calm(), step))) << "step " << step;
  }
}

TEST(InferiorOlive, CollisionBelowTenCentimetresPushesHardPullsSoftly) {
  const InferiorOliveConfig c;
  for (float d : {0.0f, 0.05f, 0.0999f}) {
    const ClimbingFibres cf = at_range(d);
    for (int a = 0; a < kMotorCount; ++a) {
      EXPECT_FLOAT_EQ(cf[push_index(a)], c.collision_push) << d;
      EXPECT_FLOAT_EQ(cf[pull_index(a)], c.collision_pull) << d;
    }
  }
}

TEST(InferiorOlive, DangerZoneIsGradedFromTenToThirtyCentimetres) {
  const InferiorOliveConfig c;
  const ClimbingFibres near = at_range(0.10f), mid = at_range(0.20f), far = at_range(0.2999f);
  EXPECT_NEAR(near[0], c.danger_gain, 1e-5f);  // full danger right at the collision edge
  EXPECT_LT(near[0], c.collision_push);
  EXPECT_NEAR(mid[0], 0.5f * c.danger_gain, 1e-5f);
  EXPECT_GT(far[0], 0.0f);
  EXPECT_LT(far[0], 0.01f);
  for (const ClimbingFibres* cf : {&near, &mid, &far}) {
    for (int a = 0; a < kMotorCount; ++a) {
      EXPECT_FLOAT_EQ((*cf)[push_index(a)], (*cf)[0]);
      EXPECT_NEAR((*cf)[pull_index(a)], c.danger_pull_ratio * (*cf)[0], 1e-6f);
    }
  }
}

TEST(InferiorOlive, WarningZoneTouchesOnlyTheFrontYawJoints) {
  const InferiorOliveConfig c;
  const ClimbingFibres edge = at_range(0.30f), mid = at_range(0.55f), far = at_range(0.7999f);
  EXPECT_NEAR(push_cf(edge, kFrontLeft, kYaw), c.warning_gain, 1e-5f);
  EXPECT_NEAR(push_cf(mid, kFrontLeft, kYaw), 0.5f * c.warning_gain, 1e-5f);
  EXPECT_GT(push_cf(far, kFrontLeft, kYaw), 0.0f);
  EXPECT_LT(push_cf(far, kFrontLeft, kYaw), 0.01f);
  for (const ClimbingFibres* cf : {&edge, &mid, &far}) {
    for (int leg : {kFrontLeft, kFrontRight}) {
      EXPECT_FLOAT_EQ(push_cf(*cf, leg, kYaw), push_cf(*cf, kFrontLeft, kYaw));
      EXPECT_NEAR(pull_cf(*cf, leg, kYaw), c.warning_pull_ratio * push_cf(*cf, leg, kYaw), 1e-6f);
    }
    for (int k = 0; k < kPurkinjeCount; ++k) {
      const int actuator = k / 2;
      if (actuator == joint_index(kFrontLeft, kYaw) || actuator == joint_index(kFrontRight, kYaw)) {
        continue;
      }
      EXPECT_EQ((*cf)[k], 0.0f) << "PkC " << k;
    }
  }
}

TEST(InferiorOlive, NothingBeyondEightyCentimetresOrOutOfRange) {
  for (float d :
       {0.80f, 1.5f, 3.99f, kRangeMaxM, 9.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()}) {
    EXPECT_TRUE(all_zero(at_range(d))) << d;
  }
}

TEST(InferiorOlive, BalanceFiresOnlyOnItsPulse) {
  Sensors s = calm();
  s.roll_rad = 0.15f;
  InferiorOlive olive;
  for (std::uint64_t step = 1; step <= 200; ++step) {
    const ClimbingFibres& cf = olive.update(s, MotorCommand{}, 0.0f, step, 0.2f);
    EXPECT_EQ(all_zero(cf), step % 50 != 0) << "step " << step;
  }
}

// Roll + = right side down: the feet move towards the fall (-y), right feet out (yaw
// push), left feet in (yaw pull); nothing on pitch or knee joints.
TEST(InferiorOlive, RollRightSideDownMovesTheFeetRight) {
  const InferiorOliveConfig c;
  Sensors s = calm();
  s.roll_rad = 0.15f;
  const ClimbingFibres cf = olive_at(s, kBalanceStep);
  const float expected = c.roll_gain * s.roll_rad / c.roll_scale;
  for (int leg = 0; leg < kLegCount; ++leg) {
    if (is_left_leg(leg)) {
      EXPECT_NEAR(pull_cf(cf, leg, kYaw), expected, 1e-6f);
      EXPECT_EQ(push_cf(cf, leg, kYaw), 0.0f);
    } else {
      EXPECT_NEAR(push_cf(cf, leg, kYaw), expected, 1e-6f);
      EXPECT_EQ(pull_cf(cf, leg, kYaw), 0.0f);
    }
    for (int kind : {kPitch, kKnee}) {
      EXPECT_EQ(push_cf(cf, leg, kind) + pull_cf(cf, leg, kind), 0.0f);
    }
  }
  s.roll_rad = -0.15f;
  const ClimbingFibres mirrored = olive_at(s, kBalanceStep);
  EXPECT_NEAR(push_cf(mirrored, kFrontLeft, kYaw), expected, 1e-6f);
  EXPECT_NEAR(pull_cf(mirrored, kRearRight, kYaw), expected, 1e-6f);
}

TEST(InferiorOlive, PitchNoseDownSwingsEveryLegForward) {
  const InferiorOliveConfig c;
  Sensors s = calm();
  s.pitch_rad = 0.12f;
  const ClimbingFibres cf = olive_at(s, kBalanceStep);
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_NEAR(push_cf(cf, leg, kPitch), c.pitch_gain * s.pitch_rad / c.pitch_scale, 1e-6f);
    EXPECT_EQ(pull_cf(cf, leg, kPitch), 0.0f);
    EXPECT_EQ(push_cf(cf, leg, kYaw) + pull_cf(cf, leg, kKnee), 0.0f);
  }
  s.pitch_rad = -0.12f;
  const ClimbingFibres nose_up = olive_at(s, kBalanceStep);
  for (int leg = 0; leg < kLegCount; ++leg) EXPECT_GT(pull_cf(nose_up, leg, kPitch), 0.0f);
}

// A CCW yaw rate is braked by a clockwise stance torque: front feet to +y, rear feet
// to -y, i.e. FL out (push), FR in (pull), RL in (pull), RR out (push).
TEST(InferiorOlive, CounterClockwiseYawRateBracesDiagonally) {
  Sensors s = calm();
  s.gyro_z_rad_s = 0.5f;
  const ClimbingFibres cf = olive_at(s, kBalanceStep);
  EXPECT_GT(push_cf(cf, kFrontLeft, kYaw), 0.0f);
  EXPECT_GT(push_cf(cf, kRearRight, kYaw), 0.0f);
  EXPECT_GT(pull_cf(cf, kFrontRight, kYaw), 0.0f);
  EXPECT_GT(pull_cf(cf, kRearLeft, kYaw), 0.0f);
  EXPECT_EQ(pull_cf(cf, kFrontLeft, kYaw) + pull_cf(cf, kRearRight, kYaw), 0.0f);
  EXPECT_EQ(push_cf(cf, kFrontRight, kYaw) + push_cf(cf, kRearLeft, kYaw), 0.0f);
}

TEST(InferiorOlive, LeftwardDriftPlacesTheFeetLeft) {
  Sensors s = calm();
  s.lateral_velocity_m_s = 0.2f;
  const ClimbingFibres cf = olive_at(s, kBalanceStep);
  for (int leg = 0; leg < kLegCount; ++leg) {
    if (is_left_leg(leg)) {
      EXPECT_GT(push_cf(cf, leg, kYaw), 0.0f);  // out = +y
      EXPECT_EQ(pull_cf(cf, leg, kYaw), 0.0f);
    } else {
      EXPECT_GT(pull_cf(cf, leg, kYaw), 0.0f);  // in = +y
      EXPECT_EQ(push_cf(cf, leg, kYaw), 0.0f);
    }
  }
}

TEST(InferiorOlive, SunkBodyExtendsTheKnees) {
  const InferiorOliveConfig c;
  Sensors s = calm();
  s.height_m = 0.3f * kFreenoveStandingHeightM;
  const ClimbingFibres cf = olive_at(s, kBalanceStep);
  const float expected =
      c.height_gain * (c.low_height_fraction - 0.3f) * kFreenoveStandingHeightM / c.height_scale_m;
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_NEAR(pull_cf(cf, leg, kKnee), expected, 1e-5f);  // knee - = extension
    EXPECT_EQ(push_cf(cf, leg, kKnee), 0.0f);
  }
  s.height_m = std::numeric_limits<float>::quiet_NaN();  // hardware: unknown height
  EXPECT_TRUE(all_zero(olive_at(s, kBalanceStep)));
}

TEST(InferiorOlive, VestibularAccelerationFiresBeforeTheTilt) {
  InferiorOlive olive;
  Sensors s = calm();
  olive.update(s, MotorCommand{}, 0.0f, 1, 0.2f);
  s.gyro_x_rad_s = 2.0f;  // rolling right side down, angle still level
  const ClimbingFibres& cf = olive.update(s, MotorCommand{}, 0.0f, kBalanceStep, 0.2f);
  EXPECT_GT(olive.state().vestibular_error, 0.0f);
  EXPECT_GT(push_cf(cf, kFrontRight, kYaw), 0.0f);  // same pattern as a roll +
  EXPECT_GT(pull_cf(cf, kFrontLeft, kYaw), 0.0f);
  EXPECT_EQ(push_cf(cf, kFrontLeft, kYaw), 0.0f);
  // Steady rotation is no acceleration: the EMA decays at the next pulses.
  const float first = push_cf(cf, kFrontRight, kYaw);
  const ClimbingFibres& later = olive.update(s, MotorCommand{}, 0.0f, 2 * kBalanceStep, 0.2f);
  EXPECT_LT(push_cf(later, kFrontRight, kYaw), first);
}

TEST(InferiorOlive, VelocityErrorEveryHundredStepsScaledByNorepinephrine) {
  const InferiorOliveConfig c;
  Sensors s = calm();
  s.forward_velocity_m_s = 0.0f;
  const ClimbingFibres stopped = olive_at(s, 100);
  for (int a = 0; a < kMotorCount; ++a) {
    EXPECT_FLOAT_EQ(stopped[push_index(a)], c.velocity_push_gain);
    EXPECT_FLOAT_EQ(stopped[pull_index(a)], c.velocity_pull_gain);
  }
  EXPECT_TRUE(all_zero(olive_at(s, 50)));  // a balance pulse, not a velocity one

  s.forward_velocity_m_s = 0.3f;
  EXPECT_TRUE(all_zero(olive_at(s, 100, 0.2f)));          // desired 0.15: fast enough
  const ClimbingFibres aroused = olive_at(s, 100, 0.9f);  // desired 0.45
  EXPECT_NEAR(aroused[0], c.velocity_push_gain * (1.0f - 0.3f / 0.45f), 1e-5f);
}

TEST(InferiorOlive, UnknownVelocityTeachesNothing) {
  Sensors s = calm();
  s.forward_velocity_m_s = std::numeric_limits<float>::quiet_NaN();  // hardware: no odometry
  s.lateral_velocity_m_s = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(all_zero(olive_at(s, 100)));
  EXPECT_TRUE(all_zero(olive_at(s, 50)));
}

TEST(InferiorOlive, ForwardModelGainConvergesToTheJointResponse) {
  InferiorOlive olive;
  Sensors s = calm();
  MotorCommand command;
  JointArray true_gain{};
  for (int j = 0; j < kMotorCount; ++j) {
    true_gain[j] = 0.005f + 0.01f * static_cast<float>(j);  // 0.005 .. 0.115 around k0 0.02
    command.u[j] = (j % 2 ? -0.5f : 0.5f);
  }
  const JointArray start = olive.forward_gain();
  for (std::uint64_t step = 1; step <= 300000; ++step) {
    // Joints respond to last step's command; it reverses near +-0.5 rad.
    for (int j = 0; j < kMotorCount; ++j) s.joint_angle_rad[j] += true_gain[j] * command.u[j];
    olive.update(s, command, 0.0f, step, 0.2f);
    for (int j = 0; j < kMotorCount; ++j) {
      if (std::fabs(s.joint_angle_rad[j]) > 0.5f) {
        command.u[j] = s.joint_angle_rad[j] > 0.0f ? -0.5f : 0.5f;
      }
    }
  }
  for (int j = 0; j < kMotorCount; ++j) {
    EXPECT_LT(std::fabs(olive.forward_gain()[j] - true_gain[j]),
              0.15f * std::fabs(start[j] - true_gain[j]) + 1e-4f)
        << "joint " << j;
  }
}

TEST(InferiorOlive, ForwardModelErrorTeachesTheOpposingCell) {
  InferiorOlive olive;
  Sensors s = calm();
  MotorCommand command;
  command.u[0] = 0.5f;   // moves much further + than k0 predicts
  command.u[1] = -0.5f;  // moves much further -
  olive.update(s, command, 0.0f, 24, 0.2f);
  s.joint_angle_rad[0] += 0.1f;
  s.joint_angle_rad[1] -= 0.1f;
  const ClimbingFibres& cf = olive.update(s, command, 0.0f, 25, 0.2f);
  EXPECT_NEAR(cf[pull_index(0)], olive.config().forward_cf_gain, 1e-6f);
  EXPECT_EQ(cf[push_index(0)], 0.0f);
  EXPECT_NEAR(cf[push_index(1)], olive.config().forward_cf_gain, 1e-6f);
  EXPECT_EQ(cf[pull_index(1)], 0.0f);
  EXPECT_EQ(cf[push_index(2)] + cf[pull_index(2)], 0.0f);
  // Off the forward-model pulse the same surprise sends nothing.
  s.joint_angle_rad[0] += 0.1f;
  EXPECT_TRUE(all_zero(olive.update(s, command, 0.0f, 26, 0.2f)));
}

// The body turns yaw += pi * h_true * steer per step; steering alternates left and right.
InferiorOlive steer_body(float h_true, int steps) {
  InferiorOlive olive;
  Sensors s = calm();
  float steer = 0.0f;
  for (int t = 1; t <= steps; ++t) {
    s.yaw_rad = std::remainder(s.yaw_rad + kPi * h_true * steer, 2.0f * kPi);
    olive.update(s, MotorCommand{}, steer, static_cast<std::uint64_t>(t), 0.2f);
    steer = (t / 500) % 2 ? -0.5f : 0.5f;
  }
  return olive;
}

TEST(InferiorOlive, SteeringGainConvergesToTheTurnResponseBothWays) {
  const float h0 = InferiorOliveConfig{}.heading_gain_init;
  for (float h_true : {0.3f * h0, 3.0f * h0}) {
    const InferiorOlive olive = steer_body(h_true, 60000);
    EXPECT_NEAR(olive.heading_gain(), h_true, 0.05f * h_true) << h_true;
  }
}

TEST(InferiorOlive, VorGainRisesWhenTurningLessThanPredictedEitherWay) {
  const float h0 = InferiorOliveConfig{}.heading_gain_init;
  for (float steer : {0.5f, -0.5f}) {
    for (float h_true : {0.3f * h0, 3.0f * h0}) {
      InferiorOlive olive;
      Sensors s = calm();
      for (int t = 1; t <= 40; ++t) {
        s.yaw_rad += kPi * h_true * steer;
        olive.update(s, MotorCommand{}, steer, static_cast<std::uint64_t>(t), 0.2f);
      }
      if (h_true < h0) {
        EXPECT_GT(olive.vor_modulation(), 0.0f) << "under-steering, steer " << steer;
      } else {
        EXPECT_LT(olive.vor_modulation(), 0.0f) << "over-steering, steer " << steer;
      }
    }
  }
}

TEST(InferiorOlive, NoSteeringLeavesTheSteeringModelAlone) {
  InferiorOlive olive;
  Sensors s = calm();
  for (int t = 1; t <= 100; ++t) {
    s.yaw_rad += 0.01f;  // pushed round by something else
    olive.update(s, MotorCommand{}, 0.005f, static_cast<std::uint64_t>(t), 0.2f);
  }
  EXPECT_EQ(olive.heading_gain(), olive.config().heading_gain_init);
  EXPECT_EQ(olive.vor_modulation(), 0.0f);
}

TEST(InferiorOlive, HeadingChangeWrapsAcrossPi) {
  InferiorOlive olive;
  Sensors s = calm();
  s.yaw_rad = kPi - 0.005f;
  olive.update(s, MotorCommand{}, 0.5f, 1, 0.2f);
  s.yaw_rad = -kPi + 0.005f;  // turned 0.01 rad left across the seam
  olive.update(s, MotorCommand{}, 0.5f, 2, 0.2f);
  const float turned = 0.01f / kPi;
  EXPECT_NEAR(olive.state().navigation_error, 0.5f * olive.config().heading_gain_init - turned,
              1e-4f);
}

TEST(InferiorOlive, EpisodeResetDoesNotMistakeTheJumpForAnError) {
  InferiorOlive olive;
  Sensors s = calm();
  olive.update(s, MotorCommand{}, 0.0f, 24, 0.2f);
  olive.reset_episode();
  s.joint_angle_rad.fill(0.8f);  // the body was put back into another pose
  s.yaw_rad = 2.0f;
  EXPECT_TRUE(all_zero(olive.update(s, MotorCommand{}, 0.5f, 25, 0.2f)));
  EXPECT_EQ(olive.heading_gain(), olive.config().heading_gain_init);
}

TEST(InferiorOlive, SourcesCombineByMaximum) {
  Sensors s = calm();
  s.range_m = 0.05f;   // collision: 0.9 push, 0.1 pull everywhere
  s.roll_rad = 0.15f;  // roll: 0.25 on the yaw pairs
  const ClimbingFibres cf = olive_at(s, kBalanceStep);
  EXPECT_FLOAT_EQ(push_cf(cf, kFrontRight, kYaw), 0.9f);
  EXPECT_NEAR(pull_cf(cf, kFrontLeft, kYaw), 0.25f, 1e-6f);
  EXPECT_FLOAT_EQ(pull_cf(cf, kFrontRight, kYaw), 0.1f);
}

TEST(InferiorOlive, RestoredStateContinuesBitIdentically) {
  Random random(5);
  InferiorOlive original;
  auto drive = [](InferiorOlive& olive, Random& r, std::uint64_t from, std::uint64_t to) {
    for (std::uint64_t step = from; step < to; ++step) {
      Sensors s;
      for (float& q : s.joint_angle_rad) q = r.uniform(-0.3f, 0.3f);
      s.roll_rad = r.uniform(-0.2f, 0.2f);
      s.pitch_rad = r.uniform(-0.2f, 0.2f);
      s.yaw_rad = r.uniform(-3.0f, 3.0f);
      s.gyro_x_rad_s = r.uniform(-1.0f, 1.0f);
      s.gyro_y_rad_s = r.uniform(-1.0f, 1.0f);
      s.gyro_z_rad_s = r.uniform(-1.0f, 1.0f);
      s.range_m = r.uniform(0.0f, 5.0f);
      MotorCommand u;
      for (float& x : u.u) x = r.uniform(-1.0f, 1.0f);
      olive.update(s, u, r.uniform(-0.5f, 0.5f), step, r.uniform());
    }
  };
  drive(original, random, 1, 500);
  InferiorOlive restored;
  restored.mutable_state() = original.state();
  Random random_copy = random;
  drive(original, random, 500, 1000);
  drive(restored, random_copy, 500, 1000);
  EXPECT_EQ(original.state().climbing_fibre, restored.state().climbing_fibre);
  EXPECT_EQ(original.state().forward_gain, restored.state().forward_gain);
  EXPECT_EQ(original.state().heading_gain, restored.state().heading_gain);
  EXPECT_EQ(original.state().vor_modulation, restored.state().vor_modulation);
  EXPECT_EQ(original.state().angular_acceleration_ema, restored.state().angular_acceleration_ema);
  EXPECT_NE(original.state().forward_gain, InferiorOlive{}.state().forward_gain);
}

}  // namespace
}  // namespace flocke
