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

// The extras every writer of frames adds: the reset, the position where a simulator knows
// it, and the spike bits only while somebody watches (cleared, not stale, after).
TEST(StepFrame, CarriesTheExtrasItIsGivenAndClearsTheSpikesWhenNobodyWatches) {
  Brain brain(BrainConfig{});
  SyntheticBody body(2);
  MotorCommand command;
  brain.step(body.sensors(), command);
  proto::Frame frame;
  StepExtras extras;
  extras.episode_reset = true;
  extras.has_position = true;
  extras.x_m = 1.5f;
  extras.y_m = -2.0f;
  extras.with_spikes = true;
  fill_step_frame(7, 0.035, body.sensors(), command, brain, extras, frame);
  EXPECT_EQ(frame.sequence(), 7u);
  EXPECT_TRUE(frame.episode_reset());
  EXPECT_EQ(frame.x_m(), 1.5f);
  EXPECT_EQ(frame.y_m(), -2.0f);
  EXPECT_EQ(frame.spikes().size(), (brain.network().step_spike_count().size() + 7) / 8);
  EXPECT_EQ(frame.competence(), brain.report().competence);
  fill_step_frame(8, 0.04, body.sensors(), command, brain, StepExtras{}, frame);
  EXPECT_TRUE(frame.spikes().empty());
  EXPECT_FALSE(frame.episode_reset());
}

}  // namespace
}  // namespace flocke
