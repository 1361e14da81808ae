// The trigeminal obstacle reflex: range -> amplitude inhibition, reverse and turn.
#include "core/obstacle_reflex.h"

#include <algorithm>

#include "core/body_conventions.h"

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

}  // namespace flocke
