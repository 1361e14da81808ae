// The quantile table behind Random::normal.
#include "core/random.h"

#include <cmath>

namespace flocke {
namespace {

// Bisection on erfc for each bin centre; run once at start-up.
std::array<float, 4096> normal_quantiles() {
  std::array<float, 4096> value{};
  for (std::size_t k = 0; k < value.size(); ++k) {
    const double p = (static_cast<double>(k) + 0.5) / static_cast<double>(value.size());
    double lo = -8.0, hi = 8.0;
    for (int iteration = 0; iteration < 60; ++iteration) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
    }
    value[k] = static_cast<float>(0.5 * (lo + hi));
  }
  return value;
}

}  // namespace

const std::array<float, 4096> kNormalQuantiles = normal_quantiles();

}  // namespace flocke
