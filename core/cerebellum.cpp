// The cerebellum's step: granule readout, Golgi control, one fused pass over each
// Purkinje cell's parallel fibres (apical input, eligibility, LTD/LTP), the Purkinje
// compartments, the DCN with rebound and the push-minus-pull correction.
#include "core/cerebellum.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/config_check.h"
#include "proto/error.h"

namespace flocke {

namespace {

float clampf(float x, float lo, float hi) { return std::min(std::max(x, lo), hi); }

// Decaying state reaches denormal floats after some 1,000 silent steps; arithmetic on
// them is up to ~100x slower on x86 (an update took 26 us instead of 4). Values this
// small carry no signal, so they are flushed to zero, portably and deterministically.
constexpr float kTiny = 1e-20f;
float flush(float x) { return std::fabs(x) < kTiny ? 0.0f : x; }

struct SynapsePass {
  float apical_input;
  float eligibility_sum;
};

// One Purkinje cell's parallel fibres [begin, end): A = g^T W with the old weights,
// E <- decay E + g, W <- clamp(W + dw E, 0, w_max). Weights and eligibility are
// contiguous, so four synapses go in one SIMD register (GCC vector extension: SSE on
// x86-64, NEON on aarch64; the compiler would not vectorise the gather loop itself).
// The four lanes fix the summation order whatever the memory alignment, so a restored
// state continues bit-identically. Eligibility is never negative, so its flush is a
// one-sided compare.
SynapsePass parallel_fibre_pass(const float* __restrict g, const std::uint32_t* __restrict granule,
                                float* __restrict w, float* __restrict e, std::uint32_t begin,
                                std::uint32_t end, float e_decay, float dw_per_e, float w_max) {
  using Float4 = float __attribute__((vector_size(16)));
  const Float4 zero = {0.0f, 0.0f, 0.0f, 0.0f};
  const Float4 decay = zero + e_decay, dw = zero + dw_per_e, top = zero + w_max,
               tiny = zero + kTiny;
  Float4 a = zero, sum = zero;
  std::uint32_t j = begin;
  for (; j + 4 <= end; j += 4) {
    const Float4 gl = {g[granule[j]], g[granule[j + 1]], g[granule[j + 2]], g[granule[j + 3]]};
    Float4 wl, el;
    std::memcpy(&wl, w + j, sizeof wl);
    std::memcpy(&el, e + j, sizeof el);
    a += gl * wl;
    el = decay * el + gl;
    el = el < tiny ? zero : el;
    wl = wl + dw * el;
    wl = wl < zero ? zero : wl;
    wl = wl > top ? top : wl;
    sum += el;
    std::memcpy(w + j, &wl, sizeof wl);
    std::memcpy(e + j, &el, sizeof el);
  }
  float a0 = a[0], s0 = sum[0];
  for (; j < end; ++j) {
    const float gj = g[granule[j]];
    a0 += gj * w[j];
    const float ej = flush(e_decay * e[j] + gj);
    e[j] = ej;
    w[j] = clampf(w[j] + dw_per_e * ej, 0.0f, w_max);
    s0 += ej;
  }
  return {(a0 + a[1]) + (a[2] + a[3]), (s0 + sum[1]) + (sum[2] + sum[3])};
}

}  // namespace

Cerebellum::Cerebellum(const CerebellumConfig& config, int granule_count, Random& random)
    : config_(config), granule_count_(granule_count) {
  if (granule_count <= 0) {
    throw Error(ErrorKind::kInvalidArgument,
                "the cerebellum needs granule cells (got " + std::to_string(granule_count) + ")");
  }
  const int n = granule_count;
  state_.granule_rate.assign(n, 0.0f);
  state_.granule_threshold = config.granule_threshold_base;

  // Mask and weights drawn PkC by PkC, granule cells in order, so a seed fixes both.
  const float w0 = 0.5f / std::sqrt(config.pf_probability * static_cast<float>(n));
  state_.synapse_begin.assign(kPurkinjeCount + 1, 0);
  state_.synapse_granule.reserve(static_cast<std::size_t>(n) * kPurkinjeCount);
  state_.weight.reserve(static_cast<std::size_t>(n) * kPurkinjeCount);
  for (int k = 0; k < kPurkinjeCount; ++k) {
    for (int i = 0; i < n; ++i) {
      if (!random.bernoulli(config.pf_probability)) continue;
      state_.synapse_granule.push_back(static_cast<std::uint32_t>(i));
      state_.weight.push_back(random.uniform(config.weight_spread_lo, config.weight_spread_hi) *
                              w0);
    }
    state_.synapse_begin[k + 1] = static_cast<std::uint32_t>(state_.weight.size());
  }
  state_.synapse_granule.shrink_to_fit();
  state_.weight.shrink_to_fit();
  state_.eligibility.assign(state_.weight.size(), 0.0f);
  state_.dcn.fill(config.dcn_tonic);
}

float Cerebellum::ramp() const {
  const float fade =
      config_.ramp_steps > 0
          ? std::min(1.0f, static_cast<float>(state_.step) / static_cast<float>(config_.ramp_steps))
          : 1.0f;
  return fade * config_.mix_end;
}

void Cerebellum::update(std::span<const float> granule_spike_counts, int substeps,
                        const ClimbingFibres& climbing_fibres, float dopamine, float upright) {
  const CerebellumConfig& c = config_;
  State& s = state_;
  assert(static_cast<int>(granule_spike_counts.size()) == granule_count_);
  assert(substeps > 0);
  if (s.step < std::numeric_limits<std::int32_t>::max()) ++s.step;

  // 1-2. Rate readout fused with the count of active cells for the Golgi controller.
  const int n = granule_count_;
  float* g = s.granule_rate.data();
  const float* counts = granule_spike_counts.data();
  const float decay = c.readout_decay;
  const float gain = (1.0f - c.readout_decay) / static_cast<float>(substeps);
  int active = 0;
  for (int i = 0; i < n; ++i) {
    const float gi = flush(decay * g[i] + gain * counts[i]);
    g[i] = gi;
    active += gi > c.active_rate;
  }
  const float f = static_cast<float>(active) / static_cast<float>(n);
  const float sparseness_error = f - c.target_sparseness;
  s.active_fraction = f;
  s.golgi_bias =
      clampf(s.golgi_bias + c.golgi_rate * sparseness_error, c.golgi_bias_min, c.golgi_bias_max);
  s.granule_threshold =
      std::max(c.granule_threshold_min,
               c.granule_threshold_base + sparseness_error + c.golgi_gain * s.golgi_bias);

  // Dopamine protects learnt patterns (less LTD) and consolidates them (more LTP).
  const float ltd_scale =
      c.ltd_rate * std::max(c.ltd_floor, 1.0f - c.da_ltd_suppression * dopamine);
  const float ltp_scale = c.ltp_rate * (1.0f + c.da_ltp_gain * dopamine);
  const float e_decay = c.eligibility_decay;
  const float w_max = c.weight_max;
  const std::uint32_t* begin = s.synapse_begin.data();
  const std::uint32_t* granule = s.synapse_granule.data();
  float* w = s.weight.data();
  float* e = s.eligibility.data();

  // Calcium depends only on the climbing fibre, so it is known before the synapse pass
  // and the pass can apply this step's plasticity while it reads the old weights.
  for (int k = 0; k < kPurkinjeCount; ++k) {
    const float cf = climbing_fibres[k];
    s.calcium[k] = flush(clampf(c.calcium_decay * s.calcium[k] +
                                    (cf > c.calcium_cf_threshold ? c.calcium_per_cf * cf : 0.0f),
                                0.0f, c.calcium_max));
  }
  for (int k = 0; k < kPurkinjeCount; ++k) {
    const float cf = climbing_fibres[k];
    const float ca = s.calcium[k];
    // The DCN reads the calcium of the push/pull pair (k ^ 1 is the partner), so graded
    // calcium shapes learning (LTD) per cell but inhibits both nuclei of a pair alike.
    // Read per cell, a sustained one-sided CF became a large correction of the opposite
    // sign at once (0.9 push / 0.1 pull -> about -0.4 on the front yaw joints in the wall
    // scene), which stopped the robot turning away; the reference's binary calcium was
    // equal for both cells of an obstacle CF and so cancelled.
    const float pair_calcium = 0.5f * (ca + s.calcium[k ^ 1]);
    const float ltd_k = ltd_scale * ca;
    const float ltp_k = ca < c.ltp_calcium_max ? ltp_scale : 0.0f;
    const float dw_per_e = ltp_k - ltd_k;

    const SynapsePass pass =
        parallel_fibre_pass(g, granule, w, e, begin[k], begin[k + 1], e_decay, dw_per_e, w_max);
    const float apical_input = pass.apical_input;
    const float eligibility_sum = pass.eligibility_sum;
    s.apical_input[k] = apical_input;
    s.ltd[k] = ltd_k * eligibility_sum;
    s.ltp[k] = ltp_k * eligibility_sum;

    // Purkinje compartments: slow PF apical dendrite, fast CF basal dendrite, soma.
    const float v_ap = flush(s.v_apical[k] + (apical_input - s.v_apical[k]) / c.tau_apical);
    const float v_b = flush(s.v_basal[k] + (cf - s.v_basal[k]) / c.tau_basal);
    float v_s = flush(s.v_soma[k] +
                      (c.apical_to_soma * v_ap + c.basal_to_soma * v_b - s.v_soma[k]) / c.tau_soma);
    if (s.refractory[k] > 0) {
      v_s = 0.0f;
      --s.refractory[k];
    }
    const bool spike = v_s >= c.spike_threshold;
    if (spike) {
      v_s = 0.0f;
      s.refractory[k] = c.refractory_steps;
    }
    s.v_apical[k] = v_ap;
    s.v_basal[k] = v_b;
    s.v_soma[k] = v_s;
    s.simple_spike[k] = spike ? 1 : 0;
    const float act =
        flush(c.activity_decay * s.activity[k] + (spike ? 1.0f - c.activity_decay : 0.0f));
    s.activity[k] = act;

    // DCN reads the graded compartment state; a fall in inhibition drives the rebound.
    const float p = clampf(c.p_apical_weight * std::fabs(v_ap) + c.p_calcium_weight * pair_calcium +
                               c.p_activity_weight * act,
                           0.0f, c.p_max) /
                    c.p_max;
    const float b = flush(c.rebound_decay * s.rebound[k] + clampf(s.inhibition[k] - p, 0.0f, 1.0f));
    s.inhibition[k] = p;
    s.rebound[k] = b;
    s.dcn[k] =
        clampf(c.dcn_tonic - c.dcn_inhibition * p + c.rebound_gain * b, c.dcn_min, c.dcn_max);
  }

  // Push minus pull, faded in by the ramp and withheld while the body tips over.
  const float scale = ramp() * clampf(upright, 0.0f, 1.0f);
  const float limit = c.mix_end > 0.4f ? 1.0f : 0.5f;
  float abs_sum = 0.0f;
  for (int a = 0; a < kMotorCount; ++a) {
    const float corr = clampf((s.dcn[push_index(a)] - s.dcn[pull_index(a)]) * scale, -limit, limit);
    s.correction[a] = corr;
    abs_sum += std::fabs(corr);
  }
  s.mean_abs_correction = abs_sum / static_cast<float>(kMotorCount);
}

void Cerebellum::reset_episode() {
  State& s = state_;
  std::fill(s.eligibility.begin(), s.eligibility.end(), 0.0f);
  // Relax g half-way towards a level just above the activity threshold instead of
  // zeroing it, so the Golgi controller does not overshoot after every reset.
  const float relax = 0.5f * config_.reset_rate_level;
  for (float& gi : s.granule_rate) gi = 0.5f * gi + relax;
  s.apical_input.fill(0.0f);
  s.v_apical.fill(0.0f);
  s.v_basal.fill(0.0f);
  s.calcium.fill(0.0f);
  s.v_soma.fill(0.0f);
  s.refractory.fill(0);
  s.simple_spike.fill(0);
  s.activity.fill(0.0f);
  s.inhibition.fill(0.0f);
  s.rebound.fill(0.0f);
  s.dcn.fill(config_.dcn_tonic);
  s.ltd.fill(0.0f);
  s.ltp.fill(0.0f);
  s.correction.fill(0.0f);
  s.mean_abs_correction = 0.0f;
}

// The parts are named as BrainState names them (brain_state.cpp), so a refused brain file
// says which tensor is wrong.
std::string_view Cerebellum::state_misfit(const State& state) const {
  const std::size_t n = static_cast<std::size_t>(granule_count_);
  if (state.granule_rate.size() != n) return "cerebellum.granule_rate has the wrong size";
  if (state.synapse_begin.size() != kPurkinjeCount + 1 || state.synapse_begin[0] != 0) {
    return "cerebellum.synapse_begin is misshapen";
  }
  const std::size_t synapses = state.synapse_granule.size();
  if (state.weight.size() != synapses) {
    return "cerebellum.pf_weight does not match cerebellum.synapse_granule";
  }
  if (state.eligibility.size() != synapses) {
    return "cerebellum.pf_eligibility does not match cerebellum.synapse_granule";
  }
  if (state.synapse_begin[kPurkinjeCount] != synapses) {
    return "cerebellum.synapse_begin does not end at the synapse count";
  }
  for (int k = 0; k < kPurkinjeCount; ++k) {
    const std::uint32_t b = state.synapse_begin[k], e = state.synapse_begin[k + 1];
    if (e < b) return "cerebellum.synapse_begin is not ordered";
    for (std::uint32_t j = b; j < e; ++j) {
      if (state.synapse_granule[j] >= n) return "cerebellum.synapse_granule names no granule cell";
      if (j > b && state.synapse_granule[j] <= state.synapse_granule[j - 1]) {
        return "cerebellum.synapse_granule is not ordered";
      }
    }
  }
  for (float x : state.weight) {
    if (!(x >= 0.0f && x <= config_.weight_max)) return "cerebellum.pf_weight is out of range";
  }
  for (std::int32_t r : state.refractory) {
    if (r < 0 || r > config_.refractory_steps) return "cerebellum.refractory is out of range";
  }
  if (state.step < 0) return "cerebellum.step is negative";
  return {};
}

void CerebellumConfig::validate() const {
  ConfigCheck check("cerebellum");
  check.in_range("readout_decay", readout_decay, 0, 1)
      .non_negative("active_rate", active_rate)
      .in_range("target_sparseness", target_sparseness, 0, 1)
      .in_range("golgi_rate", golgi_rate, 0, 1)
      .finite("golgi_bias_min", golgi_bias_min)
      .finite("golgi_bias_max", golgi_bias_max)
      .not_above("golgi_bias_min", golgi_bias_min, "golgi_bias_max", golgi_bias_max)
      .finite_non_negative("golgi_gain", golgi_gain)
      .finite("granule_threshold_base", granule_threshold_base)
      .finite("granule_threshold_min", granule_threshold_min);
  check.in_range("pf_probability", pf_probability, 0, 1)
      .non_negative("weight_spread_lo", weight_spread_lo)
      .finite("weight_spread_hi", weight_spread_hi)
      .not_above("weight_spread_lo", weight_spread_lo, "weight_spread_hi", weight_spread_hi)
      .positive("weight_max", weight_max)
      .finite("weight_max", weight_max)
      .in_range("eligibility_decay", eligibility_decay, 0, 1)
      .finite_non_negative("reset_rate_level", reset_rate_level);
  // Explicit Euler steps of one control step: below 1 they overshoot, below 0.5 diverge.
  check.not_below("tau_apical", tau_apical, 1)
      .not_below("tau_basal", tau_basal, 1)
      .not_below("tau_soma", tau_soma, 1)
      .finite_non_negative("apical_to_soma", apical_to_soma)
      .finite_non_negative("basal_to_soma", basal_to_soma)
      .positive("spike_threshold", spike_threshold)
      .at_least("refractory_steps", refractory_steps, 0)
      .in_range("activity_decay", activity_decay, 0, 1)
      .in_range("calcium_decay", calcium_decay, 0, 1)
      .finite_non_negative("calcium_per_cf", calcium_per_cf)
      .non_negative("calcium_cf_threshold", calcium_cf_threshold)
      .non_negative("calcium_max", calcium_max)
      .finite("calcium_max", calcium_max);
  check.in_range("ltd_rate", ltd_rate, 0, 1)
      .in_range("ltp_rate", ltp_rate, 0, 1)
      .finite_non_negative("da_ltd_suppression", da_ltd_suppression)
      .in_range("ltd_floor", ltd_floor, 0, 1)
      .finite_non_negative("da_ltp_gain", da_ltp_gain)
      .non_negative("ltp_calcium_max", ltp_calcium_max);
  check.finite_non_negative("p_apical_weight", p_apical_weight)
      .finite_non_negative("p_calcium_weight", p_calcium_weight)
      .finite_non_negative("p_activity_weight", p_activity_weight)
      .positive("p_max", p_max)
      .finite("p_max", p_max)
      .in_range("rebound_decay", rebound_decay, 0, 1)
      .finite_non_negative("rebound_gain", rebound_gain)
      .finite("dcn_tonic", dcn_tonic)
      .finite_non_negative("dcn_inhibition", dcn_inhibition)
      .finite("dcn_min", dcn_min)
      .finite("dcn_max", dcn_max)
      .not_above("dcn_min", dcn_min, "dcn_max", dcn_max);
  check.at_least("ramp_steps", ramp_steps, 0).finite_non_negative("mix_end", mix_end);
}

}  // namespace flocke
