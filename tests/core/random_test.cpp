// The brain's generator: reproducible from a seed and from a saved state, and its
// approximate normal has the moments noise injection relies on.
#include "core/random.h"

#include <gtest/gtest.h>

#include <cmath>

namespace flocke {
namespace {

TEST(Random, SameSeedSameSequenceOtherSeedOther) {
  Random a(42), b(42), c(43);
  int differing = 0;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differing += x != c.next_u64();
  }
  EXPECT_GT(differing, 95);
}

TEST(Random, RestoredStateContinuesTheSequence) {
  Random a(7);
  for (int i = 0; i < 10; ++i) a.next_u64();
  Random b(999);
  b.set_state(a.state());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
}

TEST(Random, NormalHasZeroMeanAndUnitVariance) {
  Random r(3);
  double sum = 0, sum_sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sum_sq / n - mean * mean, 1.0, 0.02);
}

TEST(Random, UniformAndBelowStayInRange) {
  Random r(5);
  for (int i = 0; i < 10000; ++i) {
    const float u = r.uniform();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    ASSERT_LT(r.below(7), 7u);
  }
}

}  // namespace
}  // namespace flocke
