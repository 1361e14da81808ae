// The motor readout: the actor as a learnt linear readout of the spiking network's rates,
// one value per actuator, and the learning that shapes it (core/README.md "The actor").
#pragma once

#include <Eigen/Core>

#include "core/body_conventions.h"
#include "core/topology.h"

namespace flocke {

struct MotorDecoderConfig {
  float rate_smoothing = 0.1f;  // rate EMA weight of the new step, per read cell
  // The readout reads each cell's rate minus its slow mean (about 1,000 steps), so the
  // imitation's steps are not spent on the rates' common offset; the bias holds the
  // sustained part of the command.
  float mean_smoothing = 0.001f;
  float gain = 1.0f;  // actor = clip(gain * (W r + b), +-1)
  // Motor imitation: a normalised LMS step of W r + b towards the CPG's command, scaled by
  // how much of the gait the CPG still holds (1 fresh, 0 at the CPG floor).
  float imitation_rate = 1.0f;
  // The share imitation keeps at full competence, so the readout still follows the CPG's
  // drift (maturation, neuromodulated amplitude) once it holds the gait.
  float imitation_floor = 0.5f;
  float weight_limit = 2.0f;  // |W|, |b| never grow past this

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
  // Scratch of one step, recomputed by decode before use (not brain state): what the
  // weights read (rate - mean_rate) and W activity + b before the gain.
  Eigen::ArrayXf activity;
  JointArray readout{};
};

class MotorDecoder {
 public:
  MotorDecoder(const MotorDecoderConfig& config, const Topology& topology);

  // `spikes` are the step's spike counts of every neuron. Writes the actor.
  void decode(const float* spikes, int substeps, JointArray& actor);
  // The step's learning after decode: imitation of `teacher` (the CPG's command) at
  // `imitation_share` in [0, 1]. `teacher_gain` is the brainstem's scaling of the teacher
  // this step (steering, inhibition): the readout learns the pattern under it, and a leg
  // the brainstem holds still (gain 0) teaches nothing. Returns how many actuators had an
  // error to learn from.
  int learn(const JointArray& teacher, const JointArray& teacher_gain, float imitation_share);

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
