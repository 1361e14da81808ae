// Spinal posture reflexes: state machine, per-state patterns, vestibulospinal correction,
// crossed extension and the k_r scaling.
#include "core/posture_reflexes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/config_check.h"

namespace flocke {
namespace {

constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;
constexpr int kStepCap = 1 << 30;  // counters saturate here instead of overflowing

bool is_front_leg(int leg) { return leg == kFrontLeft || leg == kFrontRight; }

// Signed tilt in [-1, 1] with a soft dead zone, so the correction starts from zero.
float normalise_tilt(float angle, float dead_zone, float full_scale) {
  const float span = std::max(full_scale - dead_zone, 1e-6f);
  const float magnitude = std::clamp((std::fabs(angle) - dead_zone) / span, 0.0f, 1.0f);
  return std::copysign(magnitude, angle);
}

// Knee offsets that lengthen the legs on the low side and shorten them on the high side.
// roll > 0 = right side down, pitch > 0 = nose down; knee + = flexion (a shorter leg).
void add_vestibulospinal(const PostureReflexConfig& c, float roll, float pitch, float gain,
                         JointArray& out) {
  const float r = normalise_tilt(roll, c.vestibular_dead_zone_rad, c.vestibular_full_scale_rad);
  const float p = normalise_tilt(pitch, c.vestibular_dead_zone_rad, c.vestibular_full_scale_rad);
  for (int leg = 0; leg < kLegCount; ++leg) {
    const float lowness = -side_sign(leg) * r + (is_front_leg(leg) ? p : -p);
    out[joint_index(leg, kKnee)] -= gain * c.vestibular_gain * lowness;
  }
}

// One knee flexed beyond its partner: the partner extends to carry the load.
void add_crossed_extension(const PostureReflexConfig& c, const JointArray& q, float gain,
                           JointArray& out) {
  static constexpr int kDiagonal[2][2] = {{kFrontLeft, kRearRight}, {kFrontRight, kRearLeft}};
  static constexpr int kContralateral[2][2] = {{kFrontLeft, kFrontRight}, {kRearLeft, kRearRight}};
  const auto& use = c.crossed_diagonal ? kDiagonal : kContralateral;
  const float ramp = std::max(c.crossed_ramp_rad, 1e-6f);
  for (const auto& pair : use) {
    const int a = joint_index(pair[0], kKnee);
    const int b = joint_index(pair[1], kKnee);
    const float diff = q[a] - q[b];  // > 0: a is the more flexed
    const float excess = std::clamp((std::fabs(diff) - c.crossed_threshold_rad) / ramp, 0.0f, 1.0f);
    out[diff > 0.0f ? b : a] -= gain * c.crossed_amount * excess;
  }
}

void extend_knees(float amount, JointArray& out) {
  for (int leg = 0; leg < kLegCount; ++leg) out[joint_index(leg, kKnee)] -= amount;
}

}  // namespace

float PostureReflexes::vertical_from_imu(float roll_rad, float pitch_rad) {
  return std::cos(roll_rad) * std::cos(pitch_rad);
}

float PostureReflexes::reflex_gain(const Config& c, float body_mass_kg, float vertical) {
  const float lean = 1.0f - vertical;
  const float tilt = std::min(1.0f, lean * lean / c.gain_tilt_norm);
  return (c.gain_base + c.gain_span * tilt) * body_mass_kg / c.reference_mass_kg;
}

float PostureReflexes::fade(const Config& c, int total_steps) {
  if (total_steps <= c.fade_start_steps) return 1.0f;
  if (total_steps >= c.fade_end_steps) return c.fade_min;
  const float progress = static_cast<float>(total_steps - c.fade_start_steps) /
                         static_cast<float>(c.fade_end_steps - c.fade_start_steps);
  return 1.0f - progress * (1.0f - c.fade_min);
}

void PostureReflexes::advance_posture(float vertical, float roll_rad, float speed_m_s) {
  const Config& c = config_;
  State& s = state_;
  const Posture current = s.posture;
  const int steps = s.steps_in_posture;

  // Hysteresis against jitter: every state holds for a minimum number of steps.
  if (steps < c.min_steps_per_state) {
    if (s.steps_in_posture < kStepCap) ++s.steps_in_posture;
    return;
  }

  Posture next;
  if (vertical < c.supine_below) {
    next = (current == Posture::kRolling && steps < c.rolling_steps) ? Posture::kRolling
                                                                     : Posture::kSupine;
  } else if (vertical < c.prone_below) {
    next = (current == Posture::kPushingUp && steps < c.pushing_up_steps) ? Posture::kPushingUp
                                                                          : Posture::kProne;
  } else if (vertical < c.crouch_below) {
    next = (current == Posture::kRising && steps < c.rising_steps) ? Posture::kRising
                                                                   : Posture::kCrouching;
  } else if (vertical < c.standing_from) {
    const bool was_up = current == Posture::kStanding || current == Posture::kWalking ||
                        current == Posture::kDestabilized;
    next = was_up ? Posture::kDestabilized : Posture::kRising;
  } else {
    next = std::fabs(speed_m_s) > c.walking_speed_m_s ? Posture::kWalking : Posture::kStanding;
  }

  // The chain moves on by itself once a state has been held: back -> roll,
  // belly -> push up, crouch -> rise.
  if (next == current) {
    if (current == Posture::kSupine) next = Posture::kRolling;
    if (current == Posture::kProne) next = Posture::kPushingUp;
    if (current == Posture::kCrouching) next = Posture::kRising;
  }

  if (next != current) {
    s.posture = next;
    s.steps_in_posture = 0;
    if (next == Posture::kSupine) s.kick_phase_rad = 0.0f;
    // Roll over the side that is already lower (roll > 0: the right side).
    if (next == Posture::kRolling) s.roll_direction = roll_rad >= 0.0f ? 1.0f : -1.0f;
  }
  if (s.steps_in_posture < kStepCap) ++s.steps_in_posture;
}

JointArray PostureReflexes::update(const Sensors& sensors) {
  const Config& c = config_;
  const float roll = sensors.roll_rad;
  const float pitch = sensors.pitch_rad;
  const float vertical = vertical_from_imu(roll, pitch);

  advance_posture(vertical, roll, sensors.forward_velocity_m_s);
  State& s = state_;
  const float f = fade(c, s.total_steps);
  if (s.total_steps < c.fade_end_steps) ++s.total_steps;

  JointArray raw{};
  switch (s.posture) {
    case Posture::kSupine: {
      const float g = c.tlr_gain * f;
      extend_knees(0.5f * g, raw);
      s.kick_phase_rad =
          std::fmod(s.kick_phase_rad + kTwoPi * c.kick_frequency_hz * sensors.dt_s, kTwoPi);
      if (s.steps_in_posture > c.kick_onset_steps) {
        // Diagonal pairs kick together, the pairs in anti-phase; effort grows with time.
        constexpr float kLegPhase[kLegCount] = {0.0f, std::numbers::pi_v<float>,
                                                std::numbers::pi_v<float>, 0.0f};
        const float stress = std::min(1.5f, 1.0f + 0.002f * static_cast<float>(s.steps_in_posture));
        const float k = c.kick_amplitude * f * stress;
        for (int leg = 0; leg < kLegCount; ++leg) {
          const float phase = s.kick_phase_rad + kLegPhase[leg];
          raw[joint_index(leg, kPitch)] += 0.8f * k * std::sin(phase);
          raw[joint_index(leg, kKnee)] += 0.6f * k * std::cos(phase);
        }
      }
      break;
    }
    case Posture::kRolling: {
      // The high-side legs extend and swing across towards the low side, shifting the
      // mass over it; the low-side legs tuck in so they do not block the roll.
      const float g = c.righting_gain * f;
      const bool right_low = s.roll_direction > 0.0f;
      for (int leg = 0; leg < kLegCount; ++leg) {
        const bool high = is_left_leg(leg) == right_low;
        if (high) {
          raw[joint_index(leg, kKnee)] -= 0.7f * g;
          raw[joint_index(leg, kYaw)] -= 0.5f * g;  // foot inward, across the body
        } else {
          raw[joint_index(leg, kKnee)] += 0.4f * g;
        }
      }
      break;
    }
    case Posture::kProne: {
      // Landau: push the trunk up, front legs first, harder the flatter the body lies.
      const float g = c.extensor_gain * f;
      const float urgency = std::clamp((c.prone_below - vertical) / 0.3f, 0.3f, 1.0f);
      for (int leg = 0; leg < kLegCount; ++leg) {
        const float force = is_front_leg(leg) ? 1.0f : 0.6f;
        raw[joint_index(leg, kKnee)] -= 0.8f * g * urgency * force;
      }
      break;
    }
    case Posture::kPushingUp: {
      const float g = c.extensor_gain * f;
      extend_knees(1.0f * g, raw);
      for (int leg = 0; leg < kLegCount; ++leg) raw[joint_index(leg, kYaw)] += 0.3f * g;
      break;
    }
    case Posture::kCrouching:
      extend_knees(0.5f * c.righting_gain * f, raw);
      add_vestibulospinal(c, roll, pitch, c.vestibular_righting * f, raw);
      break;
    case Posture::kRising:
      extend_knees(0.7f * c.righting_gain * f, raw);
      add_vestibulospinal(c, roll, pitch, c.vestibular_righting * f, raw);
      break;
    case Posture::kStanding:
      add_vestibulospinal(c, roll, pitch, c.vestibular_standing * f, raw);
      add_crossed_extension(c, sensors.joint_angle_rad, c.crossed_gain * f, raw);
      break;
    case Posture::kWalking:
      add_vestibulospinal(c, roll, pitch, c.vestibular_standing * f, raw);
      add_crossed_extension(c, sensors.joint_angle_rad, c.crossed_gain * c.crossed_walking * f,
                            raw);
      break;
    case Posture::kDestabilized: {
      add_vestibulospinal(c, roll, pitch, c.vestibular_destabilized * f, raw);
      // Protective widening of the stance.
      const float g = c.righting_gain * f;
      for (int leg = 0; leg < kLegCount; ++leg) raw[joint_index(leg, kYaw)] += 0.3f * g;
      break;
    }
  }

  const float k_r = reflex_gain(c, body_mass_kg_, vertical);
  JointArray out;
  for (int j = 0; j < kMotorCount; ++j) {
    out[j] = std::clamp(k_r * std::clamp(raw[j], -1.0f, 1.0f), -1.0f, 1.0f);
  }
  return out;
}

void PostureReflexConfig::validate() const {
  ConfigCheck check("posture");
  check.positive("reference_mass_kg", reference_mass_kg)
      .finite("reference_mass_kg", reference_mass_kg)
      .finite_non_negative("gain_base", gain_base)
      .finite_non_negative("gain_span", gain_span)
      .positive("gain_tilt_norm", gain_tilt_norm);
  // Thresholds on R_zz in [-1, 1], tested lowest first.
  check.in_range("supine_below", supine_below, -1, 1)
      .in_range("prone_below", prone_below, -1, 1)
      .in_range("crouch_below", crouch_below, -1, 1)
      .in_range("standing_from", standing_from, -1, 1)
      .not_above("supine_below", supine_below, "prone_below", prone_below)
      .not_above("prone_below", prone_below, "crouch_below", crouch_below)
      .not_above("crouch_below", crouch_below, "standing_from", standing_from)
      .non_negative("walking_speed_m_s", walking_speed_m_s);
  check.at_least("min_steps_per_state", min_steps_per_state, 0)
      .at_least("rolling_steps", rolling_steps, 0)
      .at_least("pushing_up_steps", pushing_up_steps, 0)
      .at_least("rising_steps", rising_steps, 0)
      .at_least("kick_onset_steps", kick_onset_steps, 0);
  check.finite_non_negative("tlr_gain", tlr_gain)
      .finite_non_negative("righting_gain", righting_gain)
      .finite_non_negative("extensor_gain", extensor_gain)
      .finite_non_negative("crossed_gain", crossed_gain)
      .finite_non_negative("kick_frequency_hz", kick_frequency_hz)
      .finite_non_negative("kick_amplitude", kick_amplitude);
  check.finite_non_negative("vestibular_gain", vestibular_gain)
      .non_negative("vestibular_dead_zone_rad", vestibular_dead_zone_rad)
      .finite("vestibular_full_scale_rad", vestibular_full_scale_rad)
      .not_above("vestibular_dead_zone_rad", vestibular_dead_zone_rad, "vestibular_full_scale_rad",
                 vestibular_full_scale_rad)
      .finite_non_negative("vestibular_standing", vestibular_standing)
      .finite_non_negative("vestibular_righting", vestibular_righting)
      .finite_non_negative("vestibular_destabilized", vestibular_destabilized);
  check.non_negative("crossed_threshold_rad", crossed_threshold_rad)
      .non_negative("crossed_ramp_rad", crossed_ramp_rad)
      .finite_non_negative("crossed_amount", crossed_amount)
      .finite_non_negative("crossed_walking", crossed_walking);
  check.at_least("fade_start_steps", fade_start_steps, 0)
      .at_least("fade_end_steps", fade_end_steps, 0)
      .not_above("fade_start_steps", fade_start_steps, "fade_end_steps", fade_end_steps)
      .in_range("fade_min", fade_min, 0, 1);
}

}  // namespace flocke
