// FreenoveCpg: the hardware bridge's foot-path CPG (reference section 4, "0.8 Hz, 12 mm
// stride, 6 mm lift"): diagonal pairs (FL, RR) at phase phi and (RL, FR) at phi + 180
// degrees trace foot paths that go through the Freenove IK; the result is converted to
// MotorCommand units (anatomical offsets / JointUnits). steer > 0 turns left.
#pragma once

#include <array>

#include "core/body_conventions.h"
#include "core/cpg_drive.h"
#include "core/freenove_ik.h"

namespace flocke {

struct FreenoveCpgConfig {
  // Paper 2's 0.8 Hz (the HEAD bridge multiplies by 0.7, i.e. 0.56 Hz).
  float frequency_hz = 0.8f;
  // The bridge's speed: scales the frequency and, floored to whole mm, stride and lift.
  float speed = 1.0f;
  float stride_mm = 12.0f;
  float lift_mm = 6.0f;
  float initial_phase_rad = 1.57079633f;  // 90 degrees: every foot starts at the stand x
  float max_steer = 0.6f;
  // The neutral foot point (10, 99, +-10) mm is the IK's stand point.
  FreenoveIkConfig ik;
  JointUnits units;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

class FreenoveCpg {
 public:
  // All mutable state (saved and restored by the brain's persistence).
  struct State {
    float phase_rad = 1.57079633f;  // FL (and RR) phase, [0, 2 pi)
  };

  explicit FreenoveCpg(const FreenoveCpgConfig& config = {});
  void reset();

  // Advances the phase by dt_s (the caller's control period) and writes the 12 joint
  // commands, each in [-1, 1].
  void step(const CpgDrive& drive, float dt_s, JointArray& out);
  // Per joint, how the brainstem's steering and inhibition in `drive` scale this CPG's
  // pattern against walking straight uninhibited (the brain scales the actor alike).
  void brainstem_gain(const CpgDrive& drive, JointArray& gain) const;

  // The foot target of a leg at the current phase: x = S I (1 -+ s) cos psi + 10 (the
  // outside stride is longer: right legs 1 + s, left 1 - s), y = min(h, L I sin psi + h)
  // (smaller = lifted; h = 99), z = +-10; I = amplitude_scale x inhibition.
  FootPointMm foot_target(int leg, const CpgDrive& drive) const;
  // The stride's and lift's scale by the drive (amplitude, reflex inhibition), and the
  // stride's by the leg's side under steering: the foot targets and brainstem_gain share them.
  static float intensity(const CpgDrive& drive);
  float side_factor(int leg, const CpgDrive& drive) const;
  float phase_rad() const { return state_.phase_rad; }

  const FreenoveIk& ik() const { return ik_; }
  const FreenoveCpgConfig& config() const { return config_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }

 private:
  FreenoveCpgConfig config_;
  FreenoveIk ik_;
  State state_;
};

}  // namespace flocke
