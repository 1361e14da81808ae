// The PCA9685 16-channel PWM driver (the Freenove kit's servo board, I2C 0x40): the 50 Hz
// set-up (sleep, prescale, wake, restart with register auto-increment) and one pulse per
// channel, written as the four LEDn_ON/OFF registers in a single transfer.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "client/hardware/i2c_bus.h"

namespace flocke::hardware {

namespace pca9685 {
inline constexpr std::uint8_t kMode1 = 0x00;
inline constexpr std::uint8_t kMode2 = 0x01;
inline constexpr std::uint8_t kLed0OnL = 0x06;  // channel n at kLed0OnL + 4 n
inline constexpr std::uint8_t kPreScale = 0xFE;
inline constexpr std::uint8_t kRestart = 0x80;
inline constexpr std::uint8_t kAutoIncrement = 0x20;
inline constexpr std::uint8_t kSleep = 0x10;
inline constexpr std::uint8_t kOutputTotemPole = 0x04;  // MODE2 OUTDRV
inline constexpr int kChannels = 16;
inline constexpr int kTicksPerPeriod = 4096;
}  // namespace pca9685

struct Pca9685Config {
  std::uint8_t address = 0x40;
  float pwm_hz = 50.0f;
  float oscillator_hz = 25.0e6f;  // the internal oscillator
};

using SleepFunction = std::function<void(std::chrono::microseconds)>;
void sleep_for_real(std::chrono::microseconds duration);

class Pca9685 {
 public:
  explicit Pca9685(I2cBus& bus, const Pca9685Config& config = {},
                   SleepFunction sleep = sleep_for_real);

  // MODE1 reset, then asleep: PRE_SCALE (writable only while the oscillator sleeps), awake
  // with auto-increment, 500 us for the oscillator, restart.
  void set_up();
  // Channel `channel` on at tick 0, off at `off_ticks` (0..4095) of each period.
  void set_off_ticks(int channel, std::uint16_t off_ticks);
  // Channels first, first + 1, ... in one auto-incremented transfer (12 servos in one
  // 49-byte write instead of twelve).
  void set_off_ticks(int first_channel, std::span<const std::uint16_t> off_ticks);

  // round(oscillator / (4096 * f)) - 1, as the datasheet and the kit (121 at 50 Hz).
  static std::uint8_t prescale_for(float pwm_hz, float oscillator_hz);

 private:
  I2cBus& bus_;
  Pca9685Config config_;
  SleepFunction sleep_;
};

}  // namespace flocke::hardware
