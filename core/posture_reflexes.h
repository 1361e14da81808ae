// Spinal posture reflexes: the vestibulospinal tilt correction, the righting chain (a
// posture state machine from supine to standing) and crossed extension, summed into joint
// offsets and scaled by the mass- and tilt-dependent reflex gain k_r (reference §5, §6).
#pragma once

#include "core/body_conventions.h"

namespace flocke {

// The posture chain (Magnus' righting reflexes). Each state has its own reflex pattern.
enum class Posture : int {
  kSupine = 0,        // on the back: extend all legs, then rhythmic kicks
  kRolling = 1,       // asymmetric push from back to belly
  kProne = 2,         // on the belly: Landau extension, front legs first
  kPushingUp = 3,     // full extensor thrust
  kCrouching = 4,     // legs under the body, gentle extension
  kRising = 5,        // final extension to stand
  kStanding = 6,      // vestibulospinal correction + crossed extension
  kWalking = 7,       // standing and moving: gentler corrections
  kDestabilized = 8,  // was standing, now tilting: strong corrections, wider stance
};

struct PostureReflexConfig {
  // k_r = (base + span * min(1, (1 - up)^2 / tilt_norm)) * body mass / reference_mass.
  float reference_mass_kg = 20.0f;
  float gain_base = 0.15f;
  float gain_span = 0.75f;
  float gain_tilt_norm = 0.49f;  // (1 - 0.3)^2: full gain at the fall threshold R_zz 0.3

  // Posture thresholds on R_zz (the body z axis' vertical component, 1 level, < 0 on
  // the back); the reference's values.
  float supine_below = 0.0f;
  float prone_below = 0.35f;
  float crouch_below = 0.70f;
  float standing_from = 0.85f;
  float walking_speed_m_s = 0.02f;

  // Durations in control steps (the reference ran at 200 Hz).
  int min_steps_per_state = 20;  // no state is left before this many steps
  int rolling_steps = 80;        // a roll is not interrupted before this
  int pushing_up_steps = 200;    // nor a push-up
  int rising_steps = 150;        // nor rising
  int kick_onset_steps = 30;     // supine: kicks start after this many steps

  // Pattern gains (MotorCommand units before k_r).
  float tlr_gain = 1.0f;       // supine extension
  float righting_gain = 0.9f;  // rolling, crouching, rising
  float extensor_gain = 0.8f;  // prone, pushing up
  float crossed_gain = 0.4f;   // crossed extension
  float kick_frequency_hz = 2.5f;
  float kick_amplitude = 0.7f;

  // Vestibulospinal: knee offset per unit of normalised tilt; tilt is normalised as
  // (|angle| - dead_zone) / (full_scale - dead_zone), clipped to [0, 1].
  float vestibular_gain = 0.3f;
  float vestibular_dead_zone_rad = 0.05f;
  float vestibular_full_scale_rad = 0.3f;
  // Per-state multipliers of the vestibulospinal correction.
  float vestibular_standing = 0.5f;  // gentle while standing or walking
  float vestibular_righting = 1.0f;  // crouching and rising
  float vestibular_destabilized = 2.0f;

  // Crossed extension: when one knee is flexed more than its partner by more than the
  // threshold, the partner extends, ramping to full over `crossed_ramp_rad`.
  bool crossed_diagonal = true;  // partner FL-RR, FR-RL (reference); false: FL-FR, RL-RR
  float crossed_threshold_rad = 0.08f;
  float crossed_ramp_rad = 0.2f;
  float crossed_amount = 0.2f;
  float crossed_walking = 0.5f;  // multiplier while walking

  // The primitive reflexes fade as the cerebellum matures: 1 before fade_start total
  // steps, linearly to fade_min at fade_end, fade_min after.
  int fade_start_steps = 50000;
  int fade_end_steps = 500000;
  float fade_min = 0.1f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct PostureReflexState {
  Posture posture = Posture::kStanding;  // a session starts standing
  int steps_in_posture = 0;     // steps this posture has produced the output, current included
  int total_steps = 0;          // for the fade; saturates at fade_end_steps
  float kick_phase_rad = 0.0f;  // supine kick oscillator
  float roll_direction = 1.0f;  // +1: roll over the right side (roll > 0), -1: left
};

class PostureReflexes {
 public:
  using Config = PostureReflexConfig;
  using State = PostureReflexState;

  // The body's mass scales every reflex (it is the body's, not a tuning).
  explicit PostureReflexes(const Config& config = {}, float body_mass_kg = kFreenoveMassKg)
      : config_(config), body_mass_kg_(body_mass_kg) {}

  // One control step: returns the reflex offsets per actuator in MotorCommand units
  // (anatomical convention, each in [-1, 1]), already scaled by k_r. Reads roll, pitch,
  // knee angles, forward velocity and dt_s.
  JointArray update(const Sensors& sensors);

  // R_zz of a ZYX (yaw-pitch-roll) orientation: cos(roll) cos(pitch).
  static float vertical_from_imu(float roll_rad, float pitch_rad);
  // k_r for a given R_zz and body mass.
  static float reflex_gain(const Config& config, float body_mass_kg, float vertical);
  // The fade multiplier after `total_steps` steps.
  static float fade(const Config& config, int total_steps);

  Posture posture() const { return state_.posture; }
  void reset() { state_ = State{}; }

  const Config& config() const { return config_; }
  float body_mass_kg() const { return body_mass_kg_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  void advance_posture(float vertical, float roll_rad, float speed_m_s);

  Config config_;
  float body_mass_kg_;
  State state_;
};

}  // namespace flocke
