// Steering towards targets: VOR, phototaxis PID and light memory.
#include "core/steering.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {
constexpr float kRadPerDeg = std::numbers::pi_v<float> / 180.0f;
}  // namespace

float wrap_angle(float angle_rad) {
  return std::remainder(angle_rad, 2.0f * std::numbers::pi_v<float>);
}

float VorSteering::update(float heading, float upright, float cpg_weight, float gain_modulation) {
  const Config& c = config_;
  State& s = state_;
  const float h = std::clamp(heading, -1.0f, 1.0f);
  // A heading near +-1 (target behind) jumps by 2 when it crosses over; that is no motion.
  float dh = s.has_previous ? h - s.previous_heading : 0.0f;
  if (dh > 1.0f) dh -= 2.0f;
  if (dh < -1.0f) dh += 2.0f;
  s.previous_heading = h;
  s.has_previous = true;

  float raw = 0.0f;
  // A fallen robot rights itself before it orients; near the target it does not wobble.
  if (upright >= c.min_upright && std::fabs(h) >= c.dead_zone) {
    // Square-root response: gentle for small errors, assertive for large ones.
    const float p = std::copysign(std::sqrt(std::fabs(h) - c.dead_zone), h) * c.gain;
    const float modulation = std::max(0.0f, 1.0f + gain_modulation);
    raw = (p + c.damping * dh) * modulation / std::max(c.min_cpg_weight, cpg_weight);
  }
  s.smoothed_steer = std::clamp(c.smoothing * s.smoothed_steer + (1.0f - c.smoothing) * raw,
                                -c.max_output, c.max_output);
  return s.smoothed_steer;
}

float VorSteering::relax() {
  state_.has_previous = false;
  state_.smoothed_steer *= config_.smoothing;
  return state_.smoothed_steer;
}

float PhototaxisPid::light_offset(const Config& c, float heading, float brightness) {
  const float o = std::clamp(heading, -1.0f, 1.0f) * brightness;
  return std::fabs(o) < c.offset_dead_zone ? 0.0f : o;
}

float PhototaxisPid::update(float yaw_rad, float heading, float brightness, float dt_s) {
  if (!(brightness > config_.min_brightness)) return relax();
  const float o = light_offset(config_, heading, brightness);
  return steer_to_yaw(yaw_rad + kRadPerDeg * config_.setpoint_gain_deg * o, yaw_rad, dt_s);
}

float PhototaxisPid::steer_to_yaw(float target_yaw_rad, float yaw_rad, float dt_s) {
  const Config& c = config_;
  State& s = state_;
  // Error > 0: the target yaw is counter-clockwise, to the left, so steer > 0.
  const float e = wrap_angle(target_yaw_rad - yaw_rad) / kRadPerDeg;
  s.integral = std::clamp(s.integral + e * dt_s, -c.integral_limit, c.integral_limit);
  const float de = (s.has_previous && dt_s > 0.0f) ? (e - s.previous_error) / dt_s : 0.0f;
  s.previous_error = e;
  s.has_previous = true;
  const float out =
      std::clamp(c.kp * e + c.ki * s.integral + c.kd * de, -c.output_limit, c.output_limit);
  s.smoothed_steer = c.smoothing * s.smoothed_steer + (1.0f - c.smoothing) * out;
  return s.smoothed_steer;
}

float PhototaxisPid::relax() {
  State& s = state_;
  s.integral = 0.0f;
  s.previous_error = 0.0f;
  s.has_previous = false;
  s.smoothed_steer = config_.smoothing * s.smoothed_steer;
  return s.smoothed_steer;
}

bool LightMemory::update(float yaw_rad, float heading, float brightness, float dt_s) {
  const Config& c = config_;
  State& s = state_;
  if (brightness > c.min_brightness) {
    s.has_direction = true;
    s.remembering = false;
    s.target_yaw_rad =
        wrap_angle(yaw_rad + c.bearing_per_heading_rad * std::clamp(heading, -1.0f, 1.0f));
    s.remaining_s = c.hold_s;
    return false;
  }
  if (!s.has_direction) return false;
  s.remaining_s -= dt_s;
  if (s.remaining_s < 0.0f) {
    // Forgotten: the next light starts afresh.
    s = State{};
    return false;
  }
  s.remembering = true;
  return true;
}

void VorSteeringConfig::validate() const {
  ConfigCheck("vor")
      .finite_non_negative("gain", gain)
      .in_range("smoothing", smoothing, 0, 1)
      .non_negative("max_output", max_output)
      .non_negative("dead_zone", dead_zone)
      .non_negative("min_upright", min_upright)
      .finite_non_negative("damping", damping)
      .positive("min_cpg_weight", min_cpg_weight);
}

void PhototaxisPidConfig::validate() const {
  ConfigCheck("phototaxis")
      .non_negative("min_brightness", min_brightness)
      .finite_non_negative("setpoint_gain_deg", setpoint_gain_deg)
      .non_negative("offset_dead_zone", offset_dead_zone)
      .finite_non_negative("kp", kp)
      .finite_non_negative("ki", ki)
      .finite_non_negative("kd", kd)
      .non_negative("integral_limit", integral_limit)
      .non_negative("output_limit", output_limit)
      .in_range("smoothing", smoothing, 0, 1);
}

void LightMemoryConfig::validate() const {
  ConfigCheck("light_memory")
      .non_negative("min_brightness", min_brightness)
      .non_negative("hold_s", hold_s)
      .finite_non_negative("bearing_per_heading_rad", bearing_per_heading_rad);
}

}  // namespace flocke
