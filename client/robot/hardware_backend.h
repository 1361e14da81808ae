// The Pi's body: the Freenove kit's PCA9685 servos, MPU6050 IMU and HC-SR04 sonar, as a
// RobotBackend. Without an IMU it warns and reports upright (as the published bridge);
// without the servo board it refuses to start (a dry run needs none of the devices and logs
// every step's servo angles instead of writing them). The emergency stop (every leg channel
// to its neutral 90 degrees) is written when a stop is asked (SIGINT/SIGTERM set the flag)
// and when the loop misses its deadline badly; the latter also ends the session.
#pragma once

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "client/hardware/hcsr04.h"
#include "client/hardware/i2c_bus.h"
#include "client/hardware/mpu6050.h"
#include "client/robot/control_loop.h"
#include "client/robot/robot_backend.h"

namespace flocke::robot {

struct HardwareOptions {
  std::string i2c_device = "/dev/i2c-1";
  std::string gpio_chip = "gpiochip0";
  int sonar_trigger_line = 27;
  int sonar_echo_line = 22;
  std::string calibration_file;  // "CHANNEL OFFSET_DEG" lines; empty: no offsets
  bool dry_run = false;          // log what would be written instead of writing it
  double rate_hz = 50.0;         // the loop's rate (0, as fast as possible: dry runs only)
  // A loop this late (a gap between two commands of a period plus this) missed its
  // deadline badly.
  std::chrono::milliseconds deadline_late{500};
  // Chip axes as body axes: "x,y,z" when the chip's x points forward, y left, z up; e.g.
  // "y,-x,z" for a chip turned 90 degrees (its y forward). The self-test shows which.
  std::string imu_axes = "x,y,z";
  // True when the emergency stop is due (SIGINT/SIGTERM: stop_signal_received); a remote
  // stop, which only sets the StopFlag, stands the robot instead.
  std::function<bool()> emergency_stop_asked;
  hardware::SleepFunction sleep = hardware::sleep_for_real;  // the IMU's start-up waits
  // The clock of the step's length and the deadline (the tests' is virtual).
  std::function<std::chrono::steady_clock::time_point()> clock = std::chrono::steady_clock::now;
  std::function<void(const std::string&)> log;  // warnings and the dry run's lines
};

// "x,y,z"-style axis map: for each body axis, the chip axis and its sign. Error
// (kInvalidArgument) unless it is a signed permutation of x, y, z.
struct ImuAxes {
  std::array<int, 3> chip_axis{0, 1, 2};
  std::array<float, 3> sign{1, 1, 1};
};
ImuAxes parse_imu_axes(const std::string& text);

// The devices as found on the bus; the self-test's report.
struct HardwareProbe {
  bool servo_board = false;  // PCA9685 at 0x40
  bool imu = false;          // MPU6050 at 0x68
  int imu_who_am_i = -1;
  float imu_pitch_deg = 0.0f, imu_roll_deg = 0.0f;  // from gravity, in the body's axes
  float sonar_cm = -1.0f;  // a median of 5 readings; 400 = nothing in range or no sensor
  long sonar_timeouts = 0;
  std::string report;  // lines for a person
};

// Opens /dev/i2c-N and the GPIO chip (nothing in a dry run). Error(kUnavailable) naming
// what is missing and what to do.
std::unique_ptr<RobotBackend> open_hardware_backend(const HardwareOptions& options);
// The same over given parts (the tests' device models); `sonar` may be null (no sensor).
std::unique_ptr<RobotBackend> make_hardware_backend(std::unique_ptr<hardware::I2cBus> bus,
                                                    std::unique_ptr<hardware::SonarPins> sonar,
                                                    const HardwareOptions& options);
// Probes the I2C addresses, reads the IMU once and the sonar five times; never throws for a
// missing device (only for a bus that cannot be opened).
HardwareProbe probe_hardware(const HardwareOptions& options);
HardwareProbe probe_hardware(hardware::I2cBus& bus, hardware::SonarPins* sonar,
                             const ImuAxes& axes = {},
                             const std::string& sonar_missing = "no GPIO lines");
// A chip sample in the body's axes.
hardware::ImuSample to_body_axes(const ImuAxes& axes, const hardware::ImuSample& chip);

}  // namespace flocke::robot
