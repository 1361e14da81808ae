// The MPU6050 IMU (I2C 0x68): woken from its power-on sleep, +-2 g and +-250 deg/s, read
// as one 14-byte burst (accelerometer, temperature, gyro; big-endian), the gyro's bias
// taken from still samples at start.
#pragma once

#include <array>
#include <cstdint>

#include "client/hardware/i2c_bus.h"
#include "client/hardware/pca9685.h"  // SleepFunction

namespace flocke::hardware {

namespace mpu6050 {
inline constexpr std::uint8_t kSmplrtDiv = 0x19;
inline constexpr std::uint8_t kConfig = 0x1A;
inline constexpr std::uint8_t kGyroConfig = 0x1B;
inline constexpr std::uint8_t kAccelConfig = 0x1C;
inline constexpr std::uint8_t kAccelXoutH = 0x3B;  // 14 bytes: accel xyz, temp, gyro xyz
inline constexpr std::uint8_t kPwrMgmt1 = 0x6B;
inline constexpr std::uint8_t kWhoAmI = 0x75;
inline constexpr std::uint8_t kSleepBit = 0x40;
inline constexpr std::uint8_t kDeviceReset = 0x80;
inline constexpr std::uint8_t kClockPllGyroX = 0x01;
inline constexpr std::uint8_t kDlpf44Hz = 0x03;
inline constexpr std::uint8_t kSampleRate200Hz = 4;  // 1 kHz / (1 + 4) with the DLPF on
inline constexpr float kAccelLsbPerG = 16384.0f;     // +-2 g
inline constexpr float kGyroLsbPerDegS = 131.0f;     // +-250 deg/s
}  // namespace mpu6050

// Chip axes, taken as the body's (x forward, y left, z up; the Freenove board's mounting).
struct ImuSample {
  std::array<float, 3> accel_g{};     // specific force: +1 g on the axis pointing up
  std::array<float, 3> gyro_deg_s{};  // right-handed rates
};

struct Mpu6050Config {
  std::uint8_t address = 0x68;
  int bias_samples = 100;
  int bias_interval_us = 2000;
};

class Mpu6050 {
 public:
  explicit Mpu6050(I2cBus& bus, const Mpu6050Config& config = {});

  // Resets the chip (100 ms), wakes it on the gyro's PLL, a 44 Hz low-pass (the servos'
  // vibration would alias into a 50 Hz loop), 200 Hz sampling, both ranges, then waits
  // 50 ms for the gyro to start. Returns WHO_AM_I (0x68 on a genuine part; clones answer
  // other values and work the same).
  std::uint8_t set_up(const SleepFunction& sleep = sleep_for_real);
  // The mean gyro of `bias_samples` still samples becomes the bias read() subtracts.
  void calibrate_gyro(const SleepFunction& sleep = sleep_for_real);
  ImuSample read_raw();
  ImuSample read();  // gyro bias removed
  const std::array<float, 3>& gyro_bias_deg_s() const { return gyro_bias_deg_s_; }

 private:
  I2cBus& bus_;
  Mpu6050Config config_;
  std::array<float, 3> gyro_bias_deg_s_{};
};

}  // namespace flocke::hardware
