// Frame.spikes: the live view's compact spike summary, one bit a neuron.
#include "core/telemetry_frame.h"

#include <gtest/gtest.h>

#include <string>

#include "core/synthetic_body.h"

namespace flocke {
namespace {

TEST(SpikeBits, MarkExactlyTheNeuronsThatSpikedInTheStep) {
  BrainConfig config;
  config.preset = "freenove-560";
  Brain brain(config);
  SyntheticBody body(3);
  MotorCommand command;
  std::string bits;
  int steps_with_spikes = 0;
  for (int step = 0; step < 200; ++step) {
    brain.step(body.sensors(), command);
    body.apply(command);
    const Eigen::ArrayXf& counts = brain.network().step_spike_count();
    fill_spike_bits(counts, bits);
    ASSERT_EQ(bits.size(), 70u) << "560 neurons, 8 a byte";
    int fired = 0;
    for (Eigen::Index i = 0; i < counts.size(); ++i) {
      const bool bit =
          (static_cast<unsigned char>(bits[static_cast<std::size_t>(i / 8)]) >> (i % 8)) & 1u;
      ASSERT_EQ(bit, counts[i] > 0.0f) << "neuron " << i << " at step " << step;
      fired += bit;
    }
    steps_with_spikes += fired > 0;
  }
  EXPECT_GT(steps_with_spikes, 100) << "a network that fires, so the bits were exercised";
}

TEST(SpikeBits, AStepWithoutSpikesIsAllZeroBytesOfTheSameSize) {
  std::string bits = "left over from a bigger network";
  fill_spike_bits(Eigen::ArrayXf::Zero(1376), bits);
  EXPECT_EQ(bits, std::string(172, '\0'));
}

}  // namespace
}  // namespace flocke
