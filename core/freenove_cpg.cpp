// FreenoveCpg: diagonal-pair foot paths through the Freenove IK.
#include "core/freenove_cpg.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {
namespace {
constexpr float kTwoPi = 6.28318531f;
constexpr float kPi = 3.14159265f;

float wrap_phase(float phase) {
  phase = std::fmod(phase, kTwoPi);
  return phase < 0.0f ? phase + kTwoPi : phase;
}
}  // namespace

FreenoveCpg::FreenoveCpg(const FreenoveCpgConfig& config) : config_(config), ik_(config.ik) {
  reset();
}

void FreenoveCpg::reset() {
  state_ = State{};
  state_.phase_rad = wrap_phase(config_.initial_phase_rad);
}

float FreenoveCpg::intensity(const CpgDrive& drive) {
  return std::max(0.0f, drive.amplitude_scale) * std::clamp(drive.inhibition, 0.0f, 1.0f);
}

float FreenoveCpg::side_factor(int leg, const CpgDrive& drive) const {
  const float steer = std::clamp(drive.steer, -config_.max_steer, config_.max_steer);
  // The reference's (1 + s) on the left is for its + = right steering; ours is + = left.
  return 1.0f - side_sign(leg) * steer;
}

FootPointMm FreenoveCpg::foot_target(int leg, const CpgDrive& drive) const {
  const FreenoveCpgConfig& c = config_;
  // FL and RR at phi, FR and RL half a cycle later.
  const bool first_pair = leg == kFrontLeft || leg == kRearRight;
  const float psi = state_.phase_rad + (first_pair ? 0.0f : kPi);
  const float stride = std::floor(c.stride_mm * c.speed) * intensity(drive);
  const float lift = std::floor(c.lift_mm * c.speed) * intensity(drive);
  FootPointMm p = ik_.stand_point(leg);
  p.x_mm += stride * side_factor(leg, drive) * std::cos(psi);
  p.y_mm = std::min(p.y_mm, p.y_mm + lift * std::sin(psi));
  return p;
}

// The stride and lift scale with the intensity and the stride with the side's steering;
// through the IK the joints follow them only roughly, so this is the gain of the stride.
void FreenoveCpg::brainstem_gain(const CpgDrive& drive, JointArray& gain) const {
  for (int leg = 0; leg < kLegCount; ++leg) {
    const float leg_gain = intensity(drive) * side_factor(leg, drive);
    for (int kind = 0; kind < kJointsPerLeg; ++kind) gain[joint_index(leg, kind)] = leg_gain;
  }
}

void FreenoveCpg::step(const CpgDrive& drive, float dt_s, JointArray& out) {
  const FreenoveCpgConfig& c = config_;
  const float direction = drive.reverse ? -1.0f : 1.0f;
  state_.phase_rad = wrap_phase(state_.phase_rad + direction * kTwoPi * c.frequency_hz * c.speed *
                                                       drive.frequency_scale * dt_s);
  for (int leg = 0; leg < kLegCount; ++leg) {
    const FreenoveLegAngles angles = ik_.solve(foot_target(leg, drive));
    const std::array<float, kJointsPerLeg> offsets = ik_.joint_offsets_rad(leg, angles);
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      out[joint_index(leg, kind)] = std::clamp(offsets[kind] / c.units.of(kind), -1.0f, 1.0f);
    }
  }
}

void FreenoveCpgConfig::validate() const {
  ConfigCheck("freenove_cpg")
      .finite_non_negative("frequency_hz", frequency_hz)
      .finite_non_negative("speed", speed)
      .finite_non_negative("stride_mm", stride_mm)
      .finite_non_negative("lift_mm", lift_mm)
      .finite("initial_phase_rad", initial_phase_rad)
      .in_range("max_steer", max_steer, 0, 1)
      .positive("units.yaw_rad", units.yaw_rad)
      .positive("units.pitch_rad", units.pitch_rad)
      .positive("units.knee_rad", units.knee_rad);
  ik.validate("freenove_cpg.ik");
}

}  // namespace flocke
