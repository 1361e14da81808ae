// One telemetry Frame from a control step: what the body sensed, what the brain commanded
// and how the brain stood (competence, CPG weight, neuromodulators, firing, correction).
#pragma once

#include "core/brain.h"
#include "proto/frame.pb.h"

namespace flocke {

// Fills `frame` (reusing its storage) for step `sequence` at `time_s`.
void fill_frame(std::uint64_t sequence, double time_s, const Sensors& sensors,
                const MotorCommand& command, const BrainStepReport& report, proto::Frame& frame);

}  // namespace flocke
