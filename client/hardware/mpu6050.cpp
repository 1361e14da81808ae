// MPU6050 register sequences (InvenSense register map rev. 4.2).
#include "client/hardware/mpu6050.h"

#include <algorithm>
#include <chrono>

namespace flocke::hardware {
namespace {

float big_endian_int16(const std::uint8_t* bytes) {
  return static_cast<float>(static_cast<std::int16_t>((bytes[0] << 8) | bytes[1]));
}

}  // namespace

Mpu6050::Mpu6050(I2cBus& bus, const Mpu6050Config& config) : bus_(bus), config_(config) {}

std::uint8_t Mpu6050::set_up(const SleepFunction& sleep) {
  using namespace mpu6050;
  const std::uint8_t a = config_.address;
  const std::uint8_t who = bus_.read_register(a, kWhoAmI);
  bus_.write_register(a, kPwrMgmt1, kDeviceReset);
  sleep(std::chrono::milliseconds(100));
  bus_.write_register(a, kPwrMgmt1, kClockPllGyroX);  // awake (SLEEP clear) on the PLL
  bus_.write_register(a, kConfig, kDlpf44Hz);
  bus_.write_register(a, kSmplrtDiv, kSampleRate200Hz);
  bus_.write_register(a, kAccelConfig, 0x00);  // AFS_SEL 0: +-2 g
  bus_.write_register(a, kGyroConfig, 0x00);   // FS_SEL 0: +-250 deg/s
  sleep(std::chrono::milliseconds(50));        // gyro start-up
  return who;
}

ImuSample Mpu6050::read_raw() {
  const std::uint8_t reg = mpu6050::kAccelXoutH;
  std::uint8_t data[14] = {};
  bus_.write_read(config_.address, std::span<const std::uint8_t>(&reg, 1), data);
  ImuSample s;
  for (int axis = 0; axis < 3; ++axis) {
    s.accel_g[axis] = big_endian_int16(data + 2 * axis) / mpu6050::kAccelLsbPerG;
    s.gyro_deg_s[axis] = big_endian_int16(data + 8 + 2 * axis) / mpu6050::kGyroLsbPerDegS;
  }
  return s;
}

void Mpu6050::calibrate_gyro(const SleepFunction& sleep) {
  std::array<double, 3> sum{};
  const int n = std::max(1, config_.bias_samples);
  for (int i = 0; i < n; ++i) {
    const ImuSample s = read_raw();
    for (int axis = 0; axis < 3; ++axis) sum[axis] += s.gyro_deg_s[axis];
    sleep(std::chrono::microseconds(config_.bias_interval_us));
  }
  for (int axis = 0; axis < 3; ++axis) gyro_bias_deg_s_[axis] = static_cast<float>(sum[axis] / n);
}

ImuSample Mpu6050::read() {
  ImuSample s = read_raw();
  for (int axis = 0; axis < 3; ++axis) s.gyro_deg_s[axis] -= gyro_bias_deg_s_[axis];
  return s;
}

}  // namespace flocke::hardware
