// An I2C bus as the device drivers see it: write a register address and data, or write a
// register address and read bytes back (one repeated-start transaction). The Pi's bus is
// Linux i2c-dev (`open_linux_i2c_bus`); the tests put register-level device models behind
// the same interface. A failed transfer throws Error(kUnavailable) naming the address.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace flocke::hardware {

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  virtual void write(std::uint8_t address, std::span<const std::uint8_t> bytes) = 0;
  virtual void write_read(std::uint8_t address, std::span<const std::uint8_t> out,
                          std::span<std::uint8_t> in) = 0;
  // True when a device answers at `address` (a one-byte read that is acknowledged).
  virtual bool probe(std::uint8_t address) = 0;
  virtual std::string name() const = 0;

  void write_register(std::uint8_t address, std::uint8_t reg, std::uint8_t value) {
    const std::uint8_t bytes[2] = {reg, value};
    write(address, bytes);
  }
  std::uint8_t read_register(std::uint8_t address, std::uint8_t reg) {
    std::uint8_t value = 0;
    write_read(address, std::span<const std::uint8_t>(&reg, 1), std::span<std::uint8_t>(&value, 1));
    return value;
  }
};

// /dev/i2c-N. Throws Error(kUnavailable) when the device file cannot be opened, with what
// to do (enable I2C, join the i2c group).
std::unique_ptr<I2cBus> open_linux_i2c_bus(const std::string& device_path);

}  // namespace flocke::hardware
