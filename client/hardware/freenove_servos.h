// The Freenove FNK0050's twelve servos: a motor command (anatomical offsets from the stand
// pose) -> the kit's leg angles (core's FreenoveIk, the same mapping the FreenoveCPG uses)
// -> servo angles per PCA9685 channel, plus each servo's calibration offset, clamped to the
// kit's 18-162 degrees -> pulse ticks (0.5-2.5 ms for 0-180 degrees).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>

#include "core/body_conventions.h"
#include "core/freenove_ik.h"

namespace flocke::hardware {

inline constexpr float kKitServoMinDeg = 18.0f;  // the kit's Servo class clamps to these
inline constexpr float kKitServoMaxDeg = 162.0f;
inline constexpr float kServoNeutralDeg = 90.0f;
inline constexpr float kMaxCalibrationDeg = 30.0f;

// Degrees added to each channel's angle before the clamp (a servo horn is seldom mounted
// exactly at its spline's 90 degrees).
struct ServoCalibration {
  std::array<float, kPca9685ChannelCount> offset_deg{};
};

// A text file of "CHANNEL OFFSET_DEG" lines; '#' starts a comment. Channels 0-15, offsets
// within +-30 degrees; throws Error(kInvalidArgument) naming the file and line.
ServoCalibration load_servo_calibration(const std::filesystem::path& path);

// The off tick of a servo pulse at `angle_deg` (clamped to the kit's limits) at 50 Hz, as
// the kit maps it: 102 + 410 * angle / 180, truncated (0.5-2.5 ms).
std::uint16_t servo_pulse_ticks(float angle_deg);

// The leg channels of the kit: 2 to 13 (kFreenoveServoChannel).
bool is_leg_channel(int channel);

class FreenoveServoMap {
 public:
  explicit FreenoveServoMap(const ServoCalibration& calibration = {},
                            const FreenoveIkConfig& ik = {}, const JointUnits& units = {});

  // Servo angles (degrees, calibrated and clamped) of every leg channel; other channels 0.
  // A non-finite command element commands that joint's stand angle.
  FreenoveServoFrame angles(const MotorCommand& command) const;
  // Every leg channel at its neutral 90 degrees (+ calibration): the emergency stop.
  FreenoveServoFrame neutral() const;
  // The anatomical offsets (radians) the command asks for, as the brain reads them back.
  JointArray joint_offsets_rad(const MotorCommand& command) const;

 private:
  float calibrated(int channel, float angle_deg) const;

  ServoCalibration calibration_;
  FreenoveIk ik_;
  JointUnits units_;
};

}  // namespace flocke::hardware
