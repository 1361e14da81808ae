// The actor decoding: rate deviations from each output neuron's own slow mean.
#include "core/motor_decoder.h"

#include <gtest/gtest.h>

#include <array>

namespace flocke {
namespace {

TEST(MotorDecoder, SilentOrSteadilyFiringNetworkCommandsNothing) {
  for (float spikes : {0.0f, 1.0f, 3.0f}) {
    MotorDecoder decoder;
    std::array<float, kMotorCount> counts{};
    counts.fill(spikes);
    JointArray actor{};
    for (int step = 0; step < 20000; ++step) decoder.decode(counts.data(), 3, actor);
    for (float a : actor) EXPECT_NEAR(a, 0.0f, 1e-3f) << "spikes " << spikes;
  }
}

TEST(MotorDecoder, FiringAboveItsMeanPushesAndBelowPulls) {
  MotorDecoder decoder;
  std::array<float, kMotorCount> counts{};
  counts.fill(1.0f);
  JointArray actor{};
  for (int step = 0; step < 20000; ++step) decoder.decode(counts.data(), 3, actor);
  counts[0] = 3.0f;  // actuator 0 fires at its maximum
  counts[1] = 0.0f;  // actuator 1 falls silent
  for (int step = 0; step < 20; ++step) decoder.decode(counts.data(), 3, actor);
  EXPECT_GT(actor[0], 0.5f);
  EXPECT_LT(actor[1], -0.3f);
  EXPECT_NEAR(actor[2], 0.0f, 1e-3f);
  for (float a : actor) {
    EXPECT_LE(a, 1.0f);
    EXPECT_GE(a, -1.0f);
  }
}

}  // namespace
}  // namespace flocke
