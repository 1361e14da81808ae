// Steering towards targets: the visual orienting reflex (VOR) for a seen target, the
// phototaxis PID on the IMU yaw, and the light memory that keeps the robot on course for
// a while after the light is lost (reference §6). Steer > 0 turns left everywhere; a
// heading is (target angle - yaw) / pi, > 0 = target on the left (body_conventions.h).
//
// Phototaxis, one control step:
//   const bool remembering = memory.update(yaw, heading, brightness, dt);
//   steer = remembering ? pid.steer_to_yaw(memory.target_yaw(), yaw, dt)
//                       : pid.update(yaw, heading, brightness, dt);
#pragma once

#include <numbers>

namespace flocke {

// Angle wrapped to [-pi, pi].
float wrap_angle(float angle_rad);

struct VorSteeringConfig {
  float gain = 0.45f;
  float smoothing = 0.6f;  // s <- smoothing s + (1 - smoothing) raw
  float max_output = 0.55f;
  float dead_zone = 0.05f;   // |heading| below this: no command
  float min_upright = 0.5f;  // below: off (the output decays to 0)
  // D term: damping * (change of heading this step). Positive damping brakes while the
  // heading closes (see the report: the reference's "- 0.5 dh" accelerated instead).
  float damping = 0.5f;
  float min_cpg_weight = 0.3f;  // raw / max(min_cpg_weight, w): the CPG carries the turn

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct VorSteeringState {
  float smoothed_steer = 0.0f;
  float previous_heading = 0.0f;
  bool has_previous = false;  // no D term on the first step
};

class VorSteering {
 public:
  using Config = VorSteeringConfig;
  using State = VorSteeringState;

  explicit VorSteering(const Config& config = {}) : config_(config) {}

  // heading in [-1, 1] (> 0 = target left), upright in [0, 1], cpg_weight = the gate's w,
  // gain_modulation = c of a cerebellar gain (1 + c), 0 = none. Returns the steer.
  float update(float heading, float upright, float cpg_weight, float gain_modulation = 0.0f);
  // No target in sight: the output decays to 0 and the heading history is dropped, so a
  // target that reappears gives no derivative kick.
  float relax();

  float steer() const { return state_.smoothed_steer; }
  void reset() { state_ = State{}; }

  const Config& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  Config config_;
  State state_;
};

// Brightness above which the light counts as seen, for the PID and the light memory alike
// (one threshold, so the memory takes over exactly when the PID lets go).
inline constexpr float kLightSeenBrightness = 0.02f;

// The PID works on the yaw error in degrees, as the reference's limits imply: an output
// clip of 0.6 and an integral clamp of 30 would be unreachable (and Kp 0.08 inert) per
// radian, where a 31-degree set point gives at most 0.04.
struct PhototaxisPidConfig {
  float min_brightness = kLightSeenBrightness;
  // Set point yaw* = yaw + setpoint_gain * o, o = clip(heading, +-1) * brightness.
  float setpoint_gain_deg = 31.0f;
  float offset_dead_zone = 0.05f;  // |o| below this counts as straight ahead
  float kp = 0.08f;                // per degree
  float ki = 0.005f;               // per degree second
  float kd = 0.02f;                // per degree per second
  float integral_limit = 30.0f;    // degree seconds
  float output_limit = 0.6f;
  float smoothing = 0.7f;  // s <- smoothing s + (1 - smoothing) out

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct PhototaxisPidState {
  float integral = 0.0f;        // of the yaw error, degree seconds
  float previous_error = 0.0f;  // degrees
  bool has_previous = false;    // no D term on the first step towards a target
  float smoothed_steer = 0.0f;
};

class PhototaxisPid {
 public:
  using Config = PhototaxisPidConfig;
  using State = PhototaxisPidState;

  explicit PhototaxisPid(const Config& config = {}) : config_(config) {}

  // Steers towards the light while it is visible (brightness > min_brightness), else
  // relax(). yaw in rad (IMU), heading and brightness from the light sensor, dt in s.
  float update(float yaw_rad, float heading, float brightness, float dt_s);
  // Steers to hold a given yaw (the light memory's target).
  float steer_to_yaw(float target_yaw_rad, float yaw_rad, float dt_s);
  // No target: clears the integrator, the output decays to 0.
  float relax();

  // o = clip(heading, +-1) * brightness, 0 inside the dead zone.
  static float light_offset(const Config& config, float heading, float brightness);

  float steer() const { return state_.smoothed_steer; }
  void reset() { state_ = State{}; }

  const Config& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  Config config_;
  State state_;
};

struct LightMemoryConfig {
  float min_brightness = kLightSeenBrightness;
  float hold_s = 10.0f;  // control time the last direction is kept
  // Remembered direction = yaw + bearing_per_heading * heading: pi is the light's bearing
  // by the heading convention (the reference kept yaw + 31 deg * heading).
  float bearing_per_heading_rad = std::numbers::pi_v<float>;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct LightMemoryState {
  bool has_direction = false;  // a direction was seen and not yet forgotten
  bool remembering = false;    // the light is lost and the direction is held
  float target_yaw_rad = 0.0f;
  float remaining_s = 0.0f;  // hold time left
};

class LightMemory {
 public:
  using Config = LightMemoryConfig;
  using State = LightMemoryState;

  explicit LightMemory(const Config& config = {}) : config_(config) {}

  // Call every step. While the light is visible it records the direction and returns
  // false; once it is lost, returns true for hold_s of control time, then forgets.
  bool update(float yaw_rad, float heading, float brightness, float dt_s);

  bool remembering() const { return state_.remembering; }
  float target_yaw() const { return state_.target_yaw_rad; }
  void reset() { state_ = State{}; }

  const Config& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  Config config_;
  State state_;
};

}  // namespace flocke
