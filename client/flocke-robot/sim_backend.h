// The MuJoCo body of models/ as a robot backend: a scene (flat, wall, light, ball, hills) with its
// logic (lamps, trials, the ball curriculum, resets after falls) around the brain's step.
// One control step is one 5 ms physics step, whatever the loop's wall-clock rate.
#pragma once

#include <memory>

#include "client/robot/robot_backend.h"
#include "models/mujoco_body.h"
#include "models/training.h"

namespace flocke::robot {

class SimBackend : public RobotBackend {
 public:
  // Throws Error for a body or scene that does not load.
  SimBackend(const std::string& body, SceneKind scene, long steps, std::uint64_t seed);

  std::string_view kind() const override { return "sim"; }
  void read(long step, Sensors& sensors) override { scene_->sense(step, sensors); }
  void write(const MotorCommand& command) override { scene_->actuate(command); }
  bool settle(long step, const Sensors& sensors, const BrainStepReport& report) override {
    return scene_->settle(step, sensors, report);
  }
  void stand() override;
  bool position(float& x_m, float& y_m) const override;
  void describe(nlohmann::ordered_json& summary) const override;

 private:
  TrainingConfig config_;
  std::unique_ptr<MujocoBody> body_;
  std::unique_ptr<SceneRunner> scene_;
};

}  // namespace flocke::robot
