// A kinematic stand-in for a body, for demos, tests and benchmarks before a simulator is
// in the loop: joints follow the motor command with a first-order lag, the IMU wobbles
// with the gait, forward progress grows with the stride, and an obstacle ahead comes
// nearer while walking and is removed once passed. Deterministic for a seed.
#pragma once

#include "core/body_conventions.h"
#include "core/random.h"

namespace flocke {

struct SyntheticBodyConfig {
  float joint_time_constant_s = 0.03f;
  float stride_m_per_unit = 0.004f;  // progress per step per unit of mean |pitch command|
  float wobble_rad = 0.03f;          // IMU roll/pitch noise amplitude
  float obstacle_start_m = 1.5f;     // an obstacle appears this far ahead ...
  float obstacle_every_m = 3.0f;     // ... after each this much walking
  float light_period_s = 8.0f;       // the light drifts left and right with this period
  float dt_s = 0.005f;
};

class SyntheticBody {
 public:
  explicit SyntheticBody(std::uint64_t seed, const SyntheticBodyConfig& config = {});

  // Sensors of the current state.
  const Sensors& sensors() const { return sensors_; }
  // Advances one control period under `command`.
  void apply(const MotorCommand& command);

  float distance_m() const { return distance_m_; }

 private:
  SyntheticBodyConfig config_;
  Random random_;
  Sensors sensors_;
  JointUnits units_;
  float distance_m_ = 0.0f;
  float obstacle_at_m_ = 0.0f;
  float time_s_ = 0.0f;
};

}  // namespace flocke
