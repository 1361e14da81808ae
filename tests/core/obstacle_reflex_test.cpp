// Obstacle reflex: the 5 / 10 / 30 cm brake distances, the turn increment and its
// direction, and "no range" meaning no effect.
#include "core/obstacle_reflex.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace flocke {
namespace {

void expect_no_effect(const ObstacleResponse& r) {
  EXPECT_EQ(r.amplitude, 1.0f);
  EXPECT_FALSE(r.reverse);
  EXPECT_EQ(r.steer, 0.0f);
}

TEST(ObstacleReflex, NoRangeReadingHasNoEffect) {
  const ObstacleReflex reflex;
  expect_no_effect(reflex.respond(4.0f));
  expect_no_effect(reflex.respond(7.5f));
  expect_no_effect(reflex.respond(-1.0f));
  expect_no_effect(reflex.respond(std::numeric_limits<float>::quiet_NaN()));
}

TEST(ObstacleReflex, ObstacleBeyondThirtyCentimetresHasNoEffect) {
  const ObstacleReflex reflex;
  expect_no_effect(reflex.respond(0.30f));
  expect_no_effect(reflex.respond(1.5f));
}

TEST(ObstacleReflex, ReversesBelowFiveCentimetresWithoutTurning) {
  const ObstacleReflex reflex;
  const ObstacleResponse r = reflex.respond(0.03f);
  EXPECT_TRUE(r.reverse);
  EXPECT_FLOAT_EQ(r.amplitude, 0.6f);
  EXPECT_EQ(r.steer, 0.0f);
  EXPECT_FALSE(reflex.respond(0.05f).reverse);
}

TEST(ObstacleReflex, StopsBetweenFiveAndTenCentimetres) {
  const ObstacleReflex reflex;
  for (float d : {0.05f, 0.07f, 0.099f}) {
    const ObstacleResponse r = reflex.respond(d);
    EXPECT_EQ(r.amplitude, 0.0f) << d;
    EXPECT_FALSE(r.reverse) << d;
  }
  EXPECT_GT(reflex.respond(0.10f).amplitude, 0.0f);
}

TEST(ObstacleReflex, InhibitsAmplitudeBelowThirtyCentimetres) {
  const ObstacleReflex reflex;
  EXPECT_NEAR(reflex.respond(0.20f).amplitude, 0.5f, 1e-6f);  // (0.20 - 0.10) / 0.20
  EXPECT_NEAR(reflex.respond(0.28f).amplitude, 0.9f, 1e-6f);
  EXPECT_NEAR(reflex.respond(0.12f).amplitude, 0.2f, 1e-6f);  // floored at 0.2
  float previous = 0.0f;
  for (float d = 0.10f; d < 0.30f; d += 0.01f) {
    const float a = reflex.respond(d).amplitude;
    EXPECT_GE(a, previous) << d;
    EXPECT_LE(a, 1.0f);
    previous = a;
  }
}

TEST(ObstacleReflex, TurnsRightByDefaultMoreStronglyWhenCloser) {
  const ObstacleReflex reflex;
  const float close_steer = reflex.respond(0.15f).steer;
  const float distant_steer = reflex.respond(0.25f).steer;
  EXPECT_NEAR(close_steer, -(1.0f - 0.15f / 0.30f) * 0.4f, 1e-6f);
  EXPECT_NEAR(distant_steer, -(1.0f - 0.25f / 0.30f) * 0.4f, 1e-6f);
  EXPECT_LT(close_steer, distant_steer);
  EXPECT_LT(distant_steer, 0.0f);
  EXPECT_LT(reflex.respond(0.07f).steer, close_steer);  // also turns while stopped
}

TEST(ObstacleReflex, TurnDirectionIsConfigurable) {
  ObstacleReflexConfig c;
  c.turn_left = true;
  const ObstacleReflex reflex(c);
  EXPECT_NEAR(reflex.respond(0.15f).steer, (1.0f - 0.15f / 0.30f) * 0.4f, 1e-6f);
  EXPECT_EQ(reflex.respond(0.02f).steer, 0.0f);
}

TEST(ObstacleReflex, AnEchoIsTheBallOnlyWhenTheBallIsSeenAheadAndNoNearerThanItsNearSide) {
  const ObstacleReflex reflex;
  Sensors s;
  s.range_m = 0.3f;
  EXPECT_FALSE(reflex.echo_is_target(s));  // no ball in sight
  s.ball_visible = true;
  s.ball_distance_m = 0.6f;
  s.ball_heading = 0.05f;
  EXPECT_TRUE(reflex.echo_is_target(s));
  s.ball_heading = -0.2f;  // 36 degrees off: the sonar hears something else
  EXPECT_FALSE(reflex.echo_is_target(s));
  s.ball_heading = 0.0f;
  s.ball_distance_m = 1.0f;  // the echo is 0.7 m short of the ball's centre, beyond 0.5
  EXPECT_FALSE(reflex.echo_is_target(s));
  s.range_m = kRangeMaxM;  // nothing heard: nothing to attribute
  EXPECT_FALSE(reflex.echo_is_target(s));
  s.range_m = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(reflex.echo_is_target(s));
}

}  // namespace
}  // namespace flocke
