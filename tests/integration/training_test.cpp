// The training loop in reduced form: a fresh brain on the Freenove in each scene, several
// seeds. (The full seed experiments are in the closing notes; these keep the mechanisms.)
#include "models/training.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace flocke {
namespace {

struct TrainingRun {
  TrainingSummary summary;
  float final_x = 0.0f;
};

TrainingRun train(SceneKind scene, long steps, std::uint64_t seed, CpgKind cpg = CpgKind::kSine,
                  const std::optional<DriftProfile>& drift = std::nullopt, float* max_heading_error = nullptr) {
  const BodyDescription d = freenove_description();
  MujocoBody body(World::load(models_directory() / d.file, models_directory() / scene_file(scene)), d);
  BrainConfig config;
  config.seed = seed;
  config.cpg = cpg;
  config.body_mass_kg = d.mass_kg;
  config.standing_height_m = d.stand_height_m;
  Brain brain(config);
  TrainingConfig training;
  training.scene = scene;
  training.steps = steps;
  training.seed = seed;
  training.drift = drift;
  if (max_heading_error) {
    *max_heading_error = 0.0f;
    training.observer = [max_heading_error](long step, const Sensors& s, const MotorCommand&, const Brain&,
                                            const MujocoBody&) {
      if (step > 2000) *max_heading_error = std::max(*max_heading_error, std::abs(s.light_heading));
    };
  }
  TrainingRun run;
  run.summary = run_training(brain, body, training);
  run.final_x = body.x();
  return run;
}

TEST(Training, FreenoveWalksForwardOnFlatGroundWithoutFalling) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train(SceneKind::kFlat, 4000, seed);
    EXPECT_EQ(run.summary.falls, 0) << seed;
    EXPECT_EQ(run.summary.upright_streak, 4000) << seed;
    EXPECT_GT(run.summary.distance_m, 0.05) << seed;
    EXPECT_GT(run.final_x, 0.05f) << seed;
    EXPECT_GT(run.summary.competence, 0.9f) << seed;  // the gate handed over
  }
}

TEST(Training, BallSceneTracksTheDistanceToTheBall) {
  const TrainingRun run = train(SceneKind::kBall, 1000, 1);
  EXPECT_GT(run.summary.min_ball_distance_m, 0.0);
  EXPECT_LT(run.summary.min_ball_distance_m, 1.6);  // starts 1.5 m away
}

// The measured unit's drift (-1.5 deg/s yaw, -1.8 deg IMU roll bias): phototaxis still
// holds the heading to the light within bounds and reaches it.
TEST(Training, SteeringKeepsTheHeadingErrorBoundedUnderTheHardwareDriftProfile) {
  DriftProfile drift;
  drift.enabled = true;
  drift.yaw_rate_deg_per_s = -1.5f;
  drift.yaw_noise_std_deg_per_s = 0.5f;
  drift.yaw_max_rate_deg_per_s = 2.0f;
  drift.roll_mean_deg = -1.8f;
  drift.roll_noise_std_deg = 0.3f;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    float max_error = 0.0f;
    const TrainingRun run = train(SceneKind::kLight, 15000, seed, CpgKind::kSine, drift, &max_error);
    EXPECT_LT(max_error, 0.6f) << seed;  // under 108 degrees, never lost behind
    EXPECT_GE(run.summary.targets_reached, 1) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
  }
}

}  // namespace
}  // namespace flocke
