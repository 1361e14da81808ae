// The avoidance microzone learns to turn at the ranges that preceded the reflex's turn.
#include "core/avoidance_microzone.h"

#include <gtest/gtest.h>

namespace flocke {
namespace {

// An approach from `from_m` to `to_m` over `steps`, with the reflex's climbing fibre
// (1 - d / 0.3) below 0.3 m, as the innate turn reflex gives it.
void approach(AvoidanceMicrozone& zone, float from_m, float to_m, int steps,
              bool with_reflex = true) {
  for (int i = 0; i < steps; ++i) {
    const float d =
        from_m + (to_m - from_m) * static_cast<float>(i) / static_cast<float>(steps - 1);
    const float cf = with_reflex && d < 0.3f ? 1.0f - d / 0.3f : 0.0f;
    zone.update(d, cf);
  }
  zone.reset_episode();
}

TEST(AvoidanceMicrozone, NaiveZoneDoesNotTurn) {
  AvoidanceMicrozone zone;
  for (float d : {0.05f, 0.2f, 0.35f, 0.6f, 3.0f}) EXPECT_EQ(zone.update(d, 0.0f), 0.0f) << d;
}

TEST(AvoidanceMicrozone, AfterApproachesWithTheReflexItTurnsBeforeTheReflexZone) {
  AvoidanceMicrozone zone;
  for (int trial = 0; trial < 5; ++trial) approach(zone, 0.6f, 0.12f, 3000);
  AvoidanceMicrozone probe = zone;
  const float at_32cm = probe.update(0.32f, 0.0f);  // outside the reflex's 30 cm
  probe = zone;
  const float at_20cm = probe.update(0.20f, 0.0f);
  probe = zone;
  const float at_70cm = probe.update(0.70f, 0.0f);
  EXPECT_GT(at_32cm, 0.05f);    // the turn now starts before the reflex would
  EXPECT_GT(at_20cm, at_32cm);  // and is strongest where the reflex was
  EXPECT_LT(at_70cm, 0.01f);    // far ranges never preceded a reflex turn
}

TEST(AvoidanceMicrozone, ApproachesWithoutAReflexTeachNothing) {
  AvoidanceMicrozone zone;
  for (int trial = 0; trial < 5; ++trial) approach(zone, 0.6f, 0.12f, 3000, /*with_reflex=*/false);
  EXPECT_EQ(zone.update(0.2f, 0.0f), 0.0f);
}

TEST(AvoidanceMicrozone, TheLearntTurnExtinguishesWhenTheReflexNoLongerFollows) {
  AvoidanceMicrozone zone;
  for (int trial = 0; trial < 5; ++trial) approach(zone, 0.6f, 0.12f, 3000);
  AvoidanceMicrozone probe = zone;
  const float learnt = probe.update(0.25f, 0.0f);
  for (int i = 0; i < 20000; ++i) zone.update(0.25f, 0.0f);
  EXPECT_LT(zone.update(0.25f, 0.0f), 0.5f * learnt);
}

TEST(AvoidanceMicrozone, NothingInRangeGivesNoTurnAndNoLearning) {
  AvoidanceMicrozone zone;
  for (int trial = 0; trial < 5; ++trial) approach(zone, 0.6f, 0.12f, 3000);
  const auto weights = zone.state().weight;
  for (float nothing : {4.0f, -1.0f, 10.0f}) EXPECT_EQ(zone.update(nothing, 1.0f), 0.0f);
  // A reflex without a reading (it cannot happen, but a bad call must not learn junk)
  // only decays the eligibility; the weights of cells active long ago barely move.
  for (int k = 0; k < kRangeCellCount; ++k) EXPECT_NEAR(zone.state().weight[k], weights[k], 1e-6f);
}

}  // namespace
}  // namespace flocke
