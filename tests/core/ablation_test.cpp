// Ablations: each switches its mechanism off, and only through the configuration; an
// unknown name is an error that lists the known ones.
#include "core/ablation.h"
#include "core/synthetic_body.h"
#include "proto/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace flocke {
namespace {

BrainConfig without(std::string_view mechanism) {
  BrainConfig config;
  disable_mechanism(config, mechanism);
  return config;
}

TEST(Ablation, WithoutTheObstacleReflexAWallAt15CmNeitherBrakesNorTurns) {
  EXPECT_LT(ObstacleReflex(BrainConfig{}.obstacle).respond(0.15f).amplitude, 1.0f);
  const ObstacleResponse r = ObstacleReflex(without("obstacle-reflex").obstacle).respond(0.15f);
  EXPECT_EQ(r.amplitude, 1.0f);
  EXPECT_EQ(r.steer, 0.0f);
  EXPECT_FALSE(ObstacleReflex(without("obstacle-reflex").obstacle).respond(0.02f).reverse);
}

// The microzone taught by a full climbing fibre at 20 cm, then probed there.
float learnt_turn(const AvoidanceMicrozoneConfig& config) {
  AvoidanceMicrozone zone(config);
  for (int i = 0; i < 2000; ++i) zone.update(0.20f, 1.0f);
  return zone.update(0.20f, 0.0f);
}

TEST(Ablation, WithoutAvoidanceLearningTheMicrozoneNeverTurns) {
  EXPECT_GT(learnt_turn(BrainConfig{}.avoidance), 0.1f);
  EXPECT_EQ(learnt_turn(without("avoidance-learning").avoidance), 0.0f);
}

// A loaded brain's learnt weights: taught under the full configuration, then run without.
TEST(Ablation, WithoutAvoidanceLearningALoadedBrainsLearntTurnTurnsNothing) {
  AvoidanceMicrozone taught(BrainConfig{}.avoidance);
  for (int i = 0; i < 2000; ++i) taught.update(0.20f, 1.0f);
  AvoidanceMicrozone ablated(without("avoidance-learning").avoidance);
  ablated.mutable_state() = taught.state();
  EXPECT_EQ(ablated.update(0.20f, 0.0f), 0.0f);
}

// A bright light 90 degrees to the left, for a second, then the light lost for a second.
float phototaxis_steer(const PhototaxisPidConfig& config) {
  PhototaxisPid pid(config);
  float largest = 0.0f;
  for (int i = 0; i < 200; ++i)
    largest = std::max(largest, std::abs(pid.update(0.0f, 0.5f, 0.8f, 0.005f)));
  for (int i = 0; i < 200; ++i)
    largest = std::max(largest, std::abs(pid.steer_to_yaw(1.5f, 0.0f, 0.005f)));
  return largest;
}

TEST(Ablation, WithoutPhototaxisNeitherThePidNorTheLightMemorySteers) {
  EXPECT_GT(phototaxis_steer(BrainConfig{}.phototaxis), 0.1f);
  EXPECT_EQ(phototaxis_steer(without("phototaxis").phototaxis), 0.0f);
}

int tumbles(const RunAndTumbleConfig& config) {
  RunAndTumble rt(config);
  for (int i = 0; i < 1000; ++i) rt.update(0.8f, 0.6f);  // bright, well off to the left
  return rt.tumble_count();
}

TEST(Ablation, WithoutRunAndTumbleABrightLightToTheSideGivesNoTumble) {
  EXPECT_GT(tumbles(BrainConfig{}.run_and_tumble), 0);
  EXPECT_EQ(tumbles(without("run-and-tumble").run_and_tumble), 0);
}

float vor_steer(const VorSteeringConfig& config) {
  VorSteering vor(config);
  float steer = 0.0f;
  for (int i = 0; i < 50; ++i) steer = vor.update(0.6f, 1.0f, 0.5f);
  return steer;
}

TEST(Ablation, WithoutTheVorASeenBallIsNotTurnedTo) {
  EXPECT_GT(vor_steer(BrainConfig{}.vor), 0.1f);
  EXPECT_EQ(vor_steer(without("vor").vor), 0.0f);
}

// A brain on the synthetic body for `steps` steps, under `config`.
struct DrivenBrain {
  explicit DrivenBrain(const BrainConfig& config, int steps = 1500) : brain(config) {
    SyntheticBody body(7);
    MotorCommand command;
    for (int i = 0; i < steps; ++i) {
      brain.step(body.sensors(), command);
      body.apply(command);
      for (float a : brain.actor()) largest_actor = std::max(largest_actor, std::abs(a));
      largest_correction = std::max(largest_correction, brain.report().mean_abs_correction);
      if (i >= steps - 200) {  // the last second: past the CPG's 5,000-step maturation
        for (float u : brain.cpg_output()) late_cpg = std::max(late_cpg, std::abs(u));
      }
    }
  }
  Brain brain;
  float largest_actor = 0.0f;
  float largest_correction = 0.0f;
  float late_cpg = 0.0f;
};

TEST(Ablation, WithoutTheActorTheNetworkCommandsNothing) {
  EXPECT_GT(DrivenBrain(BrainConfig{}).largest_actor, 0.01f);
  EXPECT_EQ(DrivenBrain(without("actor")).largest_actor, 0.0f);
}

TEST(Ablation, WithoutRStdpNoWeightChanges) {
  for (const char* arm : {"", "r-stdp"}) {
    const BrainConfig config = *arm ? without(arm) : BrainConfig{};
    const std::vector<float> before = Brain(config).network().weights();
    const DrivenBrain driven(config);
    const std::vector<float> after = driven.brain.network().weights();
    // The readout's reward-learnt weights too (its imitation still learns).
    const float largest_v = driven.brain.decoder().state().reward_weight.abs().maxCoeff();
    if (*arm) {
      EXPECT_EQ(after, before);
      EXPECT_EQ(largest_v, 0.0f);
    } else {
      EXPECT_NE(after, before);
      EXPECT_GT(largest_v, 0.0f);
    }
    EXPECT_GT(driven.brain.decoder().state().weight.abs().maxCoeff(), 0.0f) << arm;
  }
}

TEST(Ablation, WithoutTheCerebellumThereIsNoCorrection) {
  EXPECT_GT(DrivenBrain(BrainConfig{}).largest_correction, 0.0f);
  EXPECT_EQ(DrivenBrain(without("cerebellum")).largest_correction, 0.0f);
}

TEST(Ablation, WithoutTheNetworkTheCpgAloneDrivesAtItsMatureAmplitude) {
  const DrivenBrain cpg_only(without("network"), 6000);
  EXPECT_EQ(cpg_only.brain.report().cpg_weight, 1.0f);
  EXPECT_EQ(cpg_only.largest_actor, 0.0f);
  EXPECT_EQ(cpg_only.largest_correction, 0.0f);
  EXPECT_EQ(cpg_only.brain.network().weights(), Brain(without("network")).network().weights());
  // A silenced actor alone leaves competence at 0, and with it the CPG's amplitude at its
  // start (0.5); the CPG-only arm matures to 0.8 on the clock.
  const DrivenBrain silenced(without("actor"), 6000);
  EXPECT_LT(silenced.brain.report().competence, 0.1f);
  EXPECT_GT(cpg_only.late_cpg, 1.4f * silenced.late_cpg);
}

TEST(Ablation, EveryListedMechanismCanBeSwitchedOffAndSaysWhatThatMeans) {
  ASSERT_FALSE(ablatable_mechanisms().empty());
  for (const auto& m : ablatable_mechanisms()) {
    BrainConfig config;
    EXPECT_NO_THROW(disable_mechanism(config, m.name)) << m.name;
    EXPECT_FALSE(m.effect.empty()) << m.name;
  }
}

TEST(Ablation, AnUnknownMechanismIsAnErrorListingTheKnownOnes) {
  BrainConfig config;
  try {
    disable_mechanism(config, "cortex");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    const std::string message = e.what();
    EXPECT_NE(message.find("'cortex'"), std::string::npos) << message;
    for (const auto& m : ablatable_mechanisms())
      EXPECT_NE(message.find(m.name), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace flocke
