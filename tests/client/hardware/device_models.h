// Register-level models of the Freenove kit's devices, for testing the drivers without the
// robot: an I2C bus of device models (the PCA9685 and the MPU6050 as their datasheets
// describe their registers) and the HC-SR04's two lines on a virtual clock.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <thread>
#include <vector>

#include "client/hardware/hcsr04.h"
#include "client/hardware/i2c_bus.h"
#include "proto/error.h"

namespace flocke::hardware::testing {

class I2cDeviceModel {
 public:
  virtual ~I2cDeviceModel() = default;
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
  virtual void read(std::span<std::uint8_t> out) = 0;
};

// Every write as it went on the wire, for tests of the exact bytes.
struct I2cWrite {
  std::uint8_t address;
  std::vector<std::uint8_t> bytes;
};

class FakeI2cBus : public I2cBus {
 public:
  void attach(std::uint8_t address, I2cDeviceModel& device) { devices_[address] = &device; }
  void write(std::uint8_t address, std::span<const std::uint8_t> bytes) override {
    device(address).write(bytes);
    writes.push_back({address, {bytes.begin(), bytes.end()}});
  }
  void write_read(std::uint8_t address, std::span<const std::uint8_t> out,
                  std::span<std::uint8_t> in) override {
    I2cDeviceModel& d = device(address);
    d.write(out);
    d.read(in);
  }
  bool probe(std::uint8_t address) override { return devices_.count(address) != 0; }
  std::string name() const override { return "model bus"; }

  std::vector<I2cWrite> writes;

 private:
  I2cDeviceModel& device(std::uint8_t address) {
    auto it = devices_.find(address);
    if (it == devices_.end()) throw Error(ErrorKind::kUnavailable, "no device acknowledges");
    return *it->second;
  }
  std::map<std::uint8_t, I2cDeviceModel*> devices_;
};

// A register file with a register pointer: the first byte of a write sets it, the rest are
// stored from it; a read continues from it. `auto_increment()` says whether it advances.
class RegisterFile : public I2cDeviceModel {
 public:
  void write(std::span<const std::uint8_t> bytes) override {
    if (bytes.empty()) return;
    pointer_ = bytes[0];
    for (std::size_t i = 1; i < bytes.size(); ++i) {
      store(pointer_, bytes[i]);
      if (auto_increment()) ++pointer_;
    }
  }
  void read(std::span<std::uint8_t> out) override {
    for (auto& b : out) {
      b = load(pointer_);
      if (auto_increment()) ++pointer_;
    }
  }

 protected:
  virtual bool auto_increment() const = 0;
  virtual void store(std::uint8_t reg, std::uint8_t value) { registers_[reg] = value; }
  virtual std::uint8_t load(std::uint8_t reg) const { return registers_[reg]; }
  std::array<std::uint8_t, 256> registers_{};
  std::uint8_t pointer_ = 0;
};

// PCA9685 (NXP datasheet): MODE1 resets to SLEEP | ALLCALL, PRE_SCALE to 30 (200 Hz);
// PRE_SCALE can be written only while SLEEP is set; AI in MODE1 advances the pointer.
class Pca9685Model : public RegisterFile {
 public:
  Pca9685Model() {
    registers_[0x00] = 0x11;
    registers_[0xFE] = 0x1E;
  }
  bool asleep() const { return registers_[0x00] & 0x10; }
  int prescale() const { return registers_[0xFE]; }
  double pwm_hz() const { return 25.0e6 / (4096.0 * (prescale() + 1)); }
  int off_ticks(int channel) const {
    const int base = 0x06 + 4 * channel;
    return (registers_[base + 2] | (registers_[base + 3] << 8)) & 0x1fff;
  }
  int on_ticks(int channel) const {
    const int base = 0x06 + 4 * channel;
    return registers_[base] | (registers_[base + 1] << 8);
  }
  // The high time of the channel's output, in microseconds.
  double pulse_us(int channel) const {
    return (off_ticks(channel) - on_ticks(channel)) * (prescale() + 1) / 25.0;
  }
  bool restarted = false;

 protected:
  bool auto_increment() const override { return registers_[0x00] & 0x20; }
  void store(std::uint8_t reg, std::uint8_t value) override {
    if (reg == 0xFE && !asleep()) return;  // blocked while the oscillator runs
    if (reg == 0x00) {
      if ((value & 0x80) && !(value & 0x10)) restarted = true;
      value &= 0x7f;  // RESTART reads back 0 once done
    }
    registers_[reg] = value;
  }
};

// MPU6050 (register map rev. 4.2): asleep at power-on (PWR_MGMT_1 0x40, data registers
// read 0), WHO_AM_I 0x68, the data computed from a body attitude and rates at the ranges
// set in ACCEL_CONFIG and GYRO_CONFIG; the pointer always advances.
class Mpu6050Model : public RegisterFile {
 public:
  Mpu6050Model() {
    registers_[0x6B] = 0x40;
    registers_[0x75] = 0x68;
  }
  // Attitude in radians (ZYX: yaw, then pitch + = nose down, then roll + = right side
  // down) and body rates in deg/s; the gyro's bias is added to what it reports.
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  std::array<double, 3> rate_deg_s{};
  std::array<double, 3> gyro_bias_deg_s{};
  int resets = 0;
  bool low_pass_on() const { return (registers_[0x1A] & 7) != 0; }

 protected:
  bool auto_increment() const override { return true; }
  void store(std::uint8_t reg, std::uint8_t value) override {
    if (reg == 0x6B && (value & 0x80)) {  // DEVICE_RESET: every register to its reset value
      registers_.fill(0);
      registers_[0x6B] = 0x40;
      registers_[0x75] = 0x68;
      ++resets;
      return;
    }
    registers_[reg] = value;
  }
  std::uint8_t load(std::uint8_t reg) const override {
    if (reg < 0x3B || reg > 0x48) return registers_[reg];
    if (registers_[0x6B] & 0x40) return 0;
    const int word = (reg - 0x3B) / 2;
    const double accel_lsb = 16384.0 / (1 << ((registers_[0x1C] >> 3) & 3));
    const double gyro_lsb = 131.0 / (1 << ((registers_[0x1B] >> 3) & 3));
    // Specific force in the body frame: gravity's up direction seen from the body.
    const std::array<double, 3> up{-std::sin(pitch_rad), std::sin(roll_rad) * std::cos(pitch_rad),
                                   std::cos(roll_rad) * std::cos(pitch_rad)};
    double value = 0;
    if (word < 3)
      value = up[word] * accel_lsb;
    else if (word == 3)
      value = 0;  // temperature
    else
      value = (rate_deg_s[word - 4] + gyro_bias_deg_s[word - 4]) * gyro_lsb;
    const auto raw = static_cast<std::int16_t>(std::clamp(std::lround(value), -32768L, 32767L));
    const auto u = static_cast<std::uint16_t>(raw);
    return (reg - 0x3B) % 2 == 0 ? static_cast<std::uint8_t>(u >> 8)
                                 : static_cast<std::uint8_t>(u & 0xff);
  }
};

// The HC-SR04 on a virtual clock: a trigger held high for >= 10 us starts a burst; the echo
// rises 450 us after the trigger falls and stays high for the round trip, 38 ms when nothing
// reflects. `connected = false`: the echo never rises.
class HcSr04Model : public SonarPins {
 public:
  std::optional<double> distance_cm = 100.0;  // nullopt: nothing in range
  bool connected = true;
  std::vector<std::chrono::nanoseconds> trigger_widths;

  void set_trigger(bool high) override {
    if (high && !trigger_high_) trigger_start_ = now_;
    if (!high && trigger_high_) {
      const auto width = now_ - trigger_start_;
      trigger_widths.push_back(width);
      if (width >= std::chrono::microseconds(10) && connected) {
        rise_ = now_ + std::chrono::microseconds(450);
        const double seconds = distance_cm ? 2.0 * *distance_cm / 34300.0 : 0.038;
        fall_ = *rise_ + std::chrono::nanoseconds(std::llround(seconds * 1e9));
      }
    }
    trigger_high_ = high;
  }
  std::optional<std::chrono::nanoseconds> wait_echo(bool level,
                                                    std::chrono::microseconds timeout) override {
    const auto edge = level ? rise_ : fall_;
    if (edge && *edge <= now_ + timeout) {
      now_ = std::max(now_, *edge);
      if (!level) rise_.reset(), fall_.reset();
      return *edge;
    }
    now_ += timeout;
    return std::nullopt;
  }
  void sleep(std::chrono::microseconds d) override {
    now_ += d;
    std::this_thread::yield();  // a sonar thread on this model must not starve the test
  }

 private:
  std::chrono::nanoseconds now_{0};
  std::chrono::nanoseconds trigger_start_{0};
  bool trigger_high_ = false;
  std::optional<std::chrono::nanoseconds> rise_, fall_;
};

}  // namespace flocke::hardware::testing
