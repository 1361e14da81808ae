// Competence gate dynamics and the motor blend.
#include "core/competence_gate.h"

#include <algorithm>
#include <cmath>

#include "core/config_check.h"

namespace flocke {

void CompetenceGate::update(float upright, bool fallen, float forward_velocity_m_s,
                            float actor_projection) {
  auto& s = state_;
  const bool speed_known = std::isfinite(forward_velocity_m_s);
  if (speed_known) {
    // Clamped, so a crafted 1e38 cannot overflow the EMA into inf - inf.
    const float v = std::clamp(forward_velocity_m_s, -config_.max_speed_m_s, config_.max_speed_m_s);
    s.velocity_ema_m_s += config_.velocity_smoothing * (v - s.velocity_ema_m_s);
  }
  if (std::isfinite(actor_projection)) {
    s.actor_skill +=
        config_.skill_smoothing *
        (std::clamp(actor_projection / config_.actor_skill_full, 0.0f, 1.0f) - s.actor_skill);
  }
  const bool stable = !fallen && upright > config_.upright_threshold;
  if (stable) {
    s.stable_streak = std::min(s.stable_streak + 1, config_.ramp_steps);
  } else {
    s.stable_streak = std::max(0, s.stable_streak - config_.streak_loss_per_fall);
  }
  const float moving =
      speed_known ? std::clamp(s.velocity_ema_m_s / config_.moving_speed_m_s, 0.0f, 1.0f) : 1.0f;
  const float target =
      std::min({static_cast<float>(s.stable_streak) / static_cast<float>(config_.ramp_steps),
                moving, s.actor_skill});
  s.competence += config_.tracking_rate * (target - s.competence);
  if (fallen) s.competence -= config_.competence_loss_per_fall;
  s.competence = std::clamp(s.competence, 0.0f, 1.0f);
}

float CompetenceGate::cpg_weight() const {
  return std::max(config_.cpg_weight_floor,
                  config_.cpg_weight_start - config_.cpg_weight_slope * state_.competence);
}

float CompetenceGate::cpg_share() const {
  const float span = config_.cpg_weight_start - config_.cpg_weight_floor;
  return span > 0.0f ? (cpg_weight() - config_.cpg_weight_floor) / span : 0.0f;
}

void blend_motor_command(BlendMode mode, float cpg_weight, const JointArray& cpg,
                         const JointArray& actor, const JointArray& correction,
                         const JointArray& reflex, MotorCommand& command) {
  const float correction_share = mode == BlendMode::kAdditive ? 1.0f : 0.0f;
  for (int j = 0; j < kMotorCount; ++j) {
    const float u = cpg_weight * cpg[j] + (1.0f - cpg_weight) * actor[j] +
                    correction_share * correction[j] + reflex[j];
    // A servo never gets NaN: a non-finite sum (a broken input upstream) commands stand.
    command.u[j] = std::isfinite(u) ? std::clamp(u, -1.0f, 1.0f) : 0.0f;
  }
}

void CompetenceGateConfig::validate() const {
  ConfigCheck("gate")
      .at_least("ramp_steps", ramp_steps, 1)
      .in_range("tracking_rate", tracking_rate, 0, 1)
      .non_negative("upright_threshold", upright_threshold)
      .at_least("streak_loss_per_fall", streak_loss_per_fall, 0)
      .in_range("competence_loss_per_fall", competence_loss_per_fall, 0, 1)
      .positive("moving_speed_m_s", moving_speed_m_s)
      .in_range("velocity_smoothing", velocity_smoothing, 0, 1)
      .positive("actor_skill_full", actor_skill_full)
      .in_range("skill_smoothing", skill_smoothing, 0, 1)
      .positive("max_speed_m_s", max_speed_m_s)
      .in_range("cpg_weight_start", cpg_weight_start, 0, 1)
      .finite_non_negative("cpg_weight_slope", cpg_weight_slope)
      .in_range("cpg_weight_floor", cpg_weight_floor, 0, 1)
      .not_above("cpg_weight_floor", cpg_weight_floor, "cpg_weight_start", cpg_weight_start);
}

}  // namespace flocke
