// The one 48-channel sensor layout and current coding, used alike in simulation and on
// hardware (decision 5), with the vision boost on the environment channels (decision 9).
#pragma once

#include <array>

#include "core/body_conventions.h"

namespace flocke {

inline constexpr int kInputChannelCount = 48;
using InputChannels = std::array<float, kInputChannelCount>;

// Channel layout. Values are in [0, 1] except the CPG phase (sin, cos in [-1, 1]).
enum InputChannel : int {
  kJointChannels = 0,  // 0-11: 0.5 + joint offset / pi
  kCpgPhaseSin = 12,
  kCpgPhaseCos = 13,
  kPitchChannel = 14,       // pitch deg / 180 + 0.5
  kRollChannel = 15,        // roll deg / 180 + 0.5
  kYawChannel = 16,         // yaw deg / 360 + 0.5
  kUprightChannel = 17,     // 1 - tilt / 45 deg
  kUltrasonicChannel = 18,  // sqrt(1 - d / 4) for 0 <= d < 4 m, else 0
  kLightBrightnessChannel = 19,
  kLightLeftChannel = 20,     // max(0, heading): light on the left
  kLightRightChannel = 21,    // max(0, -heading)
  kBallSalienceChannel = 22,  // 1 - d / 15 while the ball is visible
  kBallLeftChannel = 23,
  kBallRightChannel = 24,
  // 25-40: the CPG phase as a population code, channel k tuned to phase 2 pi k / 16
  // (max(0, cos(phase - preferred))^4), so granule cells and the motor readout see where in
  // the step cycle the body is, not only its sine and cosine.
  kCpgPhasePopulation = 25,
  kFirstPaddingChannel = 41,  // 41-47 stay zero
};
inline constexpr int kCpgPhaseChannelCount = kFirstPaddingChannel - kCpgPhasePopulation;
inline constexpr int kFirstEnvironmentChannel = kUltrasonicChannel;
inline constexpr int kEnvironmentChannelEnd = kCpgPhasePopulation;

struct SensorEncoderConfig {
  float current_per_unit = 2.0f;  // I = 2 v (monotonic, so a silent channel is silent)
  float vision_boost_threshold = 0.05f;
  float vision_boost_gain = 1.0f;  // environment channels x (1 + gain * TPE)

  // Throws Error(kInvalidArgument) naming the first field out of range (config_check.h).
  void validate() const;
};

// Fills the channel values from the sensors and the CPG phase.
void encode_sensors(const Sensors& sensors, float cpg_phase_rad, InputChannels& channels);

// Amplifies the environment channels while the task prediction error is high.
void apply_vision_boost(float task_error, const SensorEncoderConfig& config,
                        InputChannels& channels);

// Input current of the mossy fibre of each channel.
inline float channel_current(float value, const SensorEncoderConfig& config) {
  return config.current_per_unit * value;
}

}  // namespace flocke
