// What changed between two saved states of one brain: the weights by synapse group
// (source -> target population) and by target population, the cerebellum's parallel-fibre
// weights, and the counters and gate. The registry stores versions; this reads them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/topology.h"
#include "proto/brain_state.pb.h"

namespace flocke {

struct WeightChange {
  std::uint64_t weights = 0;  // in the group
  std::uint64_t changed = 0;  // that differ between the two states
  double mean_abs_delta = 0;  // over the changed ones
  double max_abs_delta = 0;
};

struct SynapseGroupChange {
  Population from = Population::kMossyFibre;
  Population to = Population::kMossyFibre;
  WeightChange change;
};

struct ScalarChange {
  double from = 0;
  double to = 0;
  double delta() const { return to - from; }
};

struct BrainDiff {
  std::vector<SynapseGroupChange> synapse_groups;  // every group that has synapses
  std::vector<SynapseGroupChange> populations;     // incoming weights by target (from = to)
  WeightChange parallel_fibres;                    // cerebellum.pf_weight
  // The motor readout: imitation (readout.weight) and reward learning (readout.reward_weight);
  // empty (0 weights) when either state predates it.
  WeightChange readout_imitation, readout_reward;
  ScalarChange total_steps, session_count;
  ScalarChange competence, cpg_weight;
};

// Throws Error(kInvalidArgument) when the states are of different topologies or lack the
// topology tensors.
BrainDiff diff_brain_states(const proto::BrainState& from, const proto::BrainState& to);

}  // namespace flocke
