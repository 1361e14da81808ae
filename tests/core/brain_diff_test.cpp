// diff_brain_states: changed weights land in the right synapse group and population, and
// counters, gate and cerebellum deltas are reported.
#include "core/brain_diff.h"
#include "proto/error.h"

#include <gtest/gtest.h>

#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"

namespace flocke {
namespace {

proto::Tensor& tensor(proto::BrainState& s, const std::string& name) {
  for (auto& t : *s.mutable_tensors()) {
    if (t.name() == name) return t;
  }
  throw std::runtime_error("no tensor " + name);
}

const SynapseGroupChange* group(const BrainDiff& d, Population from, Population to) {
  for (const auto& g : d.synapse_groups) {
    if (g.from == from && g.to == to) return &g;
  }
  return nullptr;
}

TEST(BrainDiff, AChangedPlasticWeightIsCountedInItsGroupAndPopulation) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    BrainConfig config;
    config.seed = seed;
    Brain brain(config);
    const proto::BrainState before = save_brain_state(brain);
    proto::BrainState after = before;
    // Three plastic synapses (MH -> OUT or MH -> MH) change by known amounts.
    const auto& plastic = brain.network().plastic_synapses();
    auto& w = *tensor(after, "topology.weight").mutable_floats();
    const float deltas[3] = {0.1f, -0.3f, 0.2f};
    for (int k = 0; k < 3; ++k)
      w.Set(static_cast<int>(plastic[k]), w.Get(static_cast<int>(plastic[k])) + deltas[k]);
    const BrainDiff d = diff_brain_states(before, after);
    std::uint64_t changed = 0;
    double max = 0;
    for (const auto& g : d.synapse_groups) {
      changed += g.change.changed;
      max = std::max(max, g.change.max_abs_delta);
      if (g.change.changed) {
        EXPECT_EQ(g.from, Population::kMotorHidden) << "seed " << seed;
      }
    }
    EXPECT_EQ(changed, 3u) << "seed " << seed;
    EXPECT_NEAR(max, 0.3, 1e-5);
    const auto* fixed = group(d, Population::kMossyFibre, Population::kGranule);
    ASSERT_NE(fixed, nullptr);
    EXPECT_GT(fixed->change.weights, 0u);
    EXPECT_EQ(fixed->change.changed, 0u);
    std::uint64_t incoming = 0;
    for (const auto& p : d.populations) incoming += p.change.changed;
    EXPECT_EQ(incoming, 3u);
  }
}

TEST(BrainDiff, ReportsCountersGateAndCerebellumOfALearningSession) {
  Brain brain(BrainConfig{});
  const proto::BrainState before = save_brain_state(brain);
  SyntheticBody body(4);
  MotorCommand command;
  for (int i = 0; i < 3000; ++i) {
    brain.step(body.sensors(), command);
    body.apply(command);
  }
  const BrainDiff d = diff_brain_states(before, save_brain_state(brain));
  EXPECT_EQ(d.total_steps.delta(), 3000.0);
  EXPECT_GT(d.competence.delta(), 0.0);
  EXPECT_LT(d.cpg_weight.delta(), 0.0);
  EXPECT_GT(d.parallel_fibres.changed, 0u);
  EXPECT_GT(d.parallel_fibres.mean_abs_delta, 0.0);
  // The readout imitates the CPG from the first step.
  EXPECT_GT(d.readout_imitation.weights, 0u);
  EXPECT_GT(d.readout_imitation.changed, 0u);
}

TEST(BrainDiff, ReadoutChangesAreCountedAndAStateWithoutThemLeavesThemEmpty) {
  Brain brain(BrainConfig{});
  proto::BrainState before = save_brain_state(brain);
  proto::BrainState after = before;
  for (proto::Tensor& t : *after.mutable_tensors()) {
    if (t.name() == "readout.reward_weight") {
      t.set_floats(0, t.floats(0) + 0.25f);
      t.set_floats(1, t.floats(1) - 0.5f);
    }
  }
  const BrainDiff d = diff_brain_states(before, after);
  EXPECT_EQ(d.readout_reward.changed, 2u);
  EXPECT_NEAR(d.readout_reward.max_abs_delta, 0.5, 1e-6);
  EXPECT_NEAR(d.readout_reward.mean_abs_delta, 0.375, 1e-6);
  EXPECT_EQ(d.readout_imitation.changed, 0u);

  // A state saved before the readout existed: no readout figures, no error.
  auto* tensors = before.mutable_tensors();
  for (int i = tensors->size() - 1; i >= 0; --i) {
    if (tensors->Get(i).name().rfind("readout.", 0) == 0) tensors->DeleteSubrange(i, 1);
  }
  const BrainDiff old = diff_brain_states(before, after);
  EXPECT_EQ(old.readout_reward.weights, 0u);
  EXPECT_EQ(old.readout_imitation.weights, 0u);
}

TEST(BrainDiff, StatesOfDifferentTopologiesAreRefused) {
  BrainConfig small;
  small.preset = "freenove-232";
  BrainConfig other_seed;
  other_seed.seed = 9;
  const proto::BrainState a = save_brain_state(Brain(BrainConfig{}));
  EXPECT_THROW(diff_brain_states(a, save_brain_state(Brain(small))), Error);
  EXPECT_THROW(diff_brain_states(a, save_brain_state(Brain(other_seed))), Error);
}

}  // namespace
}  // namespace flocke
