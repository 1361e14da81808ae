// Sensor readings in, missing ones replaced.
#include "core/sensor_guard.h"

#include <cmath>
#include <limits>

namespace flocke {
namespace {

// The scalar readings that hold, in SensorGuardState order after the two joint arrays.
constexpr float Sensors::*kHeld[] = {&Sensors::pitch_rad,     &Sensors::roll_rad,
                                     &Sensors::yaw_rad,       &Sensors::gyro_x_rad_s,
                                     &Sensors::gyro_y_rad_s,  &Sensors::gyro_z_rad_s,
                                     &Sensors::upright,       &Sensors::forward_progress_m,
                                     &Sensors::range_m,       &Sensors::light_brightness,
                                     &Sensors::light_heading, &Sensors::ball_distance_m,
                                     &Sensors::ball_heading,  &Sensors::dt_s};
static_assert(2 * kMotorCount + std::size(kHeld) == kHeldSensorReadings);
constexpr int kDtIndex = 2 * kMotorCount + static_cast<int>(std::size(kHeld)) - 1;

// Readings whose NaN means "unknown".
constexpr float Sensors::*kUnknownAsNan[] = {&Sensors::height_m, &Sensors::forward_velocity_m_s,
                                             &Sensors::lateral_velocity_m_s};

constexpr float kLongestControlPeriodS = 1.0f;

}  // namespace

SensorGuard::SensorGuard() {
  const Sensors rest;
  auto& last = state_.last_finite;
  for (int j = 0; j < kMotorCount; ++j) {
    last[j] = rest.joint_angle_rad[j];
    last[kMotorCount + j] = rest.joint_velocity_rad_s[j];
  }
  for (std::size_t k = 0; k < std::size(kHeld); ++k) last[2 * kMotorCount + k] = rest.*kHeld[k];
}

float SensorGuard::last_control_period_s() const { return state_.last_finite[kDtIndex]; }

int SensorGuard::admit(const Sensors& in, Sensors& out) {
  out = in;
  auto& last = state_.last_finite;
  int missing = 0;
  const auto hold = [&](float& reading, int at) {
    const bool usable = at == kDtIndex ? (reading > 0.0f && reading <= kLongestControlPeriodS)
                                       : std::isfinite(reading);
    if (usable) {
      last[at] = reading;
    } else {
      reading = last[at];
      ++missing;
    }
  };
  for (int j = 0; j < kMotorCount; ++j) {
    hold(out.joint_angle_rad[j], j);
    hold(out.joint_velocity_rad_s[j], kMotorCount + j);
  }
  for (std::size_t k = 0; k < std::size(kHeld); ++k) {
    hold(out.*kHeld[k], 2 * kMotorCount + static_cast<int>(k));
  }
  for (float Sensors::*field : kUnknownAsNan) {
    float& reading = out.*field;
    if (std::isinf(reading)) {
      reading = std::numeric_limits<float>::quiet_NaN();
      ++missing;
    }
  }
  return missing;
}

}  // namespace flocke
