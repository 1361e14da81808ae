// Izhikevich firing classes (Izhikevich 2003, constant input), spike delivery and the
// network's bookkeeping.
#include "core/spiking_network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "network_fixtures.h"

namespace flocke {
namespace {

using testing::single_neuron;

// Spike times (ms) of one neuron under a constant input (pre-scale units; x10 inside).
std::vector<int> spike_times(const IzhikevichParams& params, float current, int duration_ms) {
  SpikingNetwork network(single_neuron(params));
  network.external_current()[0] = current;
  Random random(1);
  std::vector<int> times;
  for (int t = 0; t < duration_ms; ++t) {
    network.substep(0.0f, random);
    if (network.state().spiked[0] > 0.0f) times.push_back(t);
  }
  return times;
}

std::vector<int> intervals(const std::vector<int>& times) {
  std::vector<int> isi;
  for (std::size_t i = 1; i < times.size(); ++i) isi.push_back(times[i] - times[i - 1]);
  return isi;
}

TEST(Izhikevich, RegularSpikingFiresTonicallyWithAdaptation) {
  const auto isi = intervals(spike_times(kRegularSpiking, 1.0f, 500));
  ASSERT_GE(isi.size(), 6u);
  EXPECT_LT(isi.front(), isi.back());  // spike-frequency adaptation
  for (int x : isi) EXPECT_GT(x, 10);  // single spikes, no bursts
  // Adapted steady state: the last intervals are equal within 2 ms.
  const auto [lo, hi] = std::minmax_element(isi.end() - 4, isi.end());
  EXPECT_LE(*hi - *lo, 2);
}

TEST(Izhikevich, IntrinsicallyBurstingStartsWithABurstThenFiresTonically) {
  const auto isi = intervals(spike_times(kIntrinsicallyBursting, 1.0f, 500));
  ASSERT_GE(isi.size(), 6u);
  std::size_t burst = 0;  // leading short intervals: the initial burst
  while (burst < isi.size() && isi[burst] < 12) ++burst;
  EXPECT_GE(burst, 1u);
  EXPECT_LE(burst, 4u);
  for (std::size_t i = burst; i < isi.size(); ++i) EXPECT_GT(isi[i], 20) << "interval " << i;
  const auto [lo, hi] = std::minmax_element(isi.end() - 5, isi.end());
  EXPECT_LE(*hi - *lo, 2);  // then regular single spikes
}

TEST(Izhikevich, ChatteringFiresRepeatedBursts) {
  const auto isi = intervals(spike_times(kChattering, 1.0f, 500));
  int bursts = 0, spikes_in_burst = 1, max_in_burst = 0;
  for (int x : isi) {
    if (x < 10) {
      ++spikes_in_burst;
    } else {
      EXPECT_GT(x, 30);  // a clear gap between bursts
      ++bursts;
      max_in_burst = std::max(max_in_burst, spikes_in_burst);
      EXPECT_GE(spikes_in_burst, 3);
      spikes_in_burst = 1;
    }
  }
  EXPECT_GE(bursts, 5);
  EXPECT_LE(max_in_burst, 8);
}

TEST(Izhikevich, FastSpikingFiresFastWithoutAdaptation) {
  const auto fs = spike_times(kFastSpiking, 1.0f, 500);
  const auto rs = spike_times(kRegularSpiking, 1.0f, 500);
  EXPECT_GT(fs.size(), 3 * rs.size());
  const auto isi = intervals(fs);
  const auto [lo, hi] = std::minmax_element(isi.begin() + 1, isi.end());
  EXPECT_LE(*hi - *lo, 3);
  EXPECT_LT(isi.back(), 15);  // above 60 Hz
}

TEST(Izhikevich, NoInputNoSpikes) {
  EXPECT_TRUE(spike_times(kRegularSpiking, 0.0f, 500).empty());
  EXPECT_TRUE(spike_times(kReboundBursting, 0.0f, 500).empty());
}

TEST(Izhikevich, NuclearNeuronReboundsAfterInhibitionIsReleased) {
  SpikingNetwork network(single_neuron(kReboundBursting));
  Random random(1);
  network.external_current()[0] = -1.5f;  // hyperpolarise for 200 ms
  int spikes_during = 0, spikes_after = 0;
  for (int t = 0; t < 200; ++t) {
    network.substep(0.0f, random);
    spikes_during += network.state().spiked[0] > 0.0f;
  }
  network.external_current()[0] = 0.0f;
  for (int t = 0; t < 50; ++t) {
    network.substep(0.0f, random);
    spikes_after += network.state().spiked[0] > 0.0f;
  }
  EXPECT_EQ(spikes_during, 0);
  EXPECT_GE(spikes_after, 1);
}

TEST(SpikingNetwork, SpikeIsDeliveredToItsTargetsOnTheNextSubstep) {
  TopologyPreset preset = testing::empty_preset();
  preset.populations[static_cast<int>(Population::kMotorHidden)].size = 2;
  preset.populations[static_cast<int>(Population::kMotorHidden)].excitatory_fraction = 1.0f;
  preset.projections = {{Population::kMotorHidden, Population::kMotorHidden,
                         WiringRule::kPairProbability, 1.0f, 1.0f, 1.0f}};
  Random random(3);
  SpikingNetwork network(build_topology(preset, random));
  ASSERT_EQ(network.topology().synapses.size(), 2u);
  network.external_current()[0] = 20.0f;  // a strong pulse: spikes within one substep
  network.substep(0.0f, random);
  ASSERT_GT(network.state().spiked[0], 0.0f);
  EXPECT_EQ(network.state().spiked[1], 0.0f);
  const float v_before = network.state().v[1];
  network.external_current()[0] = 0.0f;
  network.substep(0.0f, random);
  // Weight 1 -> 10 units of current: far above the rest-drift of an undriven neuron.
  EXPECT_GT(network.state().v[1], v_before + 5.0f);
}

TEST(SpikingNetwork, StepCountsSpikesOverItsSubsteps) {
  SpikingNetwork network(single_neuron(kFastSpiking));
  network.external_current()[0] = 1.0f;
  Random random(1);
  float total = 0.0f;
  for (int step = 0; step < 100; ++step) {
    network.run_step(0.0f, random);
    EXPECT_LE(network.step_spike_count()[0], 3.0f);
    total += network.step_spike_count()[0];
  }
  EXPECT_EQ(network.state().substep_count, 300u);
  EXPECT_GT(total, 20.0f);
}

// The arousal noise spreads the membrane potential of a sub-threshold neuron, more at
// high NE than at low, and not at all below the NE minimum.
TEST(SpikingNetwork, NoiseScalesWithNorepinephrine) {
  auto membrane_spread = [](float ne, std::uint64_t seed) {
    SpikingNetwork network(single_neuron(kRegularSpiking));
    network.external_current()[0] = 0.2f;  // sub-threshold alone
    Random random(seed);
    for (int t = 0; t < 1000; ++t) network.substep(ne, random);  // settle
    double sum = 0, sum_sq = 0;
    const int n = 2000;
    for (int t = 0; t < n; ++t) {
      network.substep(ne, random);
      sum += network.state().v[0];
      sum_sq += network.state().v[0] * network.state().v[0];
    }
    return sum_sq / n - (sum / n) * (sum / n);
  };
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    EXPECT_LT(membrane_spread(0.005f, seed), 1e-3) << seed;  // only the slow settling drift
    EXPECT_GT(membrane_spread(0.9f, seed), 2.0 * membrane_spread(0.2f, seed)) << seed;
  }
}

}  // namespace
}  // namespace flocke
