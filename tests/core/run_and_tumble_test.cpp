// Run-and-tumble: phase lengths, longer runs while the light brightens, tumbles towards a
// light off to one side (counted), none in the dark or with the light ahead, and exact
// state restore. The closed-loop test walks a planar robot whose yaw rate follows the
// steer (> 0 = left).
#include "core/run_and_tumble.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace flocke {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float wrap(float a) { return std::remainder(a, 2.0f * kPi); }

struct PlanarRobot {
  float x = 0.0f, y = 0.0f, yaw = 0.0f;
  float light_x = 0.0f, light_y = 0.0f;
  float brightness() const {
    const float d = std::hypot(light_x - x, light_y - y);
    return std::min(1.0f, 3.0f / ((0.5f + d) * (0.5f + d)));
  }
  float heading() const { return wrap(std::atan2(light_y - y, light_x - x) - yaw) / kPi; }
  void step(float steer, float dt) {
    yaw = wrap(yaw + 10.0f * steer * dt);
    x += 0.1f * std::cos(yaw) * dt;
    y += 0.1f * std::sin(yaw) * dt;
  }
};

TEST(RunAndTumble, PhasesLastRunSniffTumbleSteps) {
  RunAndTumble rt;
  const RunAndTumbleConfig& c = rt.config();
  // Bright light well off to the left, constant: no brightening, always a tumble.
  for (int i = 0; i < c.run_steps; ++i) {
    ASSERT_EQ(rt.phase(), TumblePhase::kRun) << i;
    EXPECT_EQ(rt.update(0.6f, 0.5f), 0.0f);
  }
  for (int i = 0; i < c.sniff_steps; ++i) {
    ASSERT_EQ(rt.phase(), TumblePhase::kSniff) << i;
    EXPECT_EQ(rt.update(0.6f, 0.5f), 0.0f);
  }
  EXPECT_EQ(rt.tumble_count(), 1);
  for (int i = 0; i < c.tumble_steps; ++i) {
    ASSERT_EQ(rt.phase(), TumblePhase::kTumble) << i;
    EXPECT_FLOAT_EQ(rt.update(0.6f, 0.5f), 0.5f * 0.6f * 0.5f);  // tumble_gain * o
  }
  EXPECT_EQ(rt.phase(), TumblePhase::kRun);
}

TEST(RunAndTumble, TumblesRightForALightOnTheRight) {
  RunAndTumble rt;
  float min_steer = 0.0f;
  for (int i = 0; i < 200; ++i) min_steer = std::min(min_steer, rt.update(0.6f, -0.5f));
  EXPECT_GE(rt.tumble_count(), 1);
  EXPECT_LT(min_steer, 0.0f);
}

TEST(RunAndTumble, RunsLengthenWhileTheLightBrightens) {
  RunAndTumble rt;
  float brightness = 0.1f;
  auto run = [&](int steps) {
    for (int i = 0; i < steps; ++i) {
      rt.update(brightness, 0.0f);
      brightness += 0.001f;  // +0.04 over a 40-step run
    }
  };
  run(40);
  EXPECT_EQ(rt.phase(), TumblePhase::kRun);
  EXPECT_EQ(rt.state().run_length, 60);
  run(60);
  EXPECT_EQ(rt.state().run_length, 90);
  run(90);
  EXPECT_EQ(rt.state().run_length, 120);
  run(120);
  EXPECT_EQ(rt.state().run_length, 120);  // capped
  EXPECT_EQ(rt.phase(), TumblePhase::kRun);
  // Brightness stops rising: back to a base-length run after a sniff.
  for (int i = 0; i < 120; ++i) rt.update(brightness, 0.0f);
  EXPECT_EQ(rt.phase(), TumblePhase::kSniff);
  EXPECT_EQ(rt.state().run_length, 40);
}

TEST(RunAndTumble, NoTumbleInTheDark) {
  RunAndTumble rt;
  for (int i = 0; i < 5000; ++i) EXPECT_EQ(rt.update(0.0f, 0.0f), 0.0f);
  EXPECT_EQ(rt.tumble_count(), 0);
}

TEST(RunAndTumble, NoTumbleForADimLight) {
  RunAndTumble rt;
  for (int i = 0; i < 2000; ++i) rt.update(0.08f, 0.9f);  // below 0.10
  EXPECT_EQ(rt.tumble_count(), 0);
}

TEST(RunAndTumble, NoTumbleWithTheLightAhead) {
  RunAndTumble rt;
  for (int i = 0; i < 2000; ++i) rt.update(0.9f, 0.1f);  // |o| = 0.09 < 0.15
  EXPECT_EQ(rt.tumble_count(), 0);
}

TEST(RunAndTumble, TumblesTowardsALightOnTheLeftUnderItsGradient) {
  PlanarRobot robot;
  robot.light_x = 0.3f;
  robot.light_y = 1.8f;  // ahead-left, about 80 degrees
  RunAndTumble rt;
  const float start = robot.heading();
  int tumbling_left = 0, tumbling_right = 0;
  for (int i = 0; i < 4000; ++i) {
    const float steer = rt.update(robot.brightness(), robot.heading());
    if (steer > 0.0f) ++tumbling_left;
    if (steer < 0.0f) ++tumbling_right;
    robot.step(steer, 0.005f);
  }
  EXPECT_GE(rt.tumble_count(), 1);
  EXPECT_GT(tumbling_left, 0);
  EXPECT_EQ(tumbling_right, 0);
  EXPECT_LT(std::fabs(robot.heading()), 0.5f * start);  // it turned towards the light
}

TEST(RunAndTumble, RestoredStateContinuesBitIdentically) {
  RunAndTumble original;
  auto brightness = [](int i) { return 0.3f + 0.25f * std::sin(0.003f * i); };
  auto heading = [](int i) { return 0.7f * std::sin(0.007f * i); };
  for (int i = 0; i < 333; ++i) original.update(brightness(i), heading(i));
  RunAndTumble restored;
  restored.mutable_state() = original.state();
  for (int i = 333; i < 3000; ++i) {
    ASSERT_EQ(original.update(brightness(i), heading(i)),
              restored.update(brightness(i), heading(i)))
        << "step " << i;
  }
  EXPECT_EQ(original.tumble_count(), restored.tumble_count());
  EXPECT_GT(original.tumble_count(), 0);
}

}  // namespace
}  // namespace flocke
