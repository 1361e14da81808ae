// The quantile table behind Random::normal.
#include "core/random.h"

#include <cmath>

namespace flocke {
namespace {

constexpr int kQuantileCount = 4096;

// Phi^-1 at the centres of 4,096 equal-probability bins, by bisection on erfc. Built once
// (a static table, no heap), then only read.
struct NormalQuantiles {
  std::array<float, kQuantileCount> value{};
  NormalQuantiles() {
    for (int k = 0; k < kQuantileCount; ++k) {
      const double p = (k + 0.5) / kQuantileCount;
      double lo = -8.0, hi = 8.0;
      for (int iteration = 0; iteration < 60; ++iteration) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      value[k] = static_cast<float>(0.5 * (lo + hi));
    }
  }
};

const NormalQuantiles kQuantiles;

}  // namespace

float Random::normal_quantile(std::uint64_t index) { return kQuantiles.value[index & (kQuantileCount - 1)]; }

}  // namespace flocke
