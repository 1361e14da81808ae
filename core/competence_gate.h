// The competence gate: how much of the motor command the CPG keeps (w) and how much the
// learnt brain earns (decisions 1 and 8), and the blend of all motor contributions.
#pragma once

#include "core/body_conventions.h"

namespace flocke {

struct CompetenceGateConfig {
  // Competence follows min(1, streak / ramp_steps) at `tracking_rate` per step: a fresh
  // brain under stable motion reaches 0.57 at about 1,500 steps and 0.99 at about 2,500
  // (the bridge's 0.001 took 5,800, against Paper 2's "1.0 at 2,000").
  int ramp_steps = 2000;
  float tracking_rate = 0.005f;
  float upright_threshold = 0.5f;  // stable = upright above this and not fallen
  int streak_loss_per_fall = 5;    // a fallen step costs this many stable steps
  float competence_loss_per_fall = 0.003f;
  // Competence judges the actor (decision 10a): its target is the least of the stable
  // streak's ramp, how well the body moves (forward speed EMA / moving_speed_m_s) and the
  // actor's skill (its in-phase projection on the CPG's command / actor_skill_full), so a
  // silenced actor or a robot standing still never becomes competent. A body that cannot
  // measure its speed (hardware: NaN) is judged on the streak and the skill.
  float moving_speed_m_s = 0.02f;
  float velocity_smoothing = 0.01f;  // speed EMA weight of the new step
  float actor_skill_full = 0.7f;
  float skill_smoothing = 0.01f;
  float max_speed_m_s = 5.0f;  // a faster reading is clamped (no body here runs 5 m/s)
  // w = max(floor, start - slope * competence): 90 % CPG fresh, 40 % at full competence.
  float cpg_weight_start = 0.90f;
  float cpg_weight_slope = 0.50f;
  float cpg_weight_floor = 0.40f;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

struct CompetenceGateState {
  float competence = 0.0f;
  int stable_streak = 0;
  float velocity_ema_m_s = 0.0f;
  float actor_skill = 0.0f;  // EMA of the actor's projection on the CPG, in [0, 1]
};

class CompetenceGate {
 public:
  explicit CompetenceGate(const CompetenceGateConfig& config = {}) : config_(config) {}

  // `forward_velocity_m_s` may be NaN (not measured); `actor_projection` is
  // <actor, cpg> / <cpg, cpg> this step, or NaN when the CPG commands nothing.
  void update(float upright, bool fallen, float forward_velocity_m_s, float actor_projection);
  float competence() const { return state_.competence; }
  float cpg_weight() const;
  // How much of the hand-over is still the CPG's: 1 at the fresh weight, 0 at the floor.
  float cpg_share() const;

  const CompetenceGateState& state() const { return state_; }
  CompetenceGateState& mutable_state() { return state_; }

 private:
  CompetenceGateConfig config_;
  CompetenceGateState state_;
};

enum class BlendMode : int {
  // u = w CPG + (1 - w) actor + corr + reflex (decision 1, the default)
  kAdditive = 0,
  // u = w CPG + (1 - w) actor + reflex: Paper 2's (1 - a) CPG + a SNN, no correction
  kLinear = 1,
};

// Writes the clipped motor command.
void blend_motor_command(BlendMode mode, float cpg_weight, const JointArray& cpg,
                         const JointArray& actor, const JointArray& correction,
                         const JointArray& reflex, MotorCommand& command);

}  // namespace flocke
