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
