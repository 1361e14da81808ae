// The trigeminal obstacle reflex: from the ultrasonic range, brake (inhibit the gait
// amplitude), stop, back off, and turn away from what is ahead (reference §6 "Obstacle
// brainstem").
#pragma once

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

  const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace flocke
