// The cerebellum (reference §3, decision 3): a granule-cell rate readout of the SNN,
// Golgi sparseness control, sparse plastic parallel-fibre -> Purkinje weights, two-
// compartment Purkinje cells with graded climbing-fibre calcium, and deep cerebellar
// nuclei with post-inhibitory rebound that give an additive motor correction.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "core/body_conventions.h"
#include "core/random.h"

namespace flocke {

// One Purkinje cell and one DCN cell per direction of each actuator:
// index 2j pushes actuator j (correction +), index 2j + 1 pulls it (correction -).
inline constexpr int kPurkinjeCount = 2 * kMotorCount;
constexpr int push_index(int actuator) { return 2 * actuator; }
constexpr int pull_index(int actuator) { return 2 * actuator + 1; }

using PurkinjeArray = std::array<float, kPurkinjeCount>;
// Climbing-fibre strength per Purkinje cell, 0 (silent) to 1 (maximal error).
using ClimbingFibres = PurkinjeArray;

struct CerebellumConfig {
  // Granule readout and Golgi sparseness control.
  float readout_decay = 0.92f;      // g <- decay g + (1 - decay) rate
  float active_rate = 0.01f;        // a granule cell counts as active above this g
  float target_sparseness = 0.03f;  // wanted active fraction
  float golgi_rate = 0.01f;         // integral rate of the bias B
  float golgi_bias_min = -0.5f;
  float golgi_bias_max = 2.0f;
  float golgi_gain = 0.5f;  // threshold = base + (f - target) + gain B
  float granule_threshold_base = 0.5f;
  float granule_threshold_min = 0.1f;

  // Parallel fibres.
  float pf_probability = 0.4f;    // PF -> PkC connection probability
  float weight_spread_lo = 0.5f;  // initial w ~ U(lo, hi) * w0, w0 = 0.5 / sqrt(p n)
  float weight_spread_hi = 1.5f;
  float weight_max = 2.0f;
  float eligibility_decay = 0.95f;
  float reset_rate_level = 0.015f;  // episode reset: g <- (g + level) / 2

  // Purkinje compartments (time constants in control steps).
  float tau_apical = 80.0f;
  float tau_basal = 5.0f;
  float tau_soma = 15.0f;
  float apical_to_soma = 0.8f;
  float basal_to_soma = 0.3f;
  float spike_threshold = 1.0f;
  int refractory_steps = 2;
  float activity_decay = 0.9f;  // act <- decay act + (1 - decay) spike
  float calcium_decay = 0.92f;
  float calcium_per_cf = 1.0f;         // graded: Ca += calcium_per_cf * CF (decision 3)
  float calcium_cf_threshold = 0.01f;  // weaker CF adds no calcium
  float calcium_max = 2.0f;

  // PF plasticity, gated by calcium and modulated by dopamine.
  float ltd_rate = 0.001f;
  float ltp_rate = 0.001f;
  float da_ltd_suppression = 0.5f;  // LTD x max(floor, 1 - s DA)
  float ltd_floor = 0.1f;
  float da_ltp_gain = 1.0f;       // LTP x (1 + gain DA)
  float ltp_calcium_max = 0.05f;  // LTP only while calcium is below this

  // DCN: P = clamp(wa |V_ap| + wc Ca + wact act, 0, p_max) / p_max.
  float p_apical_weight = 0.3f;
  float p_calcium_weight = 0.5f;
  float p_activity_weight = 0.2f;
  float p_max = 1.5f;
  float rebound_decay = 0.7f;
  float rebound_gain = 5.0f;
  float dcn_tonic = 0.5f;
  float dcn_inhibition = 0.8f;
  float dcn_min = -1.0f;
  float dcn_max = 1.5f;

  // Correction.
  int ramp_steps = 2000;  // corrections fade in over the cerebellum's first steps
  float mix_end = 1.0f;   // scale at full ramp; <= 0.4 also halves the clip to +-0.5

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

class Cerebellum {
 public:
  // Everything that changes while the cerebellum runs, for saving and restoring.
  // Vectors are sized in the constructor and never resized by update().
  struct State {
    std::vector<float> granule_rate;  // g, one per granule cell
    float golgi_bias = 0.0f;          // B
    float active_fraction = 0.0f;     // f of the last update
    float granule_threshold = 0.5f;   // theta_GrC for the SNN to use

    // PF -> PkC weights in compressed sparse columns: PkC k owns the synapses
    // [synapse_begin[k], synapse_begin[k + 1]), granule cells in ascending order.
    std::vector<std::uint32_t> synapse_begin;  // kPurkinjeCount + 1
    std::vector<std::uint32_t> synapse_granule;
    std::vector<float> weight;
    std::vector<float> eligibility;

    PurkinjeArray apical_input{};  // A = g^T W of the last update
    PurkinjeArray v_apical{};
    PurkinjeArray v_basal{};
    PurkinjeArray calcium{};
    PurkinjeArray v_soma{};
    std::array<std::int32_t, kPurkinjeCount> refractory{};    // held steps left
    std::array<std::int32_t, kPurkinjeCount> simple_spike{};  // 1 if it spiked last update
    PurkinjeArray activity{};                                 // act
    PurkinjeArray inhibition{};  // P of the last update (P_prev of the next)
    PurkinjeArray rebound{};     // b
    PurkinjeArray dcn{};
    PurkinjeArray ltd{};  // LTD weight change asked for in the last update, summed per PkC
    PurkinjeArray ltp{};  // LTP likewise

    JointArray correction{};
    float mean_abs_correction = 0.0f;
    std::int32_t step = 0;  // updates so far (saturating); drives the ramp
  };

  // Draws the PF -> PkC mask and weights from `random` for `granule_count` granule cells
  // (the topology's: the preset decides it, not the configuration).
  Cerebellum(const CerebellumConfig& config, int granule_count, Random& random);

  // One control step. `granule_spike_counts` holds the spikes of each granule cell over
  // the `substeps` SNN substeps of this step; `upright` gates the correction (0..1).
  // Allocates nothing.
  void update(std::span<const float> granule_spike_counts, int substeps,
              const ClimbingFibres& climbing_fibres, float dopamine, float upright);

  // Episode boundary (fall, wall hit): clears eligibility, Purkinje and rebound state,
  // relaxes g towards the sparseness target; keeps weights, Golgi bias and the ramp.
  void reset_episode();

  const JointArray& correction() const { return state_.correction; }
  float mean_abs_correction() const { return state_.mean_abs_correction; }
  const PurkinjeArray& dcn() const { return state_.dcn; }
  const PurkinjeArray& ltd() const { return state_.ltd; }
  const PurkinjeArray& ltp() const { return state_.ltp; }
  float granule_threshold() const { return state_.granule_threshold; }
  // DCN rebound b, for the brainstem's obstacle braking (reference §6).
  const PurkinjeArray& rebound() const { return state_.rebound; }
  int synapse_count() const { return static_cast<int>(state_.weight.size()); }
  // min(1, step / ramp_steps) * mix_end of the last update.
  float ramp() const;

  const CerebellumConfig& config() const { return config_; }
  int granule_count() const { return granule_count_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

  // What does not fit this cerebellum in `state` (sizes, sparse structure, ranges), or
  // empty when it fits, so a restore can refuse a corrupt or mismatched one by name.
  std::string_view state_misfit(const State& state) const;
  bool state_fits(const State& state) const { return state_misfit(state).empty(); }

 private:
  CerebellumConfig config_;
  int granule_count_;
  State state_;
};

}  // namespace flocke
