// The shipped bodies.
#include "models/body_description.h"

#include <stdexcept>

namespace flocke {

BodyDescription freenove_description() {
  BodyDescription d;
  d.name = "freenove";
  d.file = "bodies/freenove.xml";
  static constexpr const char* kLegs[] = {"FL", "FR", "RL", "RR"};
  static constexpr const char* kKinds[] = {"yaw", "pitch", "knee"};
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int kind = 0; kind < kJointsPerLeg; ++kind) {
      const std::string name = std::string(kLegs[leg]) + "_" + kKinds[kind];
      d.joints[joint_index(leg, kind)] = name;
      d.actuators[joint_index(leg, kind)] = name;
    }
    d.foot_touch_sensors[leg] = std::string(kLegs[leg]) + "_touch";
  }
  // Our MJCF is drawn in the IK stand pose with anatomical joint axes.
  d.joint_sign.fill(1.0f);
  d.joint_home.fill(0.0f);
  d.mass_kg = 0.572f;
  d.stand_height_m = 0.110f;
  d.fall_height_m = 0.066f;  // 60 % of standing, as the reference's 0.054 of 0.089
  return d;
}

BodyDescription body_description_by_name(std::string_view name) {
  if (name == "freenove") return freenove_description();
  throw std::invalid_argument("unknown body '" + std::string(name) + "' (known: freenove)");
}

}  // namespace flocke
