// Adding up a step.
#include "core/step_figures.h"

#include <algorithm>
#include <cmath>

namespace flocke {

void StepFigures::add(const Sensors& sensors, const BrainStepReport& report, bool fallen) {
  ++steps_;
  dopamine_sum_ += report.dopamine;
  correction_sum_ += report.mean_abs_correction;
  actor_part_sum_ += report.mean_abs_actor_part;
  command_sum_ += report.mean_abs_command;
  peak_firing_fraction_ = std::max(peak_firing_fraction_, report.firing_fraction);
  // Unknown on hardware without odometry: no distance rather than NaN.
  last_progress_m_ = std::isfinite(sensors.forward_progress_m) ? sensors.forward_progress_m : 0.0;
  distance_m_ += last_progress_m_;
  fell_last_step_ = fallen && !was_fallen_;
  falls_ += fell_last_step_ ? 1 : 0;
  was_fallen_ = fallen;
}

}  // namespace flocke
