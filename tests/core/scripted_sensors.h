// A sensor stream that exercises every path of the brain: the synthetic body's gait with
// a ball that comes and goes, a light that is seen and lost, obstacles at every range,
// tilts and falls. Deterministic for a seed.
#pragma once

#include <cmath>

#include "core/synthetic_body.h"

namespace flocke::testing {

class ScriptedSensors {
 public:
  explicit ScriptedSensors(std::uint64_t seed) : body_(seed) {}

  // The sensors of step `i`, then apply the command with apply().
  Sensors at(int i) const {
    Sensors s = body_.sensors();
    s.ball_visible = (i / 200) % 2 == 0;
    s.ball_distance_m = 0.3f + 0.004f * static_cast<float>(i % 1000);
    s.ball_heading = (i / 400) % 2 == 0 ? 0.3f : -0.2f;
    s.light_brightness = (i / 300) % 2 == 0 ? 0.6f : 0.0f;
    s.light_heading = (i / 600) % 2 == 0 ? 0.4f : -0.4f;
    s.range_m = (i / 100) % 3 == 0 ? 0.04f + 0.008f * static_cast<float>(i % 100) : kRangeMaxM;
    // A fall every 2,000 steps, the body rocking as it goes: onto the right side first
    // (steps 1,500-1,999), then over the left onto the back (3,500-3,999).
    if ((i / 500) % 4 == 3) {
      s.roll_rad = (i / 2000) % 2 == 0 ? 1.2f : -2.6f;
      s.gyro_x_rad_s = 3.0f * std::sin(0.3f * static_cast<float>(i));
      s.gyro_y_rad_s = 2.0f * std::cos(0.2f * static_cast<float>(i));
    }
    s.upright = upright_from_tilt(s.pitch_rad, s.roll_rad);
    s.fallen = s.upright < 0.3f;
    return s;
  }
  void apply(const MotorCommand& command) { body_.apply(command); }

 private:
  SyntheticBody body_;
};

}  // namespace flocke::testing
