// Motor command -> servo angles -> PCA9685 ticks for the Freenove kit.
#include "client/hardware/freenove_servos.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "proto/error.h"

namespace flocke::hardware {

ServoCalibration load_servo_calibration(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw Error(ErrorKind::kInvalidArgument, "cannot read the servo calibration " + path.string());
  }
  ServoCalibration calibration;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank
    std::istringstream fields(line);
    int channel = 0;
    float offset = 0.0f;
    std::string rest;
    const bool parsed = static_cast<bool>(fields >> channel >> offset) && !(fields >> rest);
    const auto where = path.string() + " line " + std::to_string(number) + ": ";
    if (!parsed)
      throw Error(ErrorKind::kInvalidArgument, where + "expected \"CHANNEL OFFSET_DEG\"");
    if (channel < 0 || channel >= kPca9685ChannelCount) {
      throw Error(ErrorKind::kInvalidArgument, where + "channel must be 0 to 15");
    }
    if (!(std::abs(offset) <= kMaxCalibrationDeg)) {  // NaN fails too
      throw Error(ErrorKind::kInvalidArgument,
                  where + "offset must be within +-30 degrees (re-seat the servo horn instead)");
    }
    calibration.offset_deg[channel] = offset;
  }
  return calibration;
}

std::uint16_t servo_pulse_ticks(float angle_deg) {
  const float angle = std::isfinite(angle_deg)
                          ? std::clamp(angle_deg, kKitServoMinDeg, kKitServoMaxDeg)
                          : kServoNeutralDeg;
  return static_cast<std::uint16_t>(102.0 + 410.0 * angle / 180.0);
}

bool is_leg_channel(int channel) { return channel >= 2 && channel <= 13; }

FreenoveServoMap::FreenoveServoMap(const ServoCalibration& calibration, const FreenoveIkConfig& ik,
                                   const JointUnits& units)
    : calibration_(calibration), ik_(ik), units_(units) {}

float FreenoveServoMap::calibrated(int channel, float angle_deg) const {
  return std::clamp(angle_deg + calibration_.offset_deg[channel], kKitServoMinDeg, kKitServoMaxDeg);
}

JointArray FreenoveServoMap::joint_offsets_rad(const MotorCommand& command) const {
  JointArray offsets{};
  for (int j = 0; j < kMotorCount; ++j) {
    const float u = std::isfinite(command.u[j]) ? std::clamp(command.u[j], -1.0f, 1.0f) : 0.0f;
    offsets[j] = u * units_.of(j % kJointsPerLeg);
  }
  return offsets;
}

FreenoveServoFrame FreenoveServoMap::angles(const MotorCommand& command) const {
  const JointArray offsets = joint_offsets_rad(command);
  FreenoveServoFrame frame{};
  for (int leg = 0; leg < kLegCount; ++leg) {
    const std::array<float, kJointsPerLeg> leg_offsets{offsets[joint_index(leg, kYaw)],
                                                       offsets[joint_index(leg, kPitch)],
                                                       offsets[joint_index(leg, kKnee)]};
    FreenoveIk::write_servo_frame(leg, ik_.angles_from_offsets(leg, leg_offsets), frame);
  }
  for (int channel = 0; channel < kPca9685ChannelCount; ++channel) {
    if (is_leg_channel(channel)) frame[channel] = calibrated(channel, frame[channel]);
  }
  return frame;
}

FreenoveServoFrame FreenoveServoMap::neutral() const {
  FreenoveServoFrame frame{};
  for (int channel = 0; channel < kPca9685ChannelCount; ++channel) {
    if (is_leg_channel(channel)) frame[channel] = calibrated(channel, kServoNeutralDeg);
  }
  return frame;
}

}  // namespace flocke::hardware
