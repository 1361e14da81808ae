// SpinalCpg: the steered sine central pattern generator (reference section 4, "SpinalCPG
// HEAD v0.5.0" with the trainer's configuration). Output in MotorCommand units, anatomical
// convention (body_conventions.h), steer > 0 turns left.
#pragma once

#include <array>

#include "core/body_conventions.h"
#include "core/cpg_drive.h"

namespace flocke {

struct SpinalCpgConfig {
  float frequency_hz = 1.0f;
  float hip_amplitude = 0.60f;
  float knee_amplitude = 0.50f;
  // The trainer's "abd 0.05" enters the published formula halved: abd = 0.025 A sin.
  float abduction_amplitude = 0.025f;
  // Base amplitude matures 0.50 -> 0.80 over the first 5,000 steps.
  float amplitude_start = 0.50f;
  float amplitude_mature = 0.80f;
  int maturation_steps = 5000;
  // Arousal factor 0.7 + 0.6 NE.
  float norepinephrine_base = 0.7f;
  float norepinephrine_gain = 0.6f;
  // The rearward (stance) excursion of the hip is 1.3x, the forward (swing) one 0.8x.
  float stance_gain = 1.3f;
  float swing_gain = 0.8f;
  float max_steer = 0.6f;
  // Leg phase offsets in cycles, our leg order FL, FR, RL, RR: a diagonal trot (FL with
  // RR, FR with RL), as the Freenove CPG and Mogli move. On our Freenove MJCF it walks
  // twice as far as the reference trainer's walk sequence {0, 0.5, 0.75, 0.25} (7 m
  // against 3 m in 50,000 steps), which stays available as kWalkSequence.
  std::array<float, kLegCount> phase_offset_cycles{0.0f, 0.5f, 0.5f, 0.0f};
  static constexpr std::array<float, kLegCount> kWalkSequence{0.0f, 0.5f, 0.75f, 0.25f};

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

class SpinalCpg {
 public:
  // All mutable state (saved and restored by the brain's persistence).
  struct State {
    float phase_rad = 0.0f;   // FL leg phase, [0, 2 pi)
    int maturation_step = 0;  // steps counted toward the mature amplitude (saturates)
  };

  explicit SpinalCpg(const SpinalCpgConfig& config = {});
  void reset() { state_ = State{}; }

  // Advances the phase by dt_s and writes the 12 joint commands, each in [-1, 1]:
  // per leg phase psi, pitch = -hip A stride P sin psi (P = stance gain on the rearward
  // half), knee = -knee A stride cos psi (flexed while the leg swings forward),
  // yaw = abd A sin psi; stride = 1 - S on the left, 1 + S on the right (S = clipped
  // steer, so + shortens the left stride and turns left). The minus signs: the
  // reference's hip + swings the foot back (its sim's +y pitch axis), and its knee sign
  // would lift the foot on the backward swing; ours lifts it on the forward swing.
  void step(const CpgDrive& drive, float dt_s, JointArray& out);
  // Per joint, how the brainstem's steering and inhibition in `drive` scale this CPG's
  // pattern against walking straight uninhibited (the brain scales the actor alike).
  void brainstem_gain(const CpgDrive& drive, JointArray& gain) const;

  // A = (0.5 + 0.3 maturity)(0.7 + 0.6 NE) amp_scale for this drive now, maturity capped
  // by drive.maturity_limit; the inhibition acts on the strides, not on A.
  float amplitude(const CpgDrive& drive) const;
  // Each side's stride under the drive's steering and inhibition, 0..1 of the full one.
  struct Strides {
    float steer = 0.0f, outer = 1.0f, inner = 1.0f;
    // The reference lengthens the left stride for its + = right steering; ours is + = left.
    float of(int leg) const { return side_sign(leg) * steer < 0.0f ? outer : inner; }
  };
  Strides stride_lengths(const CpgDrive& drive) const;
  float phase_rad() const { return state_.phase_rad; }

  const SpinalCpgConfig& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  SpinalCpgConfig config_;
  State state_;
};

}  // namespace flocke
