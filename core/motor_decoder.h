// The motor readout: the actor as a learnt linear readout of the spiking network's rates,
// one value per actuator, and the learning that shapes it (core/README.md "The actor").
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "core/body_conventions.h"
#include "core/random.h"
#include "core/topology.h"

namespace flocke {

// The gait reward's speed is clamped to this (no body here runs 5 m/s).
constexpr float kMaxGaitSpeedM_s = 5.0f;

struct MotorDecoderConfig {
  float rate_smoothing = 0.1f;  // rate EMA weight of the new step, per read cell
  // The readout reads each cell's rate minus its slow mean (about 1,000 steps), so the
  // imitation's steps are not spent on the rates' common offset; the bias holds the
  // sustained part of the command.
  float mean_smoothing = 0.001f;
  float gain = 1.0f;  // actor = clip(gain * (W r + b + V r_MF + noise), +-1)
  // Motor imitation: a normalised LMS step of W r + b towards the CPG's command, scaled by
  // how much of the gait the CPG still holds (1 fresh, 0 at the CPG floor).
  float imitation_rate = 1.0f;
  // The share imitation keeps at full competence, so the readout still follows the CPG's
  // drift (maturation, neuromodulated amplitude) once it holds the gait.
  float imitation_floor = 0.5f;
  float weight_limit = 2.0f;  // |W|, |b|, |V| never grow past this
  // Reward learning by node perturbation: exploration noise on each actuator, an
  // eligibility (noise x activity) per weight, and a second set of weights V that adds to
  // the imitated readout, stepped by the gait's advantage times the eligibility.
  // Imitation never pulls V back, so what it learns is where the network improves on the
  // CPG. The gait's reward is forward speed (m/s) + upright_weight x upright (0 fallen),
  // its advantage that minus a running baseline.
  float reward_rate = 40.0f;            // 0 = no reward learning and no exploration
  float exploration_sd = 0.02f;         // the noise's stationary sd, command units
  float exploration_smoothing = 0.05f;  // its OU rate per step (correlated over ~20 steps)
  float eligibility_smoothing = 0.01f;  // eligibility EMA weight per step (~100 steps)
  float upright_weight = 0.5f;
  float reward_baseline_rate = 0.01f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

// The read cells are every mossy fibre, output and granule cell and the motor-hidden pool:
// the sensory and phase code, the cerebellar expansion and the recurrent motor pool.
struct MotorDecoderState {
  Eigen::ArrayXf rate;       // per read cell, spikes per substep (EMA)
  Eigen::ArrayXf mean_rate;  // per read cell, the rate's slow mean
  Eigen::ArrayXf weight;     // kMotorCount x read cells, column-major: 12 per read cell
  JointArray bias{};         // per actuator
  // V reads the mossy fibres only (the sensory and CPG-phase code: a gait's change in
  // phase and with the body's state), a tenth of the read cells.
  Eigen::ArrayXf reward_weight;  // V, kMotorCount x mossy fibres, column-major
  Eigen::ArrayXf eligibility;    // exploration x activity (EMA), as V
  JointArray exploration{};      // the noise added to the actor this step
  float gait_reward_baseline = 0.0f;
  std::int32_t gait_reward_primed = 0;
  // Scratch of one step, recomputed by decode before use (not brain state): what the
  // weights read (rate - mean_rate) and W activity + b before the gain.
  Eigen::ArrayXf activity;
  float activity_norm2 = 0.0f;  // |activity|^2
  JointArray readout{};
};

class MotorDecoder {
 public:
  MotorDecoder(const MotorDecoderConfig& config, const Topology& topology);

  // `spikes` are the step's spike counts of every neuron. Writes the actor: the imitated
  // readout, V's part and, if `explore` and reward learning is on, the exploration noise
  // (drawn from `random`; otherwise the noise is 0).
  void decode(const float* spikes, int substeps, JointArray& actor, Random& random,
              bool explore = true);
  // The step's learning after decode: imitation of `teacher` (the CPG's command) at
  // `imitation_share` in [0, 1]. `teacher_gain` is the brainstem's scaling of the teacher
  // this step (steering, inhibition): the readout learns the pattern under it, and a leg
  // the brainstem holds still (gain 0) teaches nothing. Returns how many actuators had an
  // error to learn from.
  int learn(const JointArray& teacher, const JointArray& teacher_gain, float imitation_share);
  // The step's reward learning after decode: the gait's reward from the body's forward
  // speed (NaN where unknown: no step of V) and its uprightness (0 when fallen).
  void learn_from_gait(float forward_velocity_m_s, float upright);

  int read_cell_count() const { return static_cast<int>(state_.rate.size()); }
  const MotorDecoderState& state() const { return state_; }
  MotorDecoderState& mutable_state() { return state_; }

 private:
  MotorDecoderConfig config_;
  PopulationRange front_;   // MF, OUT and GrC: neurons [0, front_.end())
  PopulationRange hidden_;  // MH
  MotorDecoderState state_;
};

}  // namespace flocke
