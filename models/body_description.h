// What the MuJoCo binding needs to know about a body: its file, the names of its joints,
// actuators and sensors in the brain's actuator order, how joint angles map to the
// brain's anatomical offsets, and its fall thresholds.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "core/body_conventions.h"

namespace flocke {

enum class DriveKind {
  kPositionServo,  // MJCF position actuators take the target angle (Freenove)
  kTorquePd,       // MJCF motors; the binding closes tau = kp (q* - q) - kd dq each step (Go2)
};

struct BodyDescription {
  std::string name;                                // "freenove"
  std::string file;                                // relative to models_directory()
  std::array<std::string, kMotorCount> joints;     // brain actuator order
  std::array<std::string, kMotorCount> actuators;  // brain actuator order
  // anatomical offset = sign * (q - home); a command u targets home + sign * u * unit.
  std::array<float, kMotorCount> joint_sign{};
  std::array<float, kMotorCount> joint_home{};
  JointUnits units;
  DriveKind drive = DriveKind::kPositionServo;
  std::array<float, kJointsPerLeg> pd_kp{};  // per joint kind, kTorquePd only
  std::array<float, kJointsPerLeg> pd_kd{};

  std::string root_joint = "root";
  std::string base_body = "base";
  std::string orientation_sensor = "imu_quat";  // framequat of the IMU site
  std::string gyro_sensor = "imu_gyro";
  std::string velocity_sensor = "imu_velocity";
  std::string range_sensor = "ultrasonic";  // "" for none
  std::array<std::string, kLegCount> foot_touch_sensors;

  // Yaw torque per deg/s of a drift profile's rate, calibrated so that the body walking
  // straight without steering turns at about the profile's rate.
  float drift_torque_per_deg_s = 0.05f;
  float mass_kg = 0.0f;
  float stand_height_m = 0.0f;  // base height standing, for resets and the olive
  float fall_height_m = 0.0f;   // fallen below this ...
  float fall_vertical = 0.3f;   // ... or when the body's z axis has R_zz below this

  std::string brain_preset = "freenove-560";  // the topology a fresh brain gets (brain_defaults.h)
  // The sine CPG's amplitude ramp on this body (SpinalCpgConfig amplitude_start/mature; the
  // reference's 0.5 -> 0.8 where unset). An actor that carries the gait keeps the command
  // at the CPG's amplitude as the CPG weight falls, so the ramp is the gait's own size.
  float sine_cpg_amplitude_start = 0.50f;
  float sine_cpg_amplitude_mature = 0.80f;
  float sine_cpg_frequency_hz = 1.0f;  // SpinalCpgConfig frequency_hz
  // The readout's reward learning rate (MotorDecoderConfig reward_rate): the gait's reward
  // is in m/s, and a faster body's advantages are larger.
  float gait_reward_rate = 40.0f;
  // The Mogli oscillator's output gain ramp on this body (MogliCpgConfig gain_start/mature).
  float mogli_gain_start = 3.0f;
  float mogli_gain_mature = 8.0f;
};

BodyDescription freenove_description();
BodyDescription go2_description();
// Throws Error(kInvalidArgument) naming the known bodies.
BodyDescription body_description_by_name(std::string_view name);

}  // namespace flocke
