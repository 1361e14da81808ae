// What a robot's body is to the control loop. The sim backend (MuJoCo, in
// client/flocke-robot/) and the hardware backend (the Pi's servos, IMU and sonar) implement
// it; so does the synthetic body, a MuJoCo-free stand-in. The loop calls, per step:
//   read -> Brain::step -> write -> settle
#pragma once

#include <nlohmann/json.hpp>

#include <string_view>

#include "core/brain.h"

namespace flocke::robot {

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  // "sim" or "hardware": the session's kind on the server.
  virtual std::string_view kind() const = 0;
  // This step's sensors (every field the brain reads; NaN for what the body cannot know).
  virtual void read(long step, Sensors& sensors) = 0;
  // The brain's command to the actuators (the sim backend also steps its physics here).
  virtual void write(const MotorCommand& command) = 0;
  // What the step led to; true when the body was reset (a fall, a wall trial's end), so
  // the loop resets the brain's episode and records that in the frame.
  virtual bool settle(long step, const Sensors& sensors, const BrainStepReport& report) = 0;
  // The stand pose, held until the body is still (the end of a session).
  virtual void stand() = 0;
  // The base's position for telemetry, where the body knows it (simulation); else false.
  virtual bool position(float& x_m, float& y_m) const {
    (void)x_m;
    (void)y_m;
    return false;
  }
  // The backend's own figures for the session summary (a scene's lamps, wall hits).
  virtual void describe(nlohmann::ordered_json& summary) const { (void)summary; }
};

}  // namespace flocke::robot
