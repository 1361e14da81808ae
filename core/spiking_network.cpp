// Izhikevich network step in the reference's substep order (§1) with causal STDP traces.
#include "core/spiking_network.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {

// One substep of every neuron over plain arrays (restrict: they are distinct), which the
// compiler vectorises: Izhikevich with two half-steps of v (numerical stability) and one
// of u, v capped at the peak between half-steps so a runaway half-step cannot reach
// infinity, refractory neurons held at c, spike detection, reset, one held substep.
void izhikevich_pass(int n, float noise_sd, const float* __restrict input,
                     const float* __restrict noise, const float* __restrict external,
                     const float* __restrict a, const float* __restrict b,
                     const float* __restrict c, const float* __restrict d, float* __restrict v,
                     float* __restrict u, float* __restrict refractory, float* __restrict spiked) {
  for (int i = 0; i < n; ++i) {
    const float current = (input[i] + noise_sd * noise[i] + external[i]) * kInputCurrentScale;
    const float reset = c[i], held = refractory[i];
    float vi = v[i];
    float ui = u[i];
    vi = std::min(vi + 0.5f * (0.04f * vi * vi + 5.0f * vi + 140.0f - ui + current), kSpikePeakMv);
    vi = std::min(vi + 0.5f * (0.04f * vi * vi + 5.0f * vi + 140.0f - ui + current), kSpikePeakMv);
    ui += a[i] * (b[i] * vi - ui);
    vi = held > 0.0f ? reset : vi;
    const float fired = vi >= kSpikePeakMv ? 1.0f : 0.0f;
    spiked[i] = fired;
    v[i] = vi + fired * (reset - vi);
    u[i] = ui + fired * d[i];
    refractory[i] = fired + (1.0f - fired) * std::max(held - 1.0f, 0.0f);
  }
}

}  // namespace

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
  noise_ = Eigen::ArrayXf::Zero(n);
  external_ = Eigen::ArrayXf::Zero(n);
  step_spike_count_ = Eigen::ArrayXf::Zero(n);
  spike_list_.resize(static_cast<std::size_t>(n));

  const auto& rows = topology_.synapses;
  plastic_row_begin_.assign(static_cast<std::size_t>(n) + 1, 0);
  std::vector<std::uint32_t> incoming(static_cast<std::size_t>(n), 0);
  for (int pre = 0; pre < n; ++pre) {
    plastic_row_begin_[pre] = static_cast<std::uint32_t>(plastic_synapse_.size());
    if (topology_.is_protected(pre)) continue;
    for (std::uint32_t s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      if (topology_.is_protected(static_cast<int>(rows.post[s]))) continue;
      plastic_synapse_.push_back(s);
      plastic_pre_.push_back(static_cast<std::uint32_t>(pre));
      plastic_post_.push_back(rows.post[s]);
      ++incoming[rows.post[s]];
    }
  }
  plastic_row_begin_[n] = static_cast<std::uint32_t>(plastic_synapse_.size());
  for (std::uint32_t pre : plastic_pre_) {
    const bool excitatory = topology_.sign[pre] > 0.0f;
    plastic_weight_min_.push_back(excitatory ? 0.0f : -1.0f);
    plastic_weight_max_.push_back(excitatory ? 1.0f : 0.0f);
  }
  if (!plastic_synapse_.empty() &&
      plastic_synapse_.back() - plastic_synapse_.front() + 1 == plastic_synapse_.size()) {
    plastic_first_synapse_ = plastic_synapse_.front();
  }
  plastic_column_begin_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) plastic_column_begin_[i + 1] = plastic_column_begin_[i] + incoming[i];
  plastic_column_.resize(plastic_synapse_.size());
  std::vector<std::uint32_t> fill(plastic_column_begin_.begin(), plastic_column_begin_.end() - 1);
  for (std::uint32_t k = 0; k < plastic_synapse_.size(); ++k)
    plastic_column_[fill[plastic_post_[k]]++] = k;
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

// Causal pair STDP, event-driven: every eligibility decays, then a post spike adds the
// (earlier) pre trace and a pre spike subtracts the post trace. Uses the traces before
// this substep's spikes, so simultaneous spikes cancel.
void SpikingNetwork::update_eligibility() {
  float* eligibility = state_.eligibility.data();
  const float decay = config_.eligibility_decay, flush = config_.flush_below;
  const auto count = static_cast<std::size_t>(state_.eligibility.size());
  for (std::size_t k = 0; k < count; ++k) {
    const float decayed = decay * eligibility[k];
    eligibility[k] = std::abs(decayed) < flush ? 0.0f : decayed;
  }
  const float* trace = state_.trace.data();
  for (std::size_t j = 0; j < spike_list_size_; ++j) {
    const std::uint32_t neuron = spike_list_[j];
    for (std::uint32_t c = plastic_column_begin_[neuron]; c < plastic_column_begin_[neuron + 1];
         ++c) {
      const std::uint32_t k = plastic_column_[c];
      eligibility[k] += trace[plastic_pre_[k]];
    }
    for (std::uint32_t k = plastic_row_begin_[neuron]; k < plastic_row_begin_[neuron + 1]; ++k) {
      eligibility[k] -= trace[plastic_post_[k]];
    }
  }
}

void SpikingNetwork::substep(float norepinephrine, Random& random) {
  auto& s = state_;
  const int n = topology_.neuron_count;

  deliver_spikes();  // 1. I = W^T spikes of the previous substep
  // 2. arousal noise, one draw per neuron while NE is above its minimum
  const float noise_sd =
      norepinephrine > config_.noise_min_ne ? config_.noise_per_ne * norepinephrine : 0.0f;
  if (noise_sd > 0.0f) random.fill_normal(noise_.data(), static_cast<std::size_t>(n));

  // 3.-6. Izhikevich, refractory hold, spike detection and reset in one vectorised pass.
  izhikevich_pass(n, noise_sd, input_.data(), noise_.data(), external_.data(), a_.data(), b_.data(),
                  c_.data(), d_.data(), s.v.data(), s.u.data(), s.refractory.data(),
                  s.spiked.data());
  const float* spiked = s.spiked.data();
  spike_list_size_ = 0;
  for (int i = 0; i < n; ++i) {
    if (spiked[i] > 0.0f) spike_list_[spike_list_size_++] = static_cast<std::uint32_t>(i);
  }

  update_eligibility();  // 7. on the traces before this substep's spikes
  float* __restrict trace = s.trace.data();
  float* __restrict count = step_spike_count_.data();
  const float decay = config_.trace_decay, flush = config_.flush_below;
  for (int i = 0; i < n; ++i) {
    const float x = trace[i];
    const float product = decay * x;  // computed on both paths so the loop vectorises
    const float decayed = x < flush ? 0.0f : product;
    trace[i] = decayed + spiked[i];
    count[i] += spiked[i];
  }
  ++s.substep_count;
}

void SpikingNetworkConfig::validate() const {
  ConfigCheck("network")
      .at_least("substeps_per_step", substeps_per_step, 1)
      .in_range("trace_decay", trace_decay, 0, 1)
      .in_range("eligibility_decay", eligibility_decay, 0, 1)
      .finite_non_negative("noise_per_ne", noise_per_ne)
      .non_negative("noise_min_ne", noise_min_ne)
      .non_negative("flush_below", flush_below)
      .finite("flush_below", flush_below);
}

}  // namespace flocke
