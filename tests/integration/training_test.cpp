// The training loop in reduced form: a fresh brain on the Freenove in each scene, several
// seeds. (The full seed experiments are in the closing notes; these keep the mechanisms.)
#include "models/training.h"

#include <gtest/gtest.h>

namespace flocke {
namespace {

struct TrainingRun {
  TrainingSummary summary;
  float final_x = 0.0f;
};

TrainingRun train(SceneKind scene, long steps, std::uint64_t seed, CpgKind cpg = CpgKind::kSine) {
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

}  // namespace
}  // namespace flocke
