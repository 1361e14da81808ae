// Shared conventions between the brain and every body: actuator order, joint sign
// conventions, the steering sign and the sensor/motor value types.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace flocke {

// Twelve actuators, leg-major: FL, FR, RL, RR; within a leg 0 = yaw/abduction,
// 1 = pitch/thigh, 2 = knee/calf. Actuator j = 3 * leg + kind.
inline constexpr int kLegCount = 4;
inline constexpr int kJointsPerLeg = 3;
inline constexpr int kMotorCount = kLegCount * kJointsPerLeg;

enum Leg : int { kFrontLeft = 0, kFrontRight = 1, kRearLeft = 2, kRearRight = 3 };
enum JointKind : int { kYaw = 0, kPitch = 1, kKnee = 2 };

using JointArray = std::array<float, kMotorCount>;

constexpr int joint_index(int leg, int kind) { return kJointsPerLeg * leg + kind; }
constexpr bool is_left_leg(int leg) { return leg == kFrontLeft || leg == kRearLeft; }
// +1 for left legs, -1 for right legs.
constexpr float side_sign(int leg) { return is_left_leg(leg) ? 1.0f : -1.0f; }

// Joint angles are anatomical and mirror-symmetric, as offsets from the stand pose in
// radians: yaw + = foot outward (away from the midline), pitch + = leg swings forward,
// knee + = more flexion. A body binding maps these to its own joint axes.
//
// Body frame (REP-103): x forward, y left, z up. Yaw + = counter-clockwise seen from above
// (a left turn); roll + = right side down; pitch + = nose down.
//
// Steering everywhere in the brain: steer > 0 turns LEFT, steer < 0 turns right. A heading
// to a target is (target angle - yaw) / pi in [-1, 1], > 0 = the target is on the left.

// The Freenove FNK0050's mass (from its geoms) and standing base height: the defaults of
// the parts that scale with the body (posture reflexes, the olive's low-height error).
inline constexpr float kFreenoveMassKg = 0.532f;
inline constexpr float kFreenoveStandingHeightM = 0.089f;

// The ultrasonic sensor's "nothing in range" reading (HC-SR04 sees 2 cm to 4 m).
inline constexpr float kRangeMaxM = 4.0f;
// True when a sonar reading shows something nearer than `within_m`; false for "nothing in
// range" (< 0 or >= kRangeMaxM) and for NaN, which fails both comparisons.
constexpr bool obstacle_within(float range_m, float within_m = kRangeMaxM) {
  return range_m >= 0.0f && range_m < within_m;
}

// What one control step of the brain sees. A body (simulated or hardware) fills it.
struct Sensors {
  JointArray joint_angle_rad{};       // anatomical offsets from the stand pose
  JointArray joint_velocity_rad_s{};  // same convention; 0 where unknown

  float pitch_rad = 0.0f;  // IMU orientation, body frame conventions above
  float roll_rad = 0.0f;
  float yaw_rad = 0.0f;
  float gyro_x_rad_s = 0.0f;  // body angular rates
  float gyro_y_rad_s = 0.0f;
  float gyro_z_rad_s = 0.0f;
  float upright = 1.0f;  // 1 level, 0 at 45 degrees of tilt or more (see upright_from_tilt)
  bool fallen = false;   // the body's fall detector (height or tilt)

  float height_m = std::numeric_limits<float>::quiet_NaN();  // NaN where unknown (hardware)
  // Along the body heading, and sideways (+ = to the left); NaN where unknown (hardware),
  // so no error signal is made from a velocity nobody measured.
  float forward_velocity_m_s = std::numeric_limits<float>::quiet_NaN();
  float lateral_velocity_m_s = std::numeric_limits<float>::quiet_NaN();
  float forward_progress_m = 0.0f;  // displacement along the heading during this step

  float range_m = kRangeMaxM;  // ultrasonic; >= kRangeMaxM or < 0 means nothing in range

  float light_brightness = 0.0f;  // 0..1 (3 / (0.5 + d)^2, clipped)
  float light_heading = 0.0f;     // (light angle - yaw) / pi, > 0 = on the left

  bool ball_visible = false;
  float ball_distance_m = 0.0f;
  float ball_heading = 0.0f;  // (ball angle - yaw) / pi, > 0 = on the left

  float dt_s = 0.005f;  // control period of this step
};

// What one control step of the brain commands: per actuator a value in [-1, 1], the
// offset from the stand pose in units of JointUnits (target = stand + u * unit).
struct MotorCommand {
  JointArray u{};
};

// Radians per unit of MotorCommand::u, per joint kind; a body uses the same table.
struct JointUnits {
  float yaw_rad = 0.5236f;    // 30 degrees
  float pitch_rad = 1.2217f;  // 70 degrees
  float knee_rad = 1.3090f;   // 75 degrees
  constexpr float of(int kind) const {
    return kind == kYaw ? yaw_rad : kind == kPitch ? pitch_rad : knee_rad;
  }
};

// IMU upright measure: 1 - tilt / 45 degrees, floored at 0.
float upright_from_tilt(float pitch_rad, float roll_rad);

}  // namespace flocke
