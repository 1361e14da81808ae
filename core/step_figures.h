// The figures every run of a brain adds up step by step, defined once for a robot session
// (client/robot/control_loop.cpp) and a training run (models/training.cpp): mean dopamine
// and correction, the peak firing fraction, the distance walked, the falls, and the actor's
// share of the command. The actor share is the whole run's form of a frame's: the sum over
// the steps of the actor's part of the command, mean over the joints of |(1 - w) actor|,
// over the sum of the command's size, mean |u|.
#pragma once

#include "core/brain.h"

namespace flocke {

class StepFigures {
 public:
  // One step: its sensors and report, and whether the body is fallen now (the body's own
  // detector, which a simulator reads after the step).
  void add(const Sensors& sensors, const BrainStepReport& report, bool fallen);
  // The body was stood up again: a fall from here on is a new one.
  void body_reset() { was_fallen_ = false; }

  long steps() const { return steps_; }
  double mean_dopamine() const { return steps_ > 0 ? dopamine_sum_ / steps_ : 0.0; }
  double mean_correction() const { return steps_ > 0 ? correction_sum_ / steps_ : 0.0; }
  float peak_firing_fraction() const { return peak_firing_fraction_; }
  double distance_m() const { return distance_m_; }
  int falls() const { return falls_; }
  double actor_share() const { return command_sum_ > 0.0 ? actor_part_sum_ / command_sum_ : 0.0; }
  // The last step's part, for figures over a window of steps.
  double last_progress_m() const { return last_progress_m_; }
  bool fell_last_step() const { return fell_last_step_; }

 private:
  long steps_ = 0;
  double dopamine_sum_ = 0.0;
  double correction_sum_ = 0.0;
  double actor_part_sum_ = 0.0;
  double command_sum_ = 0.0;
  float peak_firing_fraction_ = 0.0f;
  double distance_m_ = 0.0;
  int falls_ = 0;
  bool was_fallen_ = false;
  double last_progress_m_ = 0.0;
  bool fell_last_step_ = false;
};

}  // namespace flocke
