// The sim backend.
#include "client/flocke-robot/sim_backend.h"

#include "models/body_description.h"
#include "models/world.h"

namespace flocke::robot {

SimBackend::SimBackend(const std::string& body, SceneKind scene, long steps, std::uint64_t seed) {
  const BodyDescription description = body_description_by_name(body);
  const auto models = models_directory();
  body_ = std::make_unique<MujocoBody>(
      World::load(models / description.file, models / scene_file(scene)), description);
  config_.scene = scene;
  config_.steps = steps;
  config_.seed = seed;
  scene_ = std::make_unique<SceneRunner>(*body_, config_);
}

void SimBackend::stand() {
  // Half a second of simulated time at the stand pose, so the body comes to rest.
  const MotorCommand stand_pose{};
  for (int i = 0; i < 100; ++i) {
    body_->apply(stand_pose);
    body_->step();
  }
}

bool SimBackend::position(float& x_m, float& y_m) const {
  x_m = body_->x();
  y_m = body_->y();
  return true;
}

void SimBackend::describe(nlohmann::ordered_json& summary) const {
  const TrainingSummary s = scene_->summary();
  summary["backend"] = "mujoco";
  summary["scene"] = std::string(scene_name(config_.scene));
  summary["resets"] = s.resets;
  if (config_.scene == SceneKind::kLight) summary["targets_reached"] = s.targets_reached;
  if (config_.scene == SceneKind::kWall) {
    summary["wall_hits"] = s.wall_hits;
    summary["wall_avoids"] = s.wall_avoids;
  }
  if (config_.scene == SceneKind::kBall) {
    summary["min_ball_distance_m"] = s.min_ball_distance_m;
    summary["curriculum_stage"] = s.curriculum_stage;
  }
}

}  // namespace flocke::robot
