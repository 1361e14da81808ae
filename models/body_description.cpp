// The shipped bodies.
#include "models/body_description.h"

#include "proto/error.h"

namespace flocke {

BodyDescription freenove_description() {
  BodyDescription d;
  d.name = "freenove";
  d.file = "bodies/freenove.xml";
  static constexpr const char* kLegs[] = {"FL", "FR", "RL", "RR"};
  static constexpr const char* kKinds[] = {"yaw", "pitch", "knee"};
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      const std::string name = std::string(kLegs[leg]) + "_" + kKinds[kind];
      d.joints[joint_index(leg, kind)] = name;
      d.actuators[joint_index(leg, kind)] = name;
    }
    d.foot_touch_sensors[leg] = std::string(kLegs[leg]) + "_touch";
  }
  // Our MJCF is drawn in the IK stand pose with anatomical joint axes.
  d.joint_sign.fill(1.0f);
  d.joint_home.fill(0.0f);
  d.mass_kg = 0.572f;
  // The reference's 0.05 N m per deg/s spun the walking Freenove at -15 deg/s for a -1.5
  // deg/s profile. Calibrated on the gait below (amplitude 0.33, carried by the actor):
  // 0.012 turns it at -1.6 to -1.7 deg/s walking straight (0.005, the value for the old
  // gait, turns it at -0.1: stiction holds a smaller gait's feet).
  d.drift_torque_per_deg_s = 0.012f;
  // At the reference's 0.5 -> 0.8 the Freenove walks tilted 15 degrees on average with dips
  // past 22 (upright < 0.5); the published blend shrank it to 0.4 x 0.8 at full competence.
  // With the actor imitating the CPG the command keeps the CPG's size, so this is the
  // gait's own, a constant 0.33: every wall trial turns away (3 seeds; at 0.25 -> 0.3 it
  // hovered at the wall until it touched it) and under the hardware drift profile it steers
  // to the light within 37-38 degrees (46 at 0.4; issue 13).
  d.sine_cpg_amplitude_start = 0.33f;
  d.sine_cpg_amplitude_mature = 0.33f;
  // Likewise the Mogli oscillator's: at 3 -> 8 it fell 0-5 times in 8,000 steps (3 seeds),
  // at 1.5 -> 4 never.
  d.mogli_gain_start = 1.5f;
  d.mogli_gain_mature = 4.0f;
  d.stand_height_m = 0.110f;
  d.fall_height_m = 0.066f;  // 60 % of standing, as the reference's 0.054 of 0.089
  return d;
}

// The Go2 stand-in: Menagerie joint names and zero; the stand pose is hip 0, thigh 0.9,
// calf -1.8. Abduction + is outward on the left (+y) and so -1 on the right; the thigh's +
// swings the foot back and the calf's + extends, so both are -1 for the anatomical sense.
// A unit of command is 0.8 rad of thigh or calf and 0.4 rad of abduction (the reference PD
// layer's k of 0.4 moved it 6 cm in 50,000 steps; 0.8 trots at 0.11 m per 1,000 steps).
BodyDescription go2_description() {
  BodyDescription d;
  d.name = "go2";
  d.brain_preset = "go2";
  // At the reference's 0.5 -> 0.8 the Go2 carried by an imitating actor falls once in each
  // 8,000-step ball run (3 seeds); at 0.4 -> 0.6 none does (issue 13).
  d.sine_cpg_amplitude_start = 0.40f;
  d.sine_cpg_amplitude_mature = 0.60f;
  // At 1 Hz the CPG alone walks 30 m in 50,000 steps on hills (3 seeds, 6-7 falls each,
  // rolled over on cross slopes); at 1.3 Hz 50 m with none, and the same 35 m on flat
  // ground (issue 13).
  d.sine_cpg_frequency_hz = 1.3f;
  // Off on the Go2: on hills reward learning at 3-80 added falls (4 in 10 runs of 50k at
  // 3, 2-7 in 5 at 10-80) and no distance beyond the spread (45.7 +- 2.2 m at 3 against
  // 45.9 +- 2.0 without), though on flat ground 30 walked 37.9 +- 2.7 m against 34.5.
  d.gait_reward_rate = 0.0f;
  d.file = "bodies/go2.xml";
  static constexpr const char* kLegs[] = {"FL", "FR", "RL", "RR"};
  static constexpr const char* kKinds[] = {"hip", "thigh", "calf"};
  static constexpr float kHome[] = {0.0f, 0.9f, -1.8f};
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      const int j = joint_index(leg, kind);
      d.joints[j] = std::string(kLegs[leg]) + "_" + kKinds[kind] + "_joint";
      d.actuators[j] = std::string(kLegs[leg]) + "_" + kKinds[kind];
      d.joint_home[j] = kHome[kind];
      d.joint_sign[j] = kind == kYaw ? side_sign(leg) : -1.0f;
    }
    d.foot_touch_sensors[leg] = std::string(kLegs[leg]) + "_touch";
  }
  d.units = JointUnits{0.4f, 0.8f, 0.8f};
  d.drive = DriveKind::kTorquePd;
  d.pd_kp = {60.0f, 60.0f, 80.0f};
  d.pd_kd = {2.0f, 2.0f, 3.0f};
  d.mass_kg = 15.21f;
  d.stand_height_m = 0.27f;
  d.fall_height_m = 0.16f;
  return d;
}

BodyDescription body_description_by_name(std::string_view name) {
  if (name == "freenove") return freenove_description();
  if (name == "go2") return go2_description();
  throw Error(ErrorKind::kInvalidArgument,
              "unknown body '" + std::string(name) + "' (known: freenove, go2)");
}

}  // namespace flocke
