// The hardware backend of this build: not there yet.
#include "client/robot/hardware_backend.h"

#include "proto/error.h"

namespace flocke::robot {

std::unique_ptr<RobotBackend> open_hardware_backend(const HardwareOptions& options) {
  throw Error(
      ErrorKind::kUnavailable,
      "this flocke-robot has no hardware backend yet (servos, IMU and sonar on " +
          options.i2c_device +
          " come with the Pi build); use --backend synthetic, or sim where MuJoCo is built");
}

}  // namespace flocke::robot
