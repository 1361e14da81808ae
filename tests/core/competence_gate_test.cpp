// The competence gate: 90 % CPG fresh, down to the 40 % floor under sustained stable
// motion, back up under falls; and the motor blend of decision 1.
#include "core/competence_gate.h"

#include <gtest/gtest.h>

#include <limits>

namespace flocke {
namespace {

constexpr float kWalking = 0.05f;  // m/s, above the default moving speed
constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();

// `steps` of the same reading; returns the competence.
float run(CompetenceGate& gate, int steps, float upright, bool fallen, float speed,
          float projection) {
  for (int step = 0; step < steps; ++step) gate.update(upright, fallen, speed, projection);
  return gate.competence();
}

TEST(CompetenceGate, FreshBrainGivesTheCpgNinetyPercent) {
  CompetenceGate gate;
  EXPECT_FLOAT_EQ(gate.competence(), 0.0f);
  EXPECT_FLOAT_EQ(gate.cpg_weight(), 0.90f);
}

TEST(CompetenceGate, SustainedStableMotionEarnsFullCompetenceWithinAFewThousandSteps) {
  CompetenceGate gate;
  int steps_to_099 = -1;
  float previous_weight = gate.cpg_weight();
  for (int step = 1; step <= 5000; ++step) {
    gate.update(0.95f, false, kWalking, 1.0f);
    ASSERT_LE(gate.cpg_weight(), previous_weight);  // monotonic hand-over
    previous_weight = gate.cpg_weight();
    if (steps_to_099 < 0 && gate.competence() >= 0.99f) steps_to_099 = step;
  }
  EXPECT_GT(steps_to_099, 1000);  // earned, not instant
  EXPECT_LT(steps_to_099, 4000);
  EXPECT_NEAR(gate.cpg_weight(), 0.40f, 1e-4f);  // the floor
}

TEST(CompetenceGate, FallsGiveControlBackToTheCpg) {
  CompetenceGate gate;
  run(gate, 4000, 1.0f, false, kWalking, 1.0f);
  ASSERT_NEAR(gate.cpg_weight(), 0.40f, 1e-4f);
  run(gate, 500, 0.1f, true, 0.0f, 1.0f);
  EXPECT_GT(gate.cpg_weight(), 0.85f);
  EXPECT_LT(gate.competence(), 0.1f);
}

TEST(CompetenceGate, TiltedButNotFallenIsNotStable) {
  CompetenceGate gate;
  EXPECT_FLOAT_EQ(run(gate, 3000, 0.3f, false, kWalking, 1.0f), 0.0f);
}

TEST(CompetenceGate, ASilencedActorNeverBecomesCompetent) {
  CompetenceGate gate;
  EXPECT_FLOAT_EQ(run(gate, 10000, 0.95f, false, kWalking, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(gate.cpg_weight(), 0.90f);
}

TEST(CompetenceGate, ARobotStandingStillNeverBecomesCompetent) {
  CompetenceGate gate;
  EXPECT_FLOAT_EQ(run(gate, 10000, 1.0f, false, 0.0f, 1.0f), 0.0f);
}

TEST(CompetenceGate, CompetenceFollowsTheActorsSkill) {
  CompetenceGate half;
  const float projection = 0.5f * CompetenceGateConfig{}.actor_skill_full;
  EXPECT_NEAR(run(half, 10000, 1.0f, false, kWalking, projection), 0.5f, 0.02f);
  CompetenceGate slow;  // half the moving speed: half competent
  EXPECT_NEAR(run(slow, 10000, 1.0f, false, 0.5f * CompetenceGateConfig{}.moving_speed_m_s, 1.0f),
              0.5f, 0.02f);
}

TEST(CompetenceGate, AnUnmeasuredSpeedIsJudgedOnStreakAndSkill) {
  CompetenceGate gate;  // hardware: no velocity sensor
  EXPECT_GT(run(gate, 5000, 1.0f, false, kUnknown, 1.0f), 0.99f);
}

TEST(CompetenceGate, ACpgAtRestLeavesTheSkillAsItWas) {
  CompetenceGate gate;
  run(gate, 5000, 1.0f, false, kWalking, 1.0f);
  const float skill = gate.state().actor_skill;
  run(gate, 500, 1.0f, false, kWalking, kUnknown);  // the obstacle reflex stopped the CPG
  EXPECT_FLOAT_EQ(gate.state().actor_skill, skill);
}

TEST(MotorBlend, AdditiveBlendMixesCpgAndActorAndAddsCorrectionAndReflex) {
  JointArray cpg{}, actor{}, correction{}, reflex{};
  cpg.fill(0.5f);
  actor.fill(-0.5f);
  correction[3] = 0.2f;
  reflex[4] = 0.1f;
  MotorCommand command;
  blend_motor_command(BlendMode::kAdditive, 0.4f, cpg, actor, correction, reflex, command);
  EXPECT_FLOAT_EQ(command.u[0], 0.4f * 0.5f - 0.6f * 0.5f);
  EXPECT_FLOAT_EQ(command.u[3], 0.4f * 0.5f - 0.6f * 0.5f + 0.2f);
  EXPECT_FLOAT_EQ(command.u[4], 0.4f * 0.5f - 0.6f * 0.5f + 0.1f);
  blend_motor_command(BlendMode::kLinear, 0.4f, cpg, actor, correction, reflex, command);
  EXPECT_FLOAT_EQ(command.u[3], 0.4f * 0.5f - 0.6f * 0.5f);  // no correction in the linear form
}

TEST(MotorBlend, CommandIsClipped) {
  JointArray big{};
  big.fill(3.0f);
  MotorCommand command;
  blend_motor_command(BlendMode::kAdditive, 0.9f, big, big, big, big, command);
  for (float u : command.u) EXPECT_FLOAT_EQ(u, 1.0f);
}

}  // namespace
}  // namespace flocke
