// 48-channel sensor encoding.
#include "core/sensor_encoder.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/config_check.h"

namespace flocke {
namespace {
constexpr float kPi = 3.14159265f;
constexpr float kDegPerRad = 180.0f / kPi;

// cos and sin of each phase channel's preferred phase, 2 pi k / 16.
const std::array<std::pair<float, float>, kCpgPhaseChannelCount> kPreferredPhase = [] {
  std::array<std::pair<float, float>, kCpgPhaseChannelCount> table{};
  for (int k = 0; k < kCpgPhaseChannelCount; ++k) {
    const float preferred_rad = 2.0f * kPi * static_cast<float>(k) / kCpgPhaseChannelCount;
    table[static_cast<std::size_t>(k)] = {std::cos(preferred_rad), std::sin(preferred_rad)};
  }
  return table;
}();
}  // namespace

void encode_sensors(const Sensors& sensors, float cpg_phase_rad, InputChannels& channels) {
  channels.fill(0.0f);
  for (int j = 0; j < kMotorCount; ++j) {
    channels[kJointChannels + j] = std::clamp(0.5f + sensors.joint_angle_rad[j] / kPi, 0.0f, 1.0f);
  }
  const float sin_phase = std::sin(cpg_phase_rad);
  const float cos_phase = std::cos(cpg_phase_rad);
  channels[kCpgPhaseSin] = sin_phase;
  channels[kCpgPhaseCos] = cos_phase;
  for (int k = 0; k < kCpgPhaseChannelCount; ++k) {
    // cos(phase - preferred) from the preferred phase's table entry.
    const auto& [cos_k, sin_k] = kPreferredPhase[static_cast<std::size_t>(k)];
    const float c = std::max(0.0f, cos_phase * cos_k + sin_phase * sin_k);
    channels[kCpgPhasePopulation + k] = (c * c) * (c * c);
  }
  channels[kPitchChannel] = std::clamp(sensors.pitch_rad * kDegPerRad / 180.0f + 0.5f, 0.0f, 1.0f);
  channels[kRollChannel] = std::clamp(sensors.roll_rad * kDegPerRad / 180.0f + 0.5f, 0.0f, 1.0f);
  channels[kYawChannel] = std::clamp(sensors.yaw_rad * kDegPerRad / 360.0f + 0.5f, 0.0f, 1.0f);
  channels[kUprightChannel] = std::clamp(sensors.upright, 0.0f, 1.0f);
  const float d = sensors.range_m;
  channels[kUltrasonicChannel] = obstacle_within(d) ? std::sqrt(1.0f - d / kRangeMaxM) : 0.0f;
  channels[kLightBrightnessChannel] = std::clamp(sensors.light_brightness, 0.0f, 1.0f);
  const float light_heading =
      std::clamp(sensors.light_heading, -1.0f, 1.0f) * channels[kLightBrightnessChannel];
  channels[kLightLeftChannel] = std::max(0.0f, light_heading);
  channels[kLightRightChannel] = std::max(0.0f, -light_heading);
  if (sensors.ball_visible) {
    channels[kBallSalienceChannel] = std::clamp(1.0f - sensors.ball_distance_m / 15.0f, 0.0f, 1.0f);
    const float ball_heading = std::clamp(sensors.ball_heading, -1.0f, 1.0f);
    channels[kBallLeftChannel] = std::max(0.0f, ball_heading);
    channels[kBallRightChannel] = std::max(0.0f, -ball_heading);
  }
}

void apply_vision_boost(float task_error, const SensorEncoderConfig& config,
                        InputChannels& channels) {
  if (task_error <= config.vision_boost_threshold) return;
  const float gain = 1.0f + config.vision_boost_gain * task_error;
  for (int c = kFirstEnvironmentChannel; c < kEnvironmentChannelEnd; ++c) channels[c] *= gain;
}

void SensorEncoderConfig::validate() const {
  ConfigCheck("encoder")
      .finite_non_negative("current_per_unit", current_per_unit)
      .non_negative("vision_boost_threshold", vision_boost_threshold)
      .finite_non_negative("vision_boost_gain", vision_boost_gain);
}

}  // namespace flocke
