// Freenove FNK0050 leg geometry (reference section 8): the kit's inverse kinematics with
// its rounding rule, the servo mapping and PCA9685 channel map (decision 13), and the
// conversion between IK angles and our anatomical joint offsets from the stand pose.
#pragma once

#include <array>
#include <string_view>

#include "core/body_conventions.h"

namespace flocke {

// A foot point relative to its hip, in mm: x forward, y down, z lateral with + = left
// (so the stand feet are at z = +10 on the left and -10 on the right, both outward).
struct FootPointMm {
  float x_mm = 0.0f;
  float y_mm = 0.0f;
  float z_mm = 0.0f;
};

// The kit's three leg angles in degrees: a = leg-plane angle from the +z axis (90 =
// vertical leg, smaller = foot further left), b = thigh angle from the leg's down axis
// (+ = forward), c = knee bend (0 = straight).
struct FreenoveLegAngles {
  float a_deg = 0.0f;
  float b_deg = 0.0f;
  float c_deg = 0.0f;
};

struct FreenoveIkConfig {
  float l1_mm = 23.0f;                          // abduction axis to pitch axis
  float l2_mm = 55.0f;                          // thigh
  float l3_mm = 55.0f;                          // shank
  FootPointMm stand_left{10.0f, 99.0f, 10.0f};  // right legs mirror z
  // The kit rounds the asin/acos arguments to 0.01 and the angles to whole degrees
  // (half to even, as Python's round); off gives the exact continuous solution.
  bool round_like_kit = true;

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate(std::string_view part = "freenove_cpg.ik") const;
};

inline constexpr int kPca9685ChannelCount = 16;
using FreenoveServoFrame = std::array<float, kPca9685ChannelCount>;  // degrees per channel

// PCA9685 channel of each servo, in our leg order (FL, FR, RL, RR) and joint order
// (a = abduction/yaw, b = pitch, c = knee): FL 4/3/2, FR 11/12/13, RL 7/6/5, RR 8/9/10.
inline constexpr std::array<std::array<int, kJointsPerLeg>, kLegCount> kFreenoveServoChannel{{
    {4, 3, 2},
    {11, 12, 13},
    {7, 6, 5},
    {8, 9, 10},
}};

class FreenoveIk {
 public:
  explicit FreenoveIk(const FreenoveIkConfig& config = {});

  // Foot point -> leg angles (unreachable points are clamped like the kit does).
  FreenoveLegAngles solve(const FootPointMm& foot) const;
  // Leg angles -> foot point (exact, no rounding); the inverse of solve().
  FootPointMm foot_point(const FreenoveLegAngles& angles) const;

  FootPointMm stand_point(int leg) const;
  const FreenoveLegAngles& stand_angles(int leg) const { return stand_angles_[leg]; }

  // Anatomical offsets from the stand pose in radians, (yaw, pitch, knee): yaw + = foot
  // outward, pitch + = leg forward, knee + = more flexion.
  std::array<float, kJointsPerLeg> joint_offsets_rad(int leg,
                                                     const FreenoveLegAngles& angles) const;
  // The inverse: anatomical offsets -> kit angles (not rounded).
  FreenoveLegAngles angles_from_offsets(int leg,
                                        const std::array<float, kJointsPerLeg>& offsets) const;

  // Servo angles in degrees for the leg's (a, b, c) channels, clamped to 0..180: left
  // legs (a, 90 - b, c), right legs (a, 90 + b, 180 - c) (mirror-mounted servos).
  static std::array<float, kJointsPerLeg> servo_angles_deg(int leg,
                                                           const FreenoveLegAngles& angles);
  // Writes the leg's three servo angles into their PCA9685 channels.
  static void write_servo_frame(int leg, const FreenoveLegAngles& angles,
                                FreenoveServoFrame& frame);

  const FreenoveIkConfig& config() const { return config_; }

 private:
  FreenoveIkConfig config_;
  std::array<FreenoveLegAngles, kLegCount> stand_angles_{};
};

}  // namespace flocke
