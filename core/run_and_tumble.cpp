// Run-and-tumble phototaxis state machine.
#include "core/run_and_tumble.h"

#include <algorithm>
#include <climits>
#include <cmath>

#include "core/config_check.h"

namespace flocke {

void RunAndTumble::enter(TumblePhase phase) {
  state_.phase = phase;
  state_.steps_in_phase = 0;
  state_.sniff_brightness_sum = 0.0f;
  state_.sniff_offset_sum = 0.0f;
}

float RunAndTumble::update(float brightness, float heading) {
  const Config& c = config_;
  State& s = state_;
  float o = std::clamp(heading, -1.0f, 1.0f) * brightness;
  if (std::fabs(o) < c.offset_dead_zone) o = 0.0f;

  switch (s.phase) {
    case TumblePhase::kRun: {
      if (s.steps_in_phase == 0) s.run_start_brightness = brightness;
      if (++s.steps_in_phase < s.run_length) return 0.0f;
      if (brightness - s.run_start_brightness > c.rise_threshold) {
        // Going the right way: keep going, for longer.
        s.run_length = std::min(c.max_run_steps,
                                static_cast<int>(static_cast<float>(s.run_length) * c.run_growth));
        enter(TumblePhase::kRun);
      } else {
        s.run_length = c.run_steps;
        enter(TumblePhase::kSniff);
      }
      return 0.0f;
    }
    case TumblePhase::kSniff: {
      s.sniff_brightness_sum += brightness;
      s.sniff_offset_sum += o;
      if (++s.steps_in_phase < c.sniff_steps) return 0.0f;
      const float n = static_cast<float>(std::max(1, s.steps_in_phase));
      const float mean_brightness = s.sniff_brightness_sum / n;
      const float mean_offset = s.sniff_offset_sum / n;
      if (mean_brightness >= c.tumble_min_brightness &&
          std::fabs(mean_offset) > c.tumble_min_offset) {
        if (s.tumble_count < INT_MAX) ++s.tumble_count;
        enter(TumblePhase::kTumble);
      } else {
        enter(TumblePhase::kRun);
      }
      return 0.0f;
    }
    case TumblePhase::kTumble: {
      // Turn with the current offset, so the turn eases as the light comes ahead.
      const float steer = c.tumble_gain * o;
      if (++s.steps_in_phase >= c.tumble_steps) enter(TumblePhase::kRun);
      return steer;
    }
  }
  return 0.0f;
}

void RunAndTumbleConfig::validate() const {
  ConfigCheck("run_and_tumble")
      .at_least("run_steps", run_steps, 1)
      .not_below("run_growth", run_growth, 1)
      .at_least("max_run_steps", max_run_steps, 1)
      .not_above("run_steps", run_steps, "max_run_steps", max_run_steps)
      // A grown run length is converted to int before it is capped.
      .require(run_growth * static_cast<double>(max_run_steps) <= INT_MAX, "run_growth", run_growth,
               "keep run_growth x max_run_steps within an int")
      .non_negative("rise_threshold", rise_threshold)
      .at_least("sniff_steps", sniff_steps, 1)
      .at_least("tumble_steps", tumble_steps, 1)
      .finite_non_negative("tumble_gain", tumble_gain)
      .non_negative("tumble_min_brightness", tumble_min_brightness)
      .non_negative("tumble_min_offset", tumble_min_offset)
      .non_negative("offset_dead_zone", offset_dead_zone);
}

}  // namespace flocke
