// Upright measure shared by every body binding.
#include "core/body_conventions.h"

#include <algorithm>
#include <cmath>

namespace flocke {

float upright_from_tilt(float pitch_rad, float roll_rad) {
  constexpr float kTiltAtZero = 0.7853982f;  // 45 degrees
  const float tilt = std::sqrt(pitch_rad * pitch_rad + roll_rad * roll_rad);
  return std::max(0.0f, 1.0f - tilt / kTiltAtZero);
}

bool sensors_are_valid(const Sensors& s) {
  for (int j = 0; j < kMotorCount; ++j) {
    if (!std::isfinite(s.joint_angle_rad[j]) || !std::isfinite(s.joint_velocity_rad_s[j]))
      return false;
  }
  const float required[] = {s.pitch_rad,     s.roll_rad,
                            s.yaw_rad,       s.gyro_x_rad_s,
                            s.gyro_y_rad_s,  s.gyro_z_rad_s,
                            s.upright,       s.forward_progress_m,
                            s.range_m,       s.light_brightness,
                            s.light_heading, s.ball_distance_m,
                            s.ball_heading,  s.dt_s};
  for (float x : required) {
    if (!std::isfinite(x)) return false;
  }
  return s.dt_s > 0.0f;
}

}  // namespace flocke
