// One telemetry Frame from a control step: what the body sensed, what the brain commanded
// and how the brain stood (competence, CPG weight, neuromodulators, firing, correction).
#pragma once

#include "core/brain.h"
#include "proto/frame.pb.h"

namespace flocke {

// Fills `frame` (reusing its storage) for step `sequence` at `time_s`: every Sensors field
// the brain stepped on, its command and its report.
void fill_frame(std::uint64_t sequence, double time_s, const Sensors& sensors,
                const MotorCommand& command, const BrainStepReport& report, proto::Frame& frame);

// What a frame holds beyond one step's sensors, command and report; every writer of frames
// (the robot's loop, a training job, flocke-train) fills them through fill_step_frame.
struct StepExtras {
  bool episode_reset = false;  // the body was reset after this step
  bool has_position = false;   // a simulator knows where the base is:
  float x_m = 0.0f;
  float y_m = 0.0f;
  bool with_spikes = false;  // somebody watches: the step's spike bits too
};
// fill_frame from the brain's report, then the extras; allocates nothing once `frame` has
// held a step.
void fill_step_frame(std::uint64_t sequence, double time_s, const Sensors& sensors,
                     const MotorCommand& command, const Brain& brain, const StepExtras& extras,
                     proto::Frame& frame);

// The neurons that spiked in the last step (a count above 0), one bit each as
// Frame.spikes holds them, into `bits` (its storage reused: no allocation after the first).
void fill_spike_bits(const Eigen::ArrayXf& step_spike_count, std::string& bits);

// The Sensors a frame recorded (the inverse of fill_frame's sensor part), bit for bit.
// Error(kInvalidArgument) for a frame without 12 joint angles and velocities (a frame
// written before replay fields existed, or damaged).
Sensors sensors_from_frame(const proto::Frame& frame);
// The command a frame recorded; Error(kInvalidArgument) without 12 values.
MotorCommand command_from_frame(const proto::Frame& frame);

}  // namespace flocke
