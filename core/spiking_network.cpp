// Izhikevich network step in the reference's substep order (§1) with causal STDP traces.
#include "core/spiking_network.h"

#include <algorithm>

namespace flocke {

SpikingNetwork::SpikingNetwork(Topology topology, const SpikingNetworkConfig& config)
    : topology_(std::move(topology)), config_(config) {
  const int n = topology_.neuron_count;
  a_.resize(n);
  b_.resize(n);
  c_.resize(n);
  d_.resize(n);
  for (int p = 0; p < kPopulationCount; ++p) {
    const auto& params = topology_.preset.populations[p].params;
    const auto& range = topology_.ranges[p];
    a_.segment(range.begin, range.size).setConstant(params.a);
    b_.segment(range.begin, range.size).setConstant(params.b);
    c_.segment(range.begin, range.size).setConstant(params.c);
    d_.segment(range.begin, range.size).setConstant(params.d);
  }
  input_ = Eigen::ArrayXf::Zero(n);
  external_ = Eigen::ArrayXf::Zero(n);
  step_spike_count_ = Eigen::ArrayXf::Zero(n);
  spike_list_.resize(static_cast<std::size_t>(n));

  const auto& rows = topology_.synapses;
  for (int pre = 0; pre < n; ++pre) {
    if (topology_.is_protected(pre)) continue;
    for (std::uint32_t s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      if (topology_.is_protected(static_cast<int>(rows.post[s]))) continue;
      plastic_synapse_.push_back(s);
      plastic_pre_.push_back(static_cast<std::uint32_t>(pre));
      plastic_post_.push_back(rows.post[s]);
    }
  }
  reset_state();
}

void SpikingNetwork::reset_state() {
  const int n = topology_.neuron_count;
  // Izhikevich's standard start, v = -65, u = b v: below the unstable fixed point of
  // every cell type here, so an undriven neuron rests (v = c would keep a DCN cell firing).
  state_.v = Eigen::ArrayXf::Constant(n, -65.0f);
  state_.u = b_ * state_.v;
  state_.trace = Eigen::ArrayXf::Zero(n);
  state_.refractory = Eigen::ArrayXf::Zero(n);
  state_.spiked = Eigen::ArrayXf::Zero(n);
  state_.eligibility = Eigen::ArrayXf::Zero(static_cast<Eigen::Index>(plastic_synapse_.size()));
  state_.substep_count = 0;
  spike_list_size_ = 0;
}

void SpikingNetwork::state_restored() {
  spike_list_size_ = 0;
  for (int i = 0; i < topology_.neuron_count; ++i) {
    if (state_.spiked[i] > 0.0f) spike_list_[spike_list_size_++] = static_cast<std::uint32_t>(i);
  }
}

void SpikingNetwork::run_step(float norepinephrine, Random& random) {
  step_spike_count_.setZero();
  for (int k = 0; k < config_.substeps_per_step; ++k) substep(norepinephrine, random);
}

void SpikingNetwork::deliver_spikes() {
  input_.setZero();
  const auto& rows = topology_.synapses;
  const std::uint32_t* post = rows.post.data();
  const float* weight = rows.weight.data();
  for (std::size_t k = 0; k < spike_list_size_; ++k) {
    const std::uint32_t pre = spike_list_[k];
    for (std::uint32_t s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      input_[post[s]] += weight[s];
    }
  }
}

// Causal pair STDP: a post spike adds the (earlier) pre trace, a pre spike subtracts the
// post trace. Uses the traces before this substep's spikes, so simultaneous spikes cancel.
void SpikingNetwork::update_eligibility() {
  const float decay = config_.eligibility_decay;
  const float* spiked = state_.spiked.data();
  const float* trace = state_.trace.data();
  float* eligibility = state_.eligibility.data();
  const std::size_t count = plastic_synapse_.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t pre = plastic_pre_[k];
    const std::uint32_t post = plastic_post_[k];
    eligibility[k] = decay * eligibility[k] + spiked[post] * trace[pre] - spiked[pre] * trace[post];
  }
}

void SpikingNetwork::substep(float norepinephrine, Random& random) {
  auto& s = state_;
  const int n = topology_.neuron_count;

  deliver_spikes();  // 1. I = W^T spikes of the previous substep
  if (norepinephrine > config_.noise_min_ne) {  // 2. arousal noise
    const float sd = config_.noise_per_ne * norepinephrine;
    for (int i = 0; i < n; ++i) input_[i] += sd * random.normal();
  }
  // 4. external drive, then the x10 input scale of the reference.
  input_ = (input_ + external_) * kInputCurrentScale;

  // 5. Izhikevich with two half-steps of v (numerical stability), one of u. v is capped at
  // the peak between half-steps so a runaway half-step cannot reach infinity.
  s.v = (s.v + 0.5f * (0.04f * s.v.square() + 5.0f * s.v + 140.0f - s.u + input_)).min(kSpikePeakMv);
  s.v = (s.v + 0.5f * (0.04f * s.v.square() + 5.0f * s.v + 140.0f - s.u + input_)).min(kSpikePeakMv);
  s.u += a_ * (b_ * s.v - s.u);
  s.v = (s.refractory <= 0.0f).select(s.v, c_);  // 3. refractory neurons are held at c

  // Spike detection; the traces before this substep's spikes feed the eligibility.
  spike_list_size_ = 0;
  for (int i = 0; i < n; ++i) {
    const bool fired = s.v[i] >= kSpikePeakMv;
    s.spiked[i] = fired ? 1.0f : 0.0f;
    if (fired) spike_list_[spike_list_size_++] = static_cast<std::uint32_t>(i);
  }
  s.v = (s.spiked > 0.0f).select(c_, s.v);
  s.u += s.spiked * d_;
  // 6. one held substep after a spike.
  s.refractory = (s.spiked > 0.0f).select(1.0f, (s.refractory - 1.0f).max(0.0f));

  update_eligibility();  // 7.
  s.trace = config_.trace_decay * s.trace + s.spiked;
  step_spike_count_ += s.spiked;
  ++s.substep_count;
}

float SpikingNetwork::last_substep_firing_fraction() const {
  const int n = topology_.neuron_count;
  return n == 0 ? 0.0f : static_cast<float>(spike_list_size_) / static_cast<float>(n);
}

}  // namespace flocke
