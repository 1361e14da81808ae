// Steering: the sign conventions of VOR and the phototaxis PID (a target on the left turns
// the robot left), their dead zones, limits and damping, the light memory's 10 s hold, and
// exact state restore. Closed-loop tests use a planar robot whose yaw rate is
// proportional to the steer (steer > 0 = counter-clockwise = left, body_conventions.h).
#include "core/steering.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace flocke {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kDt = 0.005f;

struct PlanarRobot {
  float x = 0.0f, y = 0.0f, yaw = 0.0f;
  float target_x = 0.0f, target_y = 0.0f;
  float yaw_rate_per_steer = 2.0f;  // rad/s per unit steer
  float speed = 0.0f;               // m/s

  float distance() const { return std::hypot(target_x - x, target_y - y); }
  float heading() const { return wrap_angle(std::atan2(target_y - y, target_x - x) - yaw) / kPi; }
  float brightness() const {
    const float d = distance();
    return std::min(1.0f, 3.0f / ((0.5f + d) * (0.5f + d)));
  }
  void step(float steer, float dt) {
    yaw = wrap_angle(yaw + yaw_rate_per_steer * steer * dt);
    x += speed * std::cos(yaw) * dt;
    y += speed * std::sin(yaw) * dt;
  }
};

// --- VOR ------------------------------------------------------------------------------

float settle_vor(float heading, float cpg_weight = 0.9f, float modulation = 0.0f) {
  VorSteering vor;
  float steer = 0.0f;
  for (int i = 0; i < 50; ++i) steer = vor.update(heading, 1.0f, cpg_weight, modulation);
  return steer;
}

TEST(VorSteering, TargetOnTheLeftTurnsLeft) { EXPECT_GT(settle_vor(0.3f), 0.0f); }

TEST(VorSteering, TargetOnTheRightTurnsRight) { EXPECT_LT(settle_vor(-0.3f), 0.0f); }

TEST(VorSteering, NoCommandInsideTheDeadZone) {
  EXPECT_EQ(settle_vor(0.04f), 0.0f);
  EXPECT_EQ(settle_vor(-0.04f), 0.0f);
  EXPECT_GT(settle_vor(0.06f), 0.0f);
}

TEST(VorSteering, SquareRootResponseBeyondTheDeadZone) {
  // Settled, the D term is 0: raw = sign(h) sqrt(|h| - 0.05) 0.45 / max(0.3, w).
  EXPECT_NEAR(settle_vor(0.3f, 0.9f), std::sqrt(0.25f) * 0.45f / 0.9f, 1e-4f);
}

TEST(VorSteering, OffWhenNotUpright) {
  VorSteering vor;
  for (int i = 0; i < 50; ++i) EXPECT_EQ(vor.update(0.5f, 0.4f, 0.9f), 0.0f);
  // Engaged, then the robot tips over: the command decays to nothing.
  for (int i = 0; i < 50; ++i) vor.update(0.5f, 1.0f, 0.9f);
  ASSERT_GT(vor.steer(), 0.1f);
  for (int i = 0; i < 200; ++i) vor.update(0.5f, 0.3f, 0.9f);
  EXPECT_LT(vor.steer(), 1e-6f);
}

TEST(VorSteering, LostTargetDecaysAndAReturningOneGivesNoDerivativeKick) {
  VorSteering vor;
  for (int i = 0; i < 50; ++i) vor.update(0.1f, 1.0f, 0.9f);
  for (int i = 0; i < 100; ++i) vor.relax();
  EXPECT_LT(std::fabs(vor.steer()), 1e-6f);
  // The ball reappears far to the left: the first command is the plain proportional one,
  // not boosted or reversed by a jump from the old heading.
  VorSteering fresh;
  EXPECT_FLOAT_EQ(vor.update(0.6f, 1.0f, 0.9f), fresh.update(0.6f, 1.0f, 0.9f));
}

TEST(VorSteering, OutputIsClippedToMax) {
  EXPECT_FLOAT_EQ(settle_vor(1.0f, 0.3f), 0.55f);
  EXPECT_FLOAT_EQ(settle_vor(-1.0f, 0.3f), -0.55f);
}

TEST(VorSteering, SmallerCpgWeightSteersHarder) {
  EXPECT_GT(settle_vor(0.2f, 0.4f), settle_vor(0.2f, 0.9f));
  // Below the floor of 0.3 the boost stops growing.
  EXPECT_FLOAT_EQ(settle_vor(0.2f, 0.1f), settle_vor(0.2f, 0.3f));
}

TEST(VorSteering, CerebellarGainModulationScalesTheCommand) {
  EXPECT_NEAR(settle_vor(0.2f, 0.9f, 0.5f), 1.5f * settle_vor(0.2f, 0.9f, 0.0f), 1e-5f);
  EXPECT_EQ(settle_vor(0.2f, 0.9f, -1.0f), 0.0f);
}

TEST(VorSteering, DerivativeTermBrakesWhileTheHeadingCloses) {
  VorSteering closing, opening;
  closing.update(0.4f, 1.0f, 0.9f);
  opening.update(0.2f, 1.0f, 0.9f);
  closing.mutable_state().smoothed_steer = 0.0f;
  opening.mutable_state().smoothed_steer = 0.0f;
  const float a = closing.update(0.3f, 1.0f, 0.9f);  // heading falling: turning towards it
  const float b = opening.update(0.3f, 1.0f, 0.9f);  // heading rising: falling behind
  EXPECT_GT(a, 0.0f);
  EXPECT_LT(a, b);
}

TEST(VorSteering, ClosedLoopTurnsTowardsTheTarget) {
  for (float side : {1.0f, -1.0f}) {
    PlanarRobot robot;
    robot.target_x = 0.0f;
    robot.target_y = 2.0f * side;  // 90 degrees to the left (side 1) or right
    VorSteering vor;
    for (int i = 0; i < 4000; ++i) robot.step(vor.update(robot.heading(), 1.0f, 0.9f), kDt);
    EXPECT_LT(std::fabs(robot.heading()), 0.08f) << "side " << side;
    EXPECT_GT(robot.yaw * side, 1.3f) << "side " << side;
  }
}

TEST(VorSteering, RestoredStateContinuesBitIdentically) {
  VorSteering original;
  auto heading = [](int i) { return 0.8f * std::sin(0.013f * i); };
  for (int i = 0; i < 300; ++i) original.update(heading(i), 1.0f, 0.7f, 0.1f);
  VorSteering restored;
  restored.mutable_state() = original.state();
  for (int i = 300; i < 1000; ++i) {
    const float up = (i % 97 < 10) ? 0.3f : 1.0f;
    ASSERT_EQ(original.update(heading(i), up, 0.7f, 0.1f),
              restored.update(heading(i), up, 0.7f, 0.1f))
        << "step " << i;
  }
}

// --- Phototaxis PID -------------------------------------------------------------------

float settle_pid(float heading, float brightness) {
  PhototaxisPid pid;
  float steer = 0.0f;
  for (int i = 0; i < 100; ++i) steer = pid.update(0.7f, heading, brightness, kDt);
  return steer;
}

TEST(PhototaxisPid, LightOnTheLeftTurnsLeft) { EXPECT_GT(settle_pid(0.5f, 0.8f), 0.0f); }

TEST(PhototaxisPid, LightOnTheRightTurnsRight) { EXPECT_LT(settle_pid(-0.5f, 0.8f), 0.0f); }

TEST(PhototaxisPid, NoCommandInsideTheOffsetDeadZone) {
  // o = heading * brightness = 0.04 < 0.05: straight ahead.
  EXPECT_EQ(settle_pid(0.08f, 0.5f), 0.0f);
  EXPECT_EQ(settle_pid(-0.08f, 0.5f), 0.0f);
  EXPECT_GT(settle_pid(0.12f, 0.5f), 0.0f);
}

TEST(PhototaxisPid, NoLightNoCommand) {
  PhototaxisPid pid;
  for (int i = 0; i < 100; ++i) pid.update(0.0f, 0.5f, 0.9f, kDt);
  ASSERT_GT(pid.steer(), 0.0f);
  ASSERT_GT(pid.state().integral, 0.0f);
  for (int i = 0; i < 200; ++i) pid.update(0.0f, 0.5f, 0.01f, kDt);
  EXPECT_LT(pid.steer(), 1e-6f);
  EXPECT_EQ(pid.state().integral, 0.0f);
}

TEST(PhototaxisPid, ProportionalStepMatchesTheSetPoint) {
  // First step: no D, integral e dt. e = 31 deg * o in degrees, o = 0.1 * 0.8 (below the
  // output clip).
  PhototaxisPid pid;
  const float e = 31.0f * 0.08f;
  const float out = 0.08f * e + 0.005f * e * kDt;
  EXPECT_NEAR(pid.update(1.0f, 0.1f, 0.8f, kDt), 0.3f * out, 1e-5f);
}

TEST(PhototaxisPid, IntegratorIsClamped) {
  PhototaxisPid pid;
  for (int i = 0; i < 200; ++i) pid.steer_to_yaw(3.0f, 0.0f, 1.0f);
  EXPECT_FLOAT_EQ(pid.state().integral, 30.0f);
  for (int i = 0; i < 200; ++i) pid.steer_to_yaw(-3.0f, 0.0f, 1.0f);
  EXPECT_FLOAT_EQ(pid.state().integral, -30.0f);
}

TEST(PhototaxisPid, OutputIsClipped) {
  PhototaxisPid pid;
  float steer = 0.0f;
  for (int i = 0; i < 200; ++i) steer = pid.steer_to_yaw(2.0f, 0.0f, kDt);
  EXPECT_NEAR(steer, 0.6f, 1e-5f);
  for (int i = 0; i < 200; ++i) steer = pid.steer_to_yaw(-2.0f, 0.0f, kDt);
  EXPECT_NEAR(steer, -0.6f, 1e-5f);
}

TEST(PhototaxisPid, YawErrorTakesTheShortWayRound) {
  // Target 3.0 rad, yaw -3.0 rad: 0.28 rad clockwise, not 6 rad counter-clockwise.
  PhototaxisPid pid;
  EXPECT_LT(pid.steer_to_yaw(3.0f, -3.0f, kDt), 0.0f);
  EXPECT_NEAR(pid.state().previous_error, (6.0f - 2.0f * kPi) * 180.0f / kPi, 1e-3f);
}

TEST(PhototaxisPid, ClosedLoopTurnsTowardsTheLight) {
  for (float side : {1.0f, -1.0f}) {
    PlanarRobot robot;
    robot.target_y = 2.5f * side;
    robot.yaw_rate_per_steer = 0.25f;  // the Freenove's trot: about 8 deg/s at steer 0.6
    robot.speed = 0.05f;
    PhototaxisPid pid;
    const float start = robot.heading();
    for (int i = 0; i < 4000; ++i) {
      robot.step(pid.update(robot.yaw, robot.heading(), robot.brightness(), kDt), kDt);
    }
    EXPECT_GT(robot.yaw * side, 0.5f) << "side " << side;
    EXPECT_LT(std::fabs(robot.heading()), 0.5f * std::fabs(start)) << "side " << side;
  }
}

TEST(PhototaxisPid, RestoredStateContinuesBitIdentically) {
  PhototaxisPid original;
  auto brightness = [](int i) { return (i % 211 < 30) ? 0.0f : 0.6f; };
  auto heading = [](int i) { return 0.9f * std::sin(0.011f * i); };
  for (int i = 0; i < 400; ++i) original.update(0.001f * i, heading(i), brightness(i), kDt);
  PhototaxisPid restored;
  restored.mutable_state() = original.state();
  for (int i = 400; i < 1200; ++i) {
    ASSERT_EQ(original.update(0.001f * i, heading(i), brightness(i), kDt),
              restored.update(0.001f * i, heading(i), brightness(i), kDt))
        << "step " << i;
  }
}

// --- Light memory ---------------------------------------------------------------------

TEST(LightMemory, RemembersTheLastDirectionAfterTheLightIsLost) {
  LightMemory memory;
  EXPECT_FALSE(memory.update(0.2f, 0.5f, 0.6f, kDt));  // visible: nothing to remember yet
  EXPECT_TRUE(memory.update(0.25f, 0.0f, 0.0f, kDt));  // lost
  EXPECT_NEAR(memory.target_yaw(), 0.2f + 0.5f * kPi, 1e-5f);
}

TEST(LightMemory, ForgetsAfterTenSecondsOfControlTime) {
  for (float dt : {0.005f, 0.02f}) {
    LightMemory memory;
    memory.update(0.0f, -0.3f, 0.5f, dt);
    const int steps_10s = static_cast<int>(std::lround(10.0f / dt));
    for (int i = 1; i <= steps_10s - 2; ++i) {
      ASSERT_TRUE(memory.update(0.0f, 0.0f, 0.0f, dt)) << "dt " << dt << " step " << i;
    }
    for (int i = 0; i < 4; ++i) memory.update(0.0f, 0.0f, 0.0f, dt);
    EXPECT_FALSE(memory.remembering()) << "dt " << dt;
    for (int i = 0; i < 100; ++i) EXPECT_FALSE(memory.update(0.0f, 0.0f, 0.0f, dt));
  }
}

TEST(LightMemory, NothingSeenNothingRemembered) {
  LightMemory memory;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(memory.update(0.0f, 0.5f, 0.0f, kDt));
}

TEST(LightMemory, SeeingTheLightAgainRestartsTheHold) {
  LightMemory memory;
  memory.update(0.0f, 0.5f, 0.5f, kDt);
  for (int i = 0; i < 1600; ++i) memory.update(0.0f, 0.0f, 0.0f, kDt);  // 8 s
  memory.update(0.0f, -0.5f, 0.5f, kDt);                                // seen again
  for (int i = 0; i < 1900; ++i) {                                      // 9.5 s
    ASSERT_TRUE(memory.update(0.0f, 0.0f, 0.0f, kDt)) << i;
  }
  EXPECT_NEAR(memory.target_yaw(), -0.5f * kPi, 1e-5f);
}

TEST(LightMemory, KeepsThePidSteeringTowardsALostLightOnTheLeft) {
  LightMemory memory;
  PhototaxisPid pid;
  auto step = [&](float yaw, float heading, float brightness) {
    const bool remembering = memory.update(yaw, heading, brightness, kDt);
    return remembering ? pid.steer_to_yaw(memory.target_yaw(), yaw, kDt)
                       : pid.update(yaw, heading, brightness, kDt);
  };
  for (int i = 0; i < 50; ++i) step(0.0f, 0.4f, 0.5f);
  float steer = 0.0f;
  for (int i = 0; i < 1000; ++i) steer = step(0.0f, 0.0f, 0.0f);  // 5 s in the dark
  EXPECT_GT(steer, 0.0f);
  for (int i = 0; i < 1200; ++i) steer = step(0.0f, 0.0f, 0.0f);  // past 10 s
  EXPECT_LT(steer, 1e-6f);
}

TEST(LightMemory, RestoredStateContinuesBitIdentically) {
  LightMemory original;
  auto brightness = [](int i) { return (i % 900 < 100) ? 0.5f : 0.0f; };
  for (int i = 0; i < 450; ++i) original.update(0.002f * i, 0.3f, brightness(i), kDt);
  LightMemory restored;
  restored.mutable_state() = original.state();
  for (int i = 450; i < 5000; ++i) {
    ASSERT_EQ(original.update(0.002f * i, 0.3f, brightness(i), kDt),
              restored.update(0.002f * i, 0.3f, brightness(i), kDt));
    ASSERT_EQ(original.target_yaw(), restored.target_yaw());
  }
}

}  // namespace
}  // namespace flocke
