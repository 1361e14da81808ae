// The spiking network: Izhikevich neurons per population, CSR synapses with
// event-driven spike delivery, NE noise, spike traces and causal eligibility traces for
// the plastic synapses. One run_step is K substeps of nominally 1 ms.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/random.h"
#include "core/topology.h"

namespace flocke {

struct SpikingNetworkConfig {
  int substeps_per_step = 3;        // K (reference trainer default)
  float trace_decay = 0.95f;        // per substep, pre and post traces alike
  float eligibility_decay = 0.95f;  // per substep
  float noise_per_ne = 0.1f;        // I += noise_per_ne * NE * N(0, 1)
  float noise_min_ne = 0.01f;       // no noise below this NE level
  // Traces and eligibilities below this are set to 0: decaying values would otherwise
  // turn into denormal floats, which cost x86 cores about 100 cycles per operation.
  float flush_below = 1e-12f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

// Everything of the network that changes while it runs (weights live in SynapseRows).
struct SpikingNetworkState {
  Eigen::ArrayXf v;            // membrane potential, mV
  Eigen::ArrayXf u;            // recovery variable
  Eigen::ArrayXf trace;        // spike trace x (pre = post)
  Eigen::ArrayXf refractory;   // held substeps left; the neuron integrates when <= 0
  Eigen::ArrayXf spiked;       // 1 where the neuron spiked in the last substep
  Eigen::ArrayXf eligibility;  // one per plastic synapse, in plastic-synapse order
  std::uint64_t substep_count = 0;
};

class SpikingNetwork {
 public:
  SpikingNetwork(Topology topology, const SpikingNetworkConfig& config = {});

  // Sets every neuron to rest (v = -65, u = b v), clears traces, spikes and eligibility.
  void reset_state();

  // Per-neuron input current (pre-scale units) that the next run_step adds every
  // substep: sensor coding, tonic drive, cerebellar drive. The caller writes it.
  Eigen::ArrayXf& external_current() { return external_; }

  // K substeps. Allocates nothing.
  void run_step(float norepinephrine, Random& random);
  // One substep (exposed for tests of single neurons).
  void substep(float norepinephrine, Random& random);

  // Spikes of each neuron over the last run_step.
  const Eigen::ArrayXf& step_spike_count() const { return step_spike_count_; }

  const Topology& topology() const { return topology_; }
  const SpikingNetworkConfig& config() const { return config_; }
  const SpikingNetworkState& state() const { return state_; }
  SpikingNetworkState& mutable_state() { return state_; }
  std::vector<float>& weights() { return topology_.synapses.weight; }
  const std::vector<float>& weights() const { return topology_.synapses.weight; }

  // Plastic synapses (neither end protected), as indices into the synapse arrays.
  const std::vector<std::uint32_t>& plastic_synapses() const { return plastic_synapse_; }
  const std::vector<std::uint32_t>& plastic_pre() const { return plastic_pre_; }
  const std::vector<std::uint32_t>& plastic_post() const { return plastic_post_; }
  // Each plastic synapse's weight bounds: [0, 1] from an excitatory source, [-1, 0] else.
  const std::vector<float>& plastic_weight_min() const { return plastic_weight_min_; }
  const std::vector<float>& plastic_weight_max() const { return plastic_weight_max_; }
  // When the plastic synapses are one contiguous run of the synapse arrays (true for
  // every preset: they are the motor-hidden rows), the index of its first synapse, else -1.
  long plastic_first_synapse() const { return plastic_first_synapse_; }

  // Rebuilds the spike list from state().spiked after the state was restored.
  void state_restored();

 private:
  void deliver_spikes();
  void update_eligibility();

  Topology topology_;
  SpikingNetworkConfig config_;
  SpikingNetworkState state_;

  // Per-neuron constants.
  Eigen::ArrayXf a_, b_, c_, d_;
  // Scratch, sized once.
  Eigen::ArrayXf input_, noise_, external_, step_spike_count_;
  std::vector<std::uint32_t> spike_list_;
  std::size_t spike_list_size_ = 0;

  std::vector<std::uint32_t> plastic_synapse_, plastic_pre_, plastic_post_;
  std::vector<float> plastic_weight_min_, plastic_weight_max_;
  long plastic_first_synapse_ = -1;
  // Plastic synapses by presynaptic neuron (a contiguous range of the plastic order) and
  // by postsynaptic neuron (an index list), for event-driven eligibility updates.
  std::vector<std::uint32_t> plastic_row_begin_;
  std::vector<std::uint32_t> plastic_column_begin_, plastic_column_;
};

}  // namespace flocke
