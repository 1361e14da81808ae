// The trigeminal obstacle reflex: range -> amplitude inhibition, reverse and turn.
#include "core/obstacle_reflex.h"

#include <algorithm>
#include <cmath>

#include "core/body_conventions.h"
#include "core/config_check.h"

namespace flocke {

ObstacleResponse ObstacleReflex::respond(float range_m) const {
  const Config& c = config_;
  ObstacleResponse r;
  if (!obstacle_within(range_m, c.range_max_m)) return r;

  if (range_m < c.reverse_below_m) {
    // Too close to turn safely: back off straight.
    r.reverse = true;
    r.amplitude = c.reverse_speed;
    return r;
  }
  if (range_m < c.stop_below_m) {
    r.amplitude = 0.0f;
  } else if (range_m < c.slow_below_m) {
    r.amplitude =
        std::max(c.min_amplitude, (range_m - c.stop_below_m) / (c.slow_below_m - c.stop_below_m));
  }
  if (range_m < c.slow_below_m) {
    const float turn = (1.0f - range_m / c.slow_below_m) * c.turn_gain;
    r.steer = c.turn_left ? turn : -turn;
  }
  return r;
}

bool ObstacleReflex::echo_is_target(const Sensors& s) const {
  const Config& c = config_;
  return s.ball_visible && obstacle_within(s.range_m, c.range_max_m) &&
         std::abs(s.ball_heading) < c.target_echo_max_heading &&
         s.range_m >= s.ball_distance_m - c.target_echo_depth_m;
}

void ObstacleReflexConfig::validate() const {
  // The bands are tested nearest first: reverse <= stop <= slow.
  ConfigCheck("obstacle")
      .non_negative("range_max_m", range_max_m)
      .non_negative("reverse_below_m", reverse_below_m)
      .in_range("reverse_speed", reverse_speed, 0, 1)
      .finite("stop_below_m", stop_below_m)
      .positive("slow_below_m", slow_below_m)
      .finite("slow_below_m", slow_below_m)
      .not_above("reverse_below_m", reverse_below_m, "stop_below_m", stop_below_m)
      .not_above("stop_below_m", stop_below_m, "slow_below_m", slow_below_m)
      .in_range("min_amplitude", min_amplitude, 0, 1)
      .finite_non_negative("turn_gain", turn_gain)
      .non_negative("target_echo_max_heading", target_echo_max_heading)
      .finite_non_negative("target_echo_depth_m", target_echo_depth_m);
}

}  // namespace flocke
