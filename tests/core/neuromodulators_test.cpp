// Neuromodulator levels follow valence and arousal.
#include "core/neuromodulators.h"

#include <gtest/gtest.h>

namespace flocke {
namespace {

TEST(Neuromodulators, RewardRaisesDopamineAndSurpriseRaisesNorepinephrine) {
  Neuromodulators good, bad;
  for (int i = 0; i < 200; ++i) {
    good.update(5.0f, 0.0f);
    bad.update(-5.0f, 1.0f);
  }
  EXPECT_GT(good.state().dopamine, 0.5f);
  EXPECT_LT(bad.state().dopamine, 0.15f);
  EXPECT_GT(bad.state().norepinephrine, 0.6f);
  EXPECT_LT(good.state().norepinephrine, 0.25f);
}

}  // namespace
}  // namespace flocke
