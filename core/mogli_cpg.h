// MogliCpg: the spiking central pattern generator of decision 6. Twenty-four Izhikevich
// neurons, one flexor/extensor half-centre per joint, alternate by mutual inhibition and
// slow spike-frequency adaptation; a learnable 12x12 coupling matrix (left/right
// inhibition, diagonal excitation) makes the legs trot. Output: a MotorCommand-unit
// offset per joint in the anatomical convention (flexor = pitch forward, knee flexion,
// foot outward).
#pragma once

#include <array>

#include "core/body_conventions.h"
#include "core/cpg_drive.h"
#include "core/izhikevich.h"
#include "core/random.h"

namespace flocke {

inline constexpr int kMogliNeuronCount = 2 * kMotorCount;  // flexor 2j, extensor 2j+1
inline constexpr int kMogliCouplingCount = kMotorCount * kMotorCount;

struct MogliCpgConfig {
  // Intrinsically bursting Izhikevich neurons (0.02, 0.2, -55, 4), integrated in 1 ms
  // substeps (two 0.5 ms halves for v). Neuron time runs at wall-clock speed times
  // frequency_scale.
  IzhikevichParams neuron = kIntrinsicallyBursting;
  float spike_peak_mv = kSpikePeakMv;
  float substep_ms = 1.0f;
  int max_substeps_per_step = 100;   // a very late control step is not caught up in full
  float max_input_current = 150.0f;  // numerical guards of the explicit integration
  float membrane_floor_mv = -100.0f;

  // Tonic drive in the reference's units: (12 + 5 NE) x freq x max(0.7, amp); below
  // amplitude 0.01 the drive is cut to 1 % (a deliberate stop, not the floor).
  float drive_base = 12.0f;
  float drive_per_norepinephrine = 5.0f;
  float autonomy_floor = 0.7f;
  float stop_below_amplitude = 0.01f;
  float stop_drive_factor = 0.01f;
  // Izhikevich input current per drive unit: the default drive 13 gives 52, the
  // active neuron of a half-centre then fires at 50-100 Hz.
  float current_per_drive = 4.0f;

  // Half-centre: each neuron inhibits its partner through a synapse that opens by one
  // unit per spike (decay 32 ms) seen through a 10 ms rise, and tires itself through a
  // slow adaptation current (one unit per spike, decay 400 ms). Strength of both is set
  // as Matsuoka's a = b = 4 (relative to the neuron's ~3 Hz per current unit gain): the
  // half-centres alternate at 0.7-0.8 Hz over the whole drive range, since the period
  // comes from the time constants, not from the drive.
  float inhibition_per_synapse = 41.7f;
  float synapse_decay_ms = 32.0f;
  float synapse_rise_ms = 10.0f;
  float adaptation_per_spike = 3.33f;
  float adaptation_decay_ms = 400.0f;

  // Rates r (spikes per ms, EMA 0.9 per 5 ms) and the output EMA (0.9 per 5 ms): the
  // reference's per-step constants at its 5 ms step, kept per unit of time.
  float rate_window_ms = 5.0f;
  float rate_decay_per_window = 0.9f;
  float output_decay_per_window = 0.9f;

  // Prior coupling between hip half-centres (reference units; current = coupling_current
  // x W x (s_f - s_e) of the source, + to the flexor, - to the extensor).
  float contralateral_coupling = -12.0f;  // FL-FR, RL-RR: left/right alternate
  float ipsilateral_coupling = -5.0f;     // FL-RL, FR-RR
  float diagonal_coupling = 10.0f;        // FL-RR, FR-RL: diagonal pairs in phase
  float hip_abduction_coupling = 10.0f;   // abduction follows its own hip
  float knee_pattern_fraction = 0.5f;     // knees couple across legs like the hips, weaker
  float coupling_current = 0.15f;
  // The knee half-centre is driven by a slow (1 s) synapse from its hip: the leaky
  // integral of hip flexor minus extensor spikes, which changes sign ~0.1 s after each
  // hip switch. Driven by its negative, the knee flexes just after the hip has swung
  // back and extends just after it has swung forward: the foot is down while the leg
  // swings back and lifted while it swings forward (a forward walk).
  float knee_lead_decay_ms = 1000.0f;
  float knee_lead_current = 1.0f;

  // Output gain matures 3 -> 8 over the first 2,000 steps; joint factors abd/hip/knee.
  float gain_start = 3.0f;
  float gain_mature = 8.0f;
  int maturation_steps = 2000;
  std::array<float, kJointsPerLeg> joint_factor{0.3f, 1.0f, 0.8f};

  // Steering (+ = left): left drive x (1 - 0.3 s) and amplitude x (1 - 0.5 s), right
  // the opposite; s clipped to +-0.8 (the blog's range).
  float max_steer = 0.8f;
  float steer_drive = 0.3f;
  float steer_amplitude = 0.5f;

  // Coupling R-STDP: eligibility e <- 0.95 e + h h^T of the joint rate differences
  // h = r_f - r_e, dW = clip(lr M e, +-0.05), then W relaxes toward the prior by
  // 1 - retention per learn() call and is clamped to [-25, 15].
  float eligibility_decay = 0.95f;
  float learning_rate = 0.01f;
  float max_weight_change = 0.05f;
  float weight_retention = 0.9999f;
  float weight_min = -25.0f;
  float weight_max = 15.0f;

  // The FL phase estimate starts from this half-cycle guess (seconds).
  float initial_half_period_s = 0.5f;
  // FL hip output (pre-gain rate units) that counts as a switch of its half-centre.
  float phase_switch_threshold = 0.005f;
  // frequency_scale also sets the neuron clock, within these limits (0 still stops the
  // rhythm, through the drive): 0.5 / 1 / 2 give about 0.6 / 0.77 / 1.3 Hz.
  float min_clock = 0.25f;
  float max_clock = 4.0f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

class MogliCpg {
 public:
  // Everything that changes while the CPG runs; plain arrays, so that a saved and
  // restored State continues bit-identically.
  struct State {
    std::array<float, kMogliNeuronCount> membrane_mv{};
    std::array<float, kMogliNeuronCount> recovery{};
    std::array<float, kMogliNeuronCount> synapse_drive{};  // opens per spike, decays
    std::array<float, kMogliNeuronCount> synapse{};        // what the partner receives
    std::array<float, kMogliNeuronCount> adaptation{};
    std::array<float, kMogliNeuronCount> rate{};        // spikes per ms
    JointArray output_ema{};                            // EMA of r_f - r_e
    std::array<float, kLegCount> hip_integral{};        // slow hip -> knee synapse
    std::array<float, kMogliCouplingCount> coupling{};  // W[target * 12 + source]
    std::array<float, kMogliCouplingCount> eligibility{};
    float substep_carry_ms = 0.0f;  // neuron time owed to the next step
    int maturation_step = 0;        // steps counted toward the mature gain (saturates)
    float phase_rad = 0.0f;         // FL hip phase, 0 at flexor onset
    float half_period_s = 0.5f;     // last FL hip half-cycle
    float time_in_half_s = 0.0f;
    int fl_hip_flexing = 1;  // which FL hip half-centre leads (1 flexor, 0 extensor)
  };

  explicit MogliCpg(const MogliCpgConfig& config = {});

  // Deterministic start in the trot pattern (FL/RR flexing, FR/RL extending).
  void reset();
  // Random membrane potentials, recoveries and adaptation: the coupling has to find
  // the trot by itself.
  void reset(Random& random);

  // One control step of dt_s seconds; out is in MotorCommand units, clipped to +-1.
  void step(const CpgDrive& drive, float dt_s, JointArray& out);
  // Per joint, how the brainstem's steering and inhibition in `drive` scale this CPG's
  // pattern against walking straight uninhibited (the brain scales the actor alike).
  void brainstem_gain(const CpgDrive& drive, JointArray& gain) const;

  // Coupling R-STDP: apply the eligibility with a reward/prediction-error modulation.
  void learn(float modulation);

  // Tonic drive (reference units) of the left or right half-centres for this input.
  float tonic_drive(const CpgDrive& drive, bool left_side) const;
  float output_gain() const;
  // FL hip phase: 0 at its switch to flexion (forward swing), pi at its switch to
  // extension, advancing at the pace of the last half-cycle in between.
  float phase_rad() const { return state_.phase_rad; }
  float coupling(int target_joint, int source_joint) const {
    return state_.coupling[target_joint * kMotorCount + source_joint];
  }
  // The innate coupling the learned matrix is pulled back toward.
  const std::array<float, kMogliCouplingCount>& prior_coupling() const { return prior_; }

  const MogliCpgConfig& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  void substep(const std::array<float, kLegCount>& drive_current, bool reverse);
  void track_phase(float dt_s);

  MogliCpgConfig config_;
  std::array<float, kMogliCouplingCount> prior_{};
  // Per-substep decay factors derived from the config.
  float synapse_decay_ = 0.0f;
  float synapse_rise_ = 0.0f;
  float adaptation_decay_ = 0.0f;
  float rate_decay_ = 0.0f;
  float rate_increment_ = 0.0f;
  float output_decay_ = 0.0f;
  float knee_lead_decay_ = 0.0f;
  State state_;
};

}  // namespace flocke
