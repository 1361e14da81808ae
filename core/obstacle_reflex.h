// The trigeminal obstacle reflex: from the ultrasonic range, brake (inhibit the gait
// amplitude), stop, back off, and turn away from what is ahead (reference §6 "Obstacle
// brainstem").
#pragma once

#include "core/body_conventions.h"

namespace flocke {

struct ObstacleReflexConfig {
  float range_max_m = 4.0f;  // >= this (or < 0) is "nothing in range": no effect
  float reverse_below_m = 0.05f;
  float reverse_speed = 0.6f;  // gait amplitude while backing off
  float stop_below_m = 0.10f;
  float slow_below_m = 0.30f;  // inhibition max(min_amplitude, (d - stop) / (slow - stop))
  float min_amplitude = 0.2f;
  float turn_gain = 0.4f;  // steer increment (1 - d / slow_below) * turn_gain
  // The turn has a fixed direction (a range sensor gives no side). Right by default, as
  // the reference's SpinalCPG and the hardware bridge turn.
  bool turn_left = false;
  // An echo is the seen target, not an obstacle, when the ball is visible within this
  // |heading| (0.15: 27 degrees; at 18 the brake came back as the VOR let a near ball drift
  // off centre, and a Freenove stopped 7 mm short) and the echo is no nearer than
  // target_echo_depth_m short of the ball's centre (the sonar sits ahead of the body's centre and
  // hears the ball's near surface: 0.2 m short on the Freenove, 0.3 m on the Go2). The robot can
  // then walk up to the ball and touch it; an obstacle nearer than that still brakes and turns it.
  float target_echo_max_heading = 0.15f;
  float target_echo_depth_m = 0.5f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

// What the reflex asks of the gait this step.
struct ObstacleResponse {
  float amplitude = 1.0f;  // multiplier of the gait amplitude, [0, 1]; 1 = no inhibition
  bool reverse = false;    // walk backwards (the gait phase runs reversed) at `amplitude`
  float steer = 0.0f;      // add to the steering command (> 0 turns left)
};

// Stateless: the response is a function of this step's range, so nothing is persisted.
class ObstacleReflex {
 public:
  using Config = ObstacleReflexConfig;

  explicit ObstacleReflex(const Config& config = {}) : config_(config) {}

  ObstacleResponse respond(float range_m) const;
  // True when this step's echo is the ball being approached (see target_echo_depth_m):
  // the brain then reads the sonar as clear, for this reflex and every other use.
  bool echo_is_target(const Sensors& sensors) const;

  const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace flocke
