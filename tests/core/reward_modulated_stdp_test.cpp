// R-STDP signs (decision 2): pre-before-post with M > 0 potentiates, post-before-pre
// depresses, M < 0 reverses both, and protected synapses never change.
#include "core/reward_modulated_stdp.h"

#include <gtest/gtest.h>

#include "network_fixtures.h"

namespace flocke {
namespace {

// Two excitatory motor-hidden neurons wired both ways (0 -> 1 and 1 -> 0), plus a
// protected mossy fibre -> granule synapse.
SpikingNetwork pair_network() {
  TopologyPreset preset = testing::empty_preset();
  auto& mh = preset.populations[static_cast<int>(Population::kMotorHidden)];
  mh.size = 2;
  mh.excitatory_fraction = 1.0f;
  preset.populations[static_cast<int>(Population::kMossyFibre)].size = 1;
  preset.populations[static_cast<int>(Population::kGranule)].size = 1;
  preset.projections = {
      {Population::kMotorHidden, Population::kMotorHidden, WiringRule::kPairProbability, 1.0f, 0.5f,
       0.5f},
      {Population::kMossyFibre, Population::kGranule, WiringRule::kFixedFanIn, 1.0f, 1.5f, 1.5f},
  };
  Random random(1);
  return SpikingNetwork(build_topology(preset, random));
}

struct PairWeights {
  float forward;   // neuron A -> neuron B
  float backward;  // B -> A
  float protected_weight;
};

// Makes `first` spike, then `second` three substeps later, then applies R-STDP with
// reward `modulation` (no prediction error).
PairWeights weights_after_pairing(bool a_first, float modulation) {
  SpikingNetwork network = pair_network();
  const int a = network.topology().range(Population::kMotorHidden).begin;
  const int b = a + 1;
  const int mf = network.topology().range(Population::kMossyFibre).begin;
  const int grc = network.topology().range(Population::kGranule).begin;
  const int first = a_first ? a : b, second = a_first ? b : a;
  Random random(2);
  auto pulse = [&](int neuron) {
    network.external_current().setZero();
    network.external_current()[neuron] = 20.0f;
    network.external_current()[mf] = 20.0f;   // the protected pair fires too,
    network.external_current()[grc] = 20.0f;  // so it would have eligibility
    network.substep(0.0f, random);
    EXPECT_GT(network.state().spiked[neuron], 0.0f);
    network.external_current().setZero();
  };
  pulse(first);
  network.substep(0.0f, random);
  network.substep(0.0f, random);
  pulse(second);
  apply_rstdp(network, modulation, 0.0f, 0.3f, RStdpConfig{});

  const auto& rows = network.topology().synapses;
  PairWeights w{};
  for (int pre : {a, b, mf}) {
    for (auto s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      if (pre == a && static_cast<int>(rows.post[s]) == b) w.forward = network.weights()[s];
      if (pre == b && static_cast<int>(rows.post[s]) == a) w.backward = network.weights()[s];
      if (pre == mf) w.protected_weight = network.weights()[s];
    }
  }
  return w;
}

TEST(RStdp, PreBeforePostWithPositiveModulationPotentiates) {
  const PairWeights w = weights_after_pairing(true, 1.0f);
  EXPECT_GT(w.forward, 0.5f);
}

TEST(RStdp, PostBeforePreWithPositiveModulationDepresses) {
  const PairWeights w = weights_after_pairing(true, 1.0f);
  EXPECT_LT(w.backward, 0.5f);  // for B -> A, A fired first: post before pre
  const PairWeights v = weights_after_pairing(false, 1.0f);
  EXPECT_LT(v.forward, 0.5f);
  EXPECT_GT(v.backward, 0.5f);
}

TEST(RStdp, NegativeModulationReversesBothSigns) {
  const PairWeights w = weights_after_pairing(true, -1.0f);
  EXPECT_LT(w.forward, 0.5f);
  EXPECT_GT(w.backward, 0.5f);
}

TEST(RStdp, ProtectedSynapsesNeverChange) {
  for (float m : {1.0f, -1.0f, 5.0f}) {
    EXPECT_FLOAT_EQ(weights_after_pairing(true, m).protected_weight, 1.5f);
  }
  SpikingNetwork network = pair_network();
  EXPECT_EQ(network.plastic_synapses().size(), 2u);  // only the MH pair
}

TEST(RStdp, ModulationBlendsPredictionErrorAboveThreshold) {
  const RStdpConfig config;
  EXPECT_FLOAT_EQ(rstdp_modulation(2.0f, 0.01f, config), 2.0f);
  EXPECT_FLOAT_EQ(rstdp_modulation(2.0f, 0.5f, config), 0.1f * 2.0f - 0.9f * 0.5f);
}

TEST(RStdp, WeightsStayOnTheirSideOfZeroAndStepsAreBounded) {
  SpikingNetwork network = pair_network();
  network.mutable_state().eligibility.setConstant(100.0f);
  const float before = network.weights()[network.plastic_synapses()[0]];
  apply_rstdp(network, 1000.0f, 0.0f, 0.9f, RStdpConfig{});
  const float after = network.weights()[network.plastic_synapses()[0]];
  EXPECT_NEAR(after - before, 0.05f, 1e-6f);
  for (int i = 0; i < 50; ++i) {
    network.mutable_state().eligibility.setConstant(-100.0f);
    apply_rstdp(network, 1000.0f, 0.0f, 0.9f, RStdpConfig{});
  }
  EXPECT_EQ(network.weights()[network.plastic_synapses()[0]], 0.0f);
}

TEST(RStdp, EligibilityDecaysAfterEachUpdate) {
  SpikingNetwork network = pair_network();
  network.mutable_state().eligibility.setConstant(1.0f);
  apply_rstdp(network, 0.0f, 0.0f, 0.0f, RStdpConfig{});  // skipped, still decays
  EXPECT_FLOAT_EQ(network.state().eligibility[0], 0.3f);
}

}  // namespace
}  // namespace flocke
