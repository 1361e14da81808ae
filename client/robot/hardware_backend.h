// The Pi's body: PCA9685 servos, MPU6050 IMU and HC-SR04 sonar (issue 14 fills it in).
// Until then this build has no hardware backend, and asking for one says so.
#pragma once

#include <memory>

#include "client/robot/robot_backend.h"

namespace flocke::robot {

struct HardwareOptions {
  std::string i2c_device = "/dev/i2c-1";
  bool dry_run = false;  // log what would be written instead of writing it
};

// Error(kUnavailable) naming what is missing in this build.
std::unique_ptr<RobotBackend> open_hardware_backend(const HardwareOptions& options);

}  // namespace flocke::robot
