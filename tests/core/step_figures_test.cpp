// StepFigures: the figures a robot session and a training run both add up, one definition.
#include "core/step_figures.h"

#include <gtest/gtest.h>

#include <limits>

namespace flocke {
namespace {

BrainStepReport report(float actor_part, float command, float dopamine = 0.0f) {
  BrainStepReport r;
  r.mean_abs_actor_part = actor_part;
  r.mean_abs_command = command;
  r.dopamine = dopamine;
  return r;
}

TEST(StepFigures, TheActorShareIsTheActorsPartOfEveryStepsCommandNotAMeanOfRatios) {
  StepFigures f;
  Sensors s;
  f.add(s, report(0.0f, 0.1f), false);          // a step of the CPG alone, a small command
  f.add(s, report(0.9f, 0.9f), false);          // a step of the actor alone, a large one
  EXPECT_NEAR(f.actor_share(), 0.9, 1e-6);      // the mean of the ratios would be 0.5
  EXPECT_EQ(StepFigures().actor_share(), 0.0);  // no command yet: no share
}

TEST(StepFigures, AFallCountsOnceUntilTheBodyIsUpAgainOrReset) {
  StepFigures f;
  Sensors s;
  const BrainStepReport r;
  for (const bool fallen : {false, true, true}) f.add(s, r, fallen);
  EXPECT_EQ(f.falls(), 1);
  f.body_reset();  // stood up, but it falls again at once
  f.add(s, r, true);
  EXPECT_TRUE(f.fell_last_step());
  f.add(s, r, false);
  f.add(s, r, true);
  EXPECT_EQ(f.falls(), 3);
}

TEST(StepFigures, ProgressNobodyMeasuredAddsNoDistance) {
  StepFigures f;
  Sensors s;
  s.forward_progress_m = 0.25f;
  f.add(s, report(0, 0, 0.5f), false);
  s.forward_progress_m = std::numeric_limits<float>::quiet_NaN();  // hardware without odometry
  f.add(s, report(0, 0, 1.5f), false);
  EXPECT_DOUBLE_EQ(f.distance_m(), 0.25);
  EXPECT_EQ(f.last_progress_m(), 0.0);
  EXPECT_DOUBLE_EQ(f.mean_dopamine(), 1.0);
  EXPECT_EQ(f.steps(), 2);
}

}  // namespace
}  // namespace flocke
