// The inferior olive (reference §3.1): turns body errors into 24 climbing-fibre
// strengths, one per Purkinje cell, as the max over its sources: balance (roll, pitch,
// height, yaw rate, lateral drift, vestibular acceleration), velocity, a learnt joint
// forward model, a learnt steering forward model (which also sets the VOR gain
// modulation) and obstacle proximity.
#pragma once

#include <array>
#include <cstdint>

#include "core/body_conventions.h"
#include "core/cerebellum.h"

namespace flocke {

struct InferiorOliveConfig {
  float cf_threshold = 0.05f;  // a normalised error below this sends no climbing fibre

  // Schedules, in control steps: olivary neurons fire in pulses so LTP has CF-silent
  // time to consolidate in between.
  int balance_period = 50;
  int velocity_period = 100;
  int forward_model_period = 50;
  int forward_model_phase = 25;  // offset from the balance pulse

  // Balance (angles in rad, rates in rad/s, velocities in m/s, heights in m).
  float roll_scale = 0.3f;
  float roll_gain = 0.5f;
  float pitch_scale = 0.3f;
  float pitch_gain = 0.3f;
  float low_height_fraction = 0.6f;  // error once the body is below this share of it
  float height_scale_m = 0.1f;
  float height_gain = 0.3f;
  float yaw_rate_scale = 1.0f;
  float yaw_rate_gain = 0.2f;
  float lateral_scale = 0.5f;
  float lateral_gain = 0.2f;
  float vestibular_decay = 0.85f;  // EMA of the angular acceleration between pulses
  float vestibular_scale = 2.0f;
  float vestibular_roll_gain = 0.4f;
  float vestibular_pitch_gain = 0.3f;

  // Velocity: "you should be moving".
  float desired_velocity_min = 0.15f;
  float desired_velocity_per_ne = 0.5f;
  float velocity_push_gain = 0.2f;
  float velocity_pull_gain = 0.05f;

  // Joint forward model: predicted joint change per step = k_j * previous command.
  float forward_gain_init = 0.02f;
  float forward_gain_rate = 0.001f;
  float forward_gain_min = 0.001f;
  float forward_gain_max = 0.5f;
  float forward_error_scale = 0.05f;  // rad of prediction error for a full CF
  float forward_cf_gain = 0.4f;

  // Steering forward model: predicted heading change per step = h * previous steer.
  float heading_gain_init = 0.01f;
  float heading_gain_rate = 0.0005f;
  float heading_gain_min = 0.001f;
  float heading_gain_max = 0.1f;
  float steer_min = 0.01f;  // no steering, no prediction
  float vor_decay = 0.95f;
  float vor_rate = 0.015f;
  float vor_limit = 0.5f;

  // Obstacle zones on the ultrasonic range (m).
  float collision_m = 0.10f;
  float danger_m = 0.30f;
  float warning_m = 0.80f;
  float collision_push = 0.9f;
  float collision_pull = 0.1f;
  float danger_gain = 0.7f;
  float danger_span_m = 0.20f;
  float danger_pull_ratio = 0.15f;
  float warning_gain = 0.4f;
  float warning_span_m = 0.5f;
  float warning_pull_ratio = 0.1f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

class InferiorOlive {
 public:
  // Everything that changes while the olive runs, for saving and restoring.
  struct State {
    ClimbingFibres climbing_fibre{};  // output of the last update
    JointArray forward_gain{};        // k_j, learnt
    JointArray previous_joint_angle{};
    float forward_error_mean = 0.0f;  // mean |error| of the last forward-model pulse
    std::array<float, 3> previous_angular_velocity{};  // at the last balance pulse
    std::array<float, 3> angular_acceleration_ema{};
    float vestibular_error = 0.0f;
    float previous_yaw = 0.0f;
    float heading_gain = 0.0f;      // h, learnt
    float navigation_error = 0.0f;  // predicted - actual heading change, last steering step
    float vor_modulation = 0.0f;    // c: the VOR steering is scaled by (1 + c)
    float obstacle_cf = 0.0f;       // strongest obstacle CF of the last update
    std::int32_t primed = 0;        // 1 once a previous sample exists
  };

  // `standing_height_m` is the body's (the low-height error's reference), not a tuning.
  explicit InferiorOlive(const InferiorOliveConfig& config = {},
                         float standing_height_m = kFreenoveStandingHeightM);

  // One control step. `previous_command` and `previous_steer` are what the brain sent
  // last step (they caused the change from the last sample to `sensors`); `step` is the
  // brain's step index, which sets the pulse schedule; `norepinephrine` raises the
  // desired velocity. Allocates nothing.
  const ClimbingFibres& update(const Sensors& sensors, const MotorCommand& previous_command,
                               float previous_steer, std::uint64_t step, float norepinephrine);

  // Episode boundary (the body was moved): forgets the previous samples, so the jump is
  // not taken for an error; keeps the learnt gains and the VOR modulation.
  void reset_episode();

  const ClimbingFibres& climbing_fibres() const { return state_.climbing_fibre; }
  float vor_modulation() const { return state_.vor_modulation; }
  float heading_gain() const { return state_.heading_gain; }
  const JointArray& forward_gain() const { return state_.forward_gain; }

  const InferiorOliveConfig& config() const { return config_; }
  float standing_height_m() const { return standing_height_m_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  void balance(const Sensors& sensors);
  void forward_model(const Sensors& sensors, const MotorCommand& previous_command);
  void navigation(const Sensors& sensors, float previous_steer);
  void obstacle(float range_m);

  InferiorOliveConfig config_;
  float standing_height_m_;
  State state_;
};

}  // namespace flocke
