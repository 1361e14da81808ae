// SpinalCpg: steered sine CPG with amplitude maturation.
#include "core/spinal_cpg.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {
constexpr float kTwoPi = 6.28318531f;

float wrap_phase(float phase) {
  phase = std::fmod(phase, kTwoPi);
  return phase < 0.0f ? phase + kTwoPi : phase;
}
}  // namespace

SpinalCpg::SpinalCpg(const SpinalCpgConfig& config) : config_(config) {}

float SpinalCpg::amplitude(const CpgDrive& drive) const {
  const float maturity = std::min({1.0f, std::max(0.0f, drive.maturity_limit),
                                   static_cast<float>(state_.maturation_step) /
                                       static_cast<float>(std::max(1, config_.maturation_steps))});
  const float base =
      config_.amplitude_start + (config_.amplitude_mature - config_.amplitude_start) * maturity;
  const float arousal =
      config_.norepinephrine_base + config_.norepinephrine_gain * drive.norepinephrine;
  return base * arousal * std::max(0.0f, drive.amplitude_scale);
}

// Inhibition shortens both strides and steering makes them differ by 2 |steer|: the
// outside stride grows up to the full one, beyond that the inside one shortens (a stride
// longer than full does not turn this body), down to pivoting on the inside legs (stepping
// them backwards turns it the wrong way).
SpinalCpg::Strides SpinalCpg::stride_lengths(const CpgDrive& drive) const {
  const float steer = std::clamp(drive.steer, -config_.max_steer, config_.max_steer);
  const float inhibition = std::clamp(drive.inhibition, 0.0f, 1.0f);
  Strides strides;
  strides.steer = steer;
  strides.outer = std::min(1.0f, inhibition + std::abs(steer));
  strides.inner = std::max(0.0f, strides.outer - 2.0f * std::abs(steer));
  return strides;
}

void SpinalCpg::brainstem_gain(const CpgDrive& drive, JointArray& gain) const {
  const Strides strides = stride_lengths(drive);
  const float inhibition = std::clamp(drive.inhibition, 0.0f, 1.0f);
  for (int leg = 0; leg < kLegCount; ++leg) {
    gain[joint_index(leg, kYaw)] = inhibition;
    gain[joint_index(leg, kPitch)] = strides.of(leg);
    gain[joint_index(leg, kKnee)] = strides.of(leg);
  }
}

void SpinalCpg::step(const CpgDrive& drive, float dt_s, JointArray& out) {
  const SpinalCpgConfig& c = config_;
  const float direction = drive.reverse ? -1.0f : 1.0f;
  state_.phase_rad = wrap_phase(state_.phase_rad +
                                direction * kTwoPi * c.frequency_hz * drive.frequency_scale * dt_s);

  const float a = amplitude(drive);
  const float inhibition = std::clamp(drive.inhibition, 0.0f, 1.0f);
  const Strides strides = stride_lengths(drive);
  for (int leg = 0; leg < kLegCount; ++leg) {
    const float psi = state_.phase_rad + kTwoPi * c.phase_offset_cycles[leg];
    const float s = std::sin(psi);
    const float co = std::cos(psi);
    // The reference lengthens the left stride for its + = right steering; ours is + = left.
    const float stride = strides.of(leg);
    // Rearward half (pitch < 0) is the stance push.
    const float excursion = s > 0.0f ? c.stance_gain : c.swing_gain;
    out[joint_index(leg, kYaw)] =
        std::clamp(c.abduction_amplitude * a * inhibition * s, -1.0f, 1.0f);
    out[joint_index(leg, kPitch)] =
        std::clamp(-c.hip_amplitude * a * stride * excursion * s, -1.0f, 1.0f);
    out[joint_index(leg, kKnee)] =
        std::clamp(-c.knee_amplitude * a * std::abs(stride) * co, -1.0f, 1.0f);
  }
  if (state_.maturation_step < c.maturation_steps) ++state_.maturation_step;
}

void SpinalCpgConfig::validate() const {
  ConfigCheck check("spinal_cpg");
  check.finite_non_negative("frequency_hz", frequency_hz)
      .finite_non_negative("hip_amplitude", hip_amplitude)
      .finite_non_negative("knee_amplitude", knee_amplitude)
      .finite_non_negative("abduction_amplitude", abduction_amplitude)
      .finite_non_negative("amplitude_start", amplitude_start)
      .finite_non_negative("amplitude_mature", amplitude_mature)
      .at_least("maturation_steps", maturation_steps, 0)
      .finite_non_negative("norepinephrine_base", norepinephrine_base)
      .finite_non_negative("norepinephrine_gain", norepinephrine_gain)
      .finite_non_negative("stance_gain", stance_gain)
      .finite_non_negative("swing_gain", swing_gain)
      .in_range("max_steer", max_steer, 0, 1);
  for (std::size_t leg = 0; leg < phase_offset_cycles.size(); ++leg) {
    check.finite("phase_offset_cycles[" + std::to_string(leg) + "]", phase_offset_cycles[leg]);
  }
}

}  // namespace flocke
