// The synthetic body (core/synthetic_body.h) as a robot backend: a MuJoCo-free body for
// the Pi build's own tests and for trying flocke-robot where no simulator is installed.
#pragma once

#include "client/robot/robot_backend.h"
#include "core/synthetic_body.h"

namespace flocke::robot {

class SyntheticBackend : public RobotBackend {
 public:
  explicit SyntheticBackend(std::uint64_t seed) : body_(seed) {}
  std::string_view kind() const override { return "sim"; }
  void read(long, Sensors& sensors) override { sensors = body_.sensors(); }
  void write(const MotorCommand& command) override { body_.apply(command); }
  bool settle(long, const Sensors&, const BrainStepReport&) override { return false; }
  void stand() override { body_.apply(MotorCommand{}); }
  void describe(nlohmann::ordered_json& summary) const override {
    summary["backend"] = "synthetic";
  }

 private:
  SyntheticBody body_;
};

}  // namespace flocke::robot
