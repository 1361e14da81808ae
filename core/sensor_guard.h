// The brain's boundary for sensor readings: a value that is not a finite number never
// enters the brain, in any build. (One NaN in upright or the control period froze a
// robot; one in pitch, a gyro, a joint or the light heading poisoned learnt state, so the
// saved brain was then refused.) Such a reading counts as missing, as a sensor dropout:
// the field keeps its last finite reading (its resting value before it has had one). A
// control period outside (0, 1] s is missing too. Height and the two velocities already
// say "unknown" with NaN, so a non-finite value there is unknown (an infinity is counted).
#pragma once

#include <array>

#include "core/body_conventions.h"

namespace flocke {

// Readings that hold their last finite value: 12 joint angles, 12 joint velocities, the
// IMU (pitch, roll, yaw, three gyros, upright), progress, range, light (brightness,
// heading), ball (distance, heading) and the control period.
inline constexpr int kHeldSensorReadings = 2 * kMotorCount + 14;

struct SensorGuardState {
  std::array<float, kHeldSensorReadings> last_finite{};
};

class SensorGuard {
 public:
  using State = SensorGuardState;

  SensorGuard();  // every last reading at its resting value (Sensors' defaults)

  // `out` is `in` with every missing reading replaced; returns how many were missing.
  // Allocates nothing.
  int admit(const Sensors& in, Sensors& out);

  // The control period a missing one is replaced with; a restored state must keep it in
  // (0, 1] s.
  float last_control_period_s() const;
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  State state_;
};

}  // namespace flocke
