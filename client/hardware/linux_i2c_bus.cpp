// Linux i2c-dev: every transfer is one I2C_RDWR ioctl, so a register read is a single
// write + repeated-start read that no other process can split.
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "client/hardware/i2c_bus.h"
#include "proto/error.h"

namespace flocke::hardware {
namespace {

std::string hex_address(std::uint8_t address) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[address >> 4] + digits[address & 0xf];
}

class LinuxI2cBus : public I2cBus {
 public:
  LinuxI2cBus(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~LinuxI2cBus() override { ::close(fd_); }

  void write(std::uint8_t address, std::span<const std::uint8_t> bytes) override {
    i2c_msg message{address, 0, static_cast<__u16>(bytes.size()), const_cast<__u8*>(bytes.data())};
    transfer(address, &message, 1);
  }

  void write_read(std::uint8_t address, std::span<const std::uint8_t> out,
                  std::span<std::uint8_t> in) override {
    i2c_msg messages[2] = {
        {address, 0, static_cast<__u16>(out.size()), const_cast<__u8*>(out.data())},
        {address, I2C_M_RD, static_cast<__u16>(in.size()), in.data()}};
    transfer(address, messages, 2);
  }

  bool probe(std::uint8_t address) override {
    std::uint8_t byte = 0;
    i2c_msg message{address, I2C_M_RD, 1, &byte};
    i2c_rdwr_ioctl_data data{&message, 1};
    return ::ioctl(fd_, I2C_RDWR, &data) == 1;
  }

  std::string name() const override { return path_; }

 private:
  void transfer(std::uint8_t address, i2c_msg* messages, int count) {
    i2c_rdwr_ioctl_data data{messages, static_cast<__u32>(count)};
    if (::ioctl(fd_, I2C_RDWR, &data) != count) {
      throw Error(ErrorKind::kUnavailable, "I2C transfer to " + hex_address(address) + " on " +
                                               path_ + " failed: " + std::strerror(errno) +
                                               " (is the device connected and powered?)");
    }
  }

  int fd_;
  std::string path_;
};

}  // namespace

std::unique_ptr<I2cBus> open_linux_i2c_bus(const std::string& device_path) {
  const int fd = ::open(device_path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    throw Error(ErrorKind::kUnavailable,
                "cannot open " + device_path + ": " + std::strerror(error) +
                    (error == ENOENT   ? " (enable I2C: raspi-config nonint do_i2c 0, then reboot)"
                     : error == EACCES ? " (add the user to the i2c group)"
                                       : ""));
  }
  return std::make_unique<LinuxI2cBus>(fd, device_path);
}

}  // namespace flocke::hardware
