// Synthetic body dynamics.
#include "core/synthetic_body.h"

#include <algorithm>
#include <cmath>

namespace flocke {

SyntheticBody::SyntheticBody(std::uint64_t seed, const SyntheticBodyConfig& config)
    : config_(config), random_(seed), obstacle_at_m_(config.obstacle_start_m) {
  sensors_.dt_s = config_.dt_s;
  sensors_.range_m = obstacle_at_m_;
}

void SyntheticBody::apply(const MotorCommand& command) {
  const float dt = config_.dt_s;
  const float follow = dt / (config_.joint_time_constant_s + dt);
  float stride = 0.0f;
  for (int j = 0; j < kMotorCount; ++j) {
    const float target = command.u[j] * units_.of(j % kJointsPerLeg);
    const float before = sensors_.joint_angle_rad[j];
    sensors_.joint_angle_rad[j] += follow * (target - before);
    sensors_.joint_velocity_rad_s[j] = (sensors_.joint_angle_rad[j] - before) / dt;
    if (j % kJointsPerLeg == kPitch) stride += std::abs(sensors_.joint_velocity_rad_s[j]) * dt;
  }
  time_s_ += dt;
  const float progress = config_.stride_m_per_unit * stride;
  distance_m_ += progress;
  sensors_.forward_progress_m = progress;
  sensors_.forward_velocity_m_s = progress / dt;
  sensors_.pitch_rad = config_.wobble_rad * (random_.uniform() - 0.5f) + 0.2f * stride;
  sensors_.roll_rad = config_.wobble_rad * (random_.uniform() - 0.5f);
  sensors_.gyro_x_rad_s = 0.2f * (random_.uniform() - 0.5f);
  sensors_.gyro_y_rad_s = 0.2f * (random_.uniform() - 0.5f);
  sensors_.gyro_z_rad_s = 0.05f * (random_.uniform() - 0.5f);
  sensors_.yaw_rad += sensors_.gyro_z_rad_s * dt;
  sensors_.upright = upright_from_tilt(sensors_.pitch_rad, sensors_.roll_rad);
  sensors_.fallen = sensors_.upright < 0.3f;

  const float ahead = obstacle_at_m_ - distance_m_;
  if (ahead < 0.02f) obstacle_at_m_ = distance_m_ + config_.obstacle_every_m;
  sensors_.range_m = std::min(kRangeMaxM, obstacle_at_m_ - distance_m_);
  sensors_.light_heading = 0.5f * std::sin(6.2831853f * time_s_ / config_.light_period_s);
  sensors_.light_brightness = 0.5f;
}

}  // namespace flocke
