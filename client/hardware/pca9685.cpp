// PCA9685 register sequences (NXP datasheet rev. 4, 7.3.1 and 7.3.5).
#include "client/hardware/pca9685.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "proto/error.h"

namespace flocke::hardware {

void sleep_for_real(std::chrono::microseconds duration) { std::this_thread::sleep_for(duration); }

Pca9685::Pca9685(I2cBus& bus, const Pca9685Config& config, SleepFunction sleep)
    : bus_(bus), config_(config), sleep_(std::move(sleep)) {
  if (!(config_.pwm_hz >= 24.0f && config_.pwm_hz <= 1526.0f)) {
    throw Error(ErrorKind::kInvalidArgument, "PCA9685 PWM frequency must be 24 to 1526 Hz");
  }
}

std::uint8_t Pca9685::prescale_for(float pwm_hz, float oscillator_hz) {
  const double value = std::round(oscillator_hz / (pca9685::kTicksPerPeriod * pwm_hz)) - 1.0;
  return static_cast<std::uint8_t>(std::clamp(value, 3.0, 255.0));
}

void Pca9685::set_up() {
  using namespace pca9685;
  const std::uint8_t a = config_.address;
  bus_.write_register(a, kMode1, 0x00);
  bus_.write_register(a, kMode2, kOutputTotemPole);  // its reset value, whatever ran before
  bus_.write_register(a, kMode1, kSleep);
  bus_.write_register(a, kPreScale, prescale_for(config_.pwm_hz, config_.oscillator_hz));
  bus_.write_register(a, kMode1, kAutoIncrement);
  sleep_(std::chrono::microseconds(500));
  bus_.write_register(a, kMode1, kAutoIncrement | kRestart);
}

void Pca9685::set_off_ticks(int channel, std::uint16_t off_ticks) {
  set_off_ticks(channel, std::span<const std::uint16_t>(&off_ticks, 1));
}

void Pca9685::set_off_ticks(int first_channel, std::span<const std::uint16_t> off_ticks) {
  const int count = static_cast<int>(off_ticks.size());
  if (first_channel < 0 || count < 1 || first_channel + count > pca9685::kChannels) {
    throw Error(ErrorKind::kInvalidArgument, "PCA9685 has channels 0 to 15, not " +
                                                 std::to_string(first_channel) + " to " +
                                                 std::to_string(first_channel + count - 1));
  }
  std::uint8_t bytes[1 + 4 * pca9685::kChannels];
  bytes[0] = static_cast<std::uint8_t>(pca9685::kLed0OnL + 4 * first_channel);
  for (int i = 0; i < count; ++i) {
    const std::uint16_t off = std::min<std::uint16_t>(off_ticks[i], pca9685::kTicksPerPeriod - 1);
    std::uint8_t* led = bytes + 1 + 4 * i;
    led[0] = 0;  // on at tick 0
    led[1] = 0;
    led[2] = static_cast<std::uint8_t>(off & 0xff);
    led[3] = static_cast<std::uint8_t>(off >> 8);
  }
  bus_.write(config_.address, std::span<const std::uint8_t>(bytes, 1 + 4 * count));
}

}  // namespace flocke::hardware
