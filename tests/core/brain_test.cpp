// The whole brain: determinism, persistence (bit-identical continuation), topology
// mismatch errors, counters and the competence hand-over in miniature.
#include "core/brain.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "core/brain_state.h"
#include "core/synthetic_body.h"
#include "scripted_sensors.h"

namespace flocke {
namespace {

BrainConfig config_with(std::uint64_t seed, CpgKind cpg = CpgKind::kSine,
                        std::string preset = "freenove-560") {
  BrainConfig config;
  config.seed = seed;
  config.cpg = cpg;
  config.preset = std::move(preset);
  return config;
}

// Runs `brain` on a synthetic body for `steps`, recording the spike raster (as the
// indices of spiking neurons per substep-of-step) and the commands.
struct Trace {
  std::vector<std::vector<float>> spikes;
  std::vector<MotorCommand> commands;
};

Trace run(Brain& brain, SyntheticBody& body, int steps) {
  Trace trace;
  MotorCommand command;
  for (int i = 0; i < steps; ++i) {
    brain.step(body.sensors(), command);
    body.apply(command);
    const auto& counts = brain.network().step_spike_count();
    trace.spikes.emplace_back(counts.data(), counts.data() + counts.size());
    trace.commands.push_back(command);
  }
  return trace;
}

// The name of the first part where two saved states differ, or "" when they are equal.
std::string first_difference(const proto::BrainState& a, const proto::BrainState& b) {
  proto::BrainState header_a = a, header_b = b;
  header_a.clear_tensors();
  header_b.clear_tensors();
  if (header_a.SerializeAsString() != header_b.SerializeAsString()) return "header";
  if (a.tensors_size() != b.tensors_size()) return "tensor count";
  for (int i = 0; i < a.tensors_size(); ++i) {
    if (a.tensors(i).SerializeAsString() != b.tensors(i).SerializeAsString())
      return a.tensors(i).name();
  }
  return "";
}

// The same recording on the scripted stream (ball, light, obstacles, falls), with an
// episode reset at `reset_at` steps from the start of the stream.
Trace run_scripted(Brain& brain, testing::ScriptedSensors& sensors, int first, int steps,
                   int reset_at) {
  Trace trace;
  MotorCommand command;
  for (int i = first; i < first + steps; ++i) {
    if (i == reset_at) brain.reset_episode();
    brain.step(sensors.at(i), command);
    sensors.apply(command);
    const auto& counts = brain.network().step_spike_count();
    trace.spikes.emplace_back(counts.data(), counts.data() + counts.size());
    trace.commands.push_back(command);
  }
  return trace;
}

bool same_commands(const std::vector<MotorCommand>& a, const std::vector<MotorCommand>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].u != b[i].u) return false;
  }
  return true;
}

TEST(BrainDeterminism, SameSeedSameSpikeRaster) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Brain a(config_with(seed)), b(config_with(seed));
    SyntheticBody body_a(seed), body_b(seed);
    const Trace ta = run(a, body_a, 300), tb = run(b, body_b, 300);
    EXPECT_EQ(ta.spikes, tb.spikes) << "seed " << seed;
    EXPECT_TRUE(same_commands(ta.commands, tb.commands)) << "seed " << seed;
  }
}

TEST(BrainDeterminism, OtherSeedOtherSpikeRaster) {
  Brain a(config_with(1)), b(config_with(2));
  SyntheticBody body_a(1), body_b(1);  // same sensors: the brains alone differ
  const Trace ta = run(a, body_a, 300), tb = run(b, body_b, 300);
  EXPECT_NE(ta.spikes, tb.spikes);
  double total = 0;
  for (const auto& step : ta.spikes)
    for (float s : step) total += s;
  EXPECT_GT(total, 1000.0);  // the network is active, not trivially equal-by-silence
}

class BrainPersistence : public ::testing::TestWithParam<std::tuple<std::string, CpgKind>> {};

// Saved on a stream that shows a ball, loses and finds a light, meets obstacles, falls on
// its side and then onto its back, and is reset after that: at step 3,515 the righting
// reflex is kicking on its back, at 3,540 it is rolling over. Every path's state must
// carry over.
TEST_P(BrainPersistence, SaveRestoreContinuesBitIdentically) {
  const auto [preset, cpg] = GetParam();
  constexpr int kTail = 1300, kResetAt = 4200;
  for (const auto& [seed, kSaveAt] : {std::pair{5u, 3515}, std::pair{6u, 3540}}) {
    Brain uninterrupted(config_with(seed, cpg, preset));
    testing::ScriptedSensors sensors_a(seed);
    run_scripted(uninterrupted, sensors_a, 0, kSaveAt, kResetAt);
    const Trace tail_a = run_scripted(uninterrupted, sensors_a, kSaveAt, kTail, kResetAt);

    Brain first_half(config_with(seed, cpg, preset));
    testing::ScriptedSensors sensors_b(seed);
    run_scripted(first_half, sensors_b, 0, kSaveAt, kResetAt);
    const std::string bytes = save_brain_state(first_half).SerializeAsString();
    proto::BrainState parsed;
    ASSERT_TRUE(parsed.ParseFromString(bytes));
    Brain restored = restore_brain(parsed, config_with(999, CpgKind::kSine, preset));
    const Trace tail_b = run_scripted(restored, sensors_b, kSaveAt, kTail, kResetAt);

    EXPECT_EQ(tail_a.spikes, tail_b.spikes) << preset << " seed " << seed;
    EXPECT_TRUE(same_commands(tail_a.commands, tail_b.commands)) << preset << " seed " << seed;
    EXPECT_EQ(first_difference(save_brain_state(uninterrupted), save_brain_state(restored)), "");
  }
}

INSTANTIATE_TEST_SUITE_P(PresetsAndCpgs, BrainPersistence,
                         ::testing::Values(std::tuple{std::string("freenove-560"), CpgKind::kSine},
                                           std::tuple{std::string("freenove-560"),
                                                      CpgKind::kFreenove},
                                           std::tuple{std::string("freenove-560"), CpgKind::kMogli},
                                           std::tuple{std::string("freenove-232"), CpgKind::kSine},
                                           std::tuple{std::string("go2"), CpgKind::kSine}));

TEST(BrainPersistence, RoundTripIsBitIdentical) {
  Brain brain(config_with(8));
  SyntheticBody body(8);
  run(brain, body, 250);
  const proto::BrainState saved = save_brain_state(brain);
  const Brain restored = restore_brain(saved, config_with(8));
  EXPECT_EQ(first_difference(saved, save_brain_state(restored)), "");
}

TEST(BrainPersistence, MismatchedTopologyIsAClearError) {
  const proto::BrainState small =
      save_brain_state(Brain(config_with(1, CpgKind::kSine, "freenove-232")));
  try {
    restore_brain(small, config_with(1));
    FAIL() << "restored a freenove-232 brain as freenove-560";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("freenove-232"), std::string::npos) << message;
    EXPECT_NE(message.find("freenove-560"), std::string::npos) << message;
    EXPECT_NE(message.find("fingerprint"), std::string::npos) << message;
  }
  proto::BrainState tampered = save_brain_state(Brain(config_with(1)));
  tampered.set_topology_fingerprint(tampered.topology_fingerprint() ^ 1);
  EXPECT_THROW(restore_brain(tampered, config_with(1)), Error);
}

TEST(BrainPersistence, MissingOrMisshapenTensorsAreClearErrors) {
  proto::BrainState state = save_brain_state(Brain(config_with(1)));
  proto::BrainState missing = state;
  missing.mutable_tensors()->RemoveLast();
  EXPECT_THROW(restore_brain(missing, config_with(1)), Error);
  proto::BrainState misshapen = state;
  for (auto& t : *misshapen.mutable_tensors()) {
    if (t.name() == "snn.v") t.mutable_floats()->RemoveLast();
  }
  try {
    restore_brain(misshapen, config_with(1));
    FAIL() << "restored a brain with a short snn.v";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("snn.v"), std::string::npos);
  }
  proto::BrainState bad_target = state;
  for (auto& t : *bad_target.mutable_tensors()) {
    if (t.name() == "topology.post") t.set_ints(0, 100000);
  }
  EXPECT_THROW(restore_brain(bad_target, config_with(1)), Error);
}

// A crafted or damaged file is refused with Error, never loaded into a brain
// that would command NaN, overflow a counter or run an inverted gait.
TEST(BrainPersistence, OutOfRangeValuesAreRefused) {
  const proto::BrainState good = save_brain_state(Brain(config_with(1)));
  auto with = [&](const std::string& name, auto change) {
    proto::BrainState bad = good;
    bool found = false;
    for (auto& t : *bad.mutable_tensors()) {
      if (t.name() == name) {
        change(t);
        found = true;
      }
    }
    EXPECT_TRUE(found) << name;
    return bad;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<proto::BrainState> hostile = {
      with("cerebellum.v_apical", [&](proto::Tensor& t) { t.set_floats(0, nan); }),
      with("gate.competence",
           [&](proto::Tensor& t) { t.set_floats(0, std::numeric_limits<float>::infinity()); }),
      with("snn.v", [&](proto::Tensor& t) { t.set_floats(3, nan); }),
      with("gate.stable_streak", [](proto::Tensor& t) { t.set_ints(0, 2147483647); }),
      with("gate.stable_streak", [](proto::Tensor& t) { t.set_ints(0, 5000000000ll); }),
      with("tumble.phase", [](proto::Tensor& t) { t.set_ints(0, 7); }),
      with("posture.posture", [](proto::Tensor& t) { t.set_ints(0, -1); }),
      with("mogli.substep_carry_ms", [](proto::Tensor& t) { t.set_floats(0, 1e30f); }),
      with("spinal_cpg.maturation_step", [](proto::Tensor& t) { t.set_ints(0, -5); }),
      with("snn.spiked", [](proto::Tensor& t) { t.set_floats(0, 0.5f); }),
      with("readout.weight", [](proto::Tensor& t) { t.set_floats(7, 1e38f); }),
      with("readout.weight", [&](proto::Tensor& t) { t.set_floats(0, nan); }),
      with("readout.bias", [](proto::Tensor& t) { t.set_floats(2, -3.0f); }),
      with("readout.rate", [](proto::Tensor& t) { t.set_floats(1, -1.0f); }),
      with("readout.rate", [](proto::Tensor& t) { t.set_floats(1, 3e38f); }),
      with("readout.mean_rate", [](proto::Tensor& t) { t.set_floats(0, 2.0f); }),
      with("gate.velocity_ema_m_s", [](proto::Tensor& t) { t.set_floats(0, 3e38f); }),
      with("gate.actor_skill", [](proto::Tensor& t) { t.set_floats(0, 1.5f); }),
      with("readout.reward_weight", [](proto::Tensor& t) { t.set_floats(5, 2.5f); }),
      with("readout.eligibility", [](proto::Tensor& t) { t.set_floats(0, -0.5f); }),
      with("readout.exploration", [](proto::Tensor& t) { t.set_floats(3, 50.0f); }),
      with("readout.exploration", [](proto::Tensor& t) { t.set_floats(3, 0.9f); }),
      with("readout.gait_reward_primed", [](proto::Tensor& t) { t.set_ints(0, 9); }),
      with("readout.gait_reward_baseline", [&](proto::Tensor& t) { t.set_floats(0, nan); }),
      with("readout.gait_reward_baseline", [](proto::Tensor& t) { t.set_floats(0, 1e30f); }),
  };
  for (std::size_t i = 0; i < hostile.size(); ++i) {
    EXPECT_THROW(restore_brain(hostile[i], config_with(1)), Error) << "case " << i;
  }
  EXPECT_NO_THROW(restore_brain(good, config_with(1)));
}

// A brain saved before the learnt readout has no readout.* and no gate skill tensors: it
// loads with a fresh readout (weights 0), which learns again.
TEST(BrainPersistence, ABrainSavedBeforeTheReadoutLoadsWithAFreshOne) {
  Brain trained(config_with(1));
  SyntheticBody body(1);
  run(trained, body, 300);
  ASSERT_GT(trained.decoder().state().weight.abs().maxCoeff(), 0.0f);
  proto::BrainState old = save_brain_state(trained);
  auto& tensors = *old.mutable_tensors();
  for (int i = tensors.size() - 1; i >= 0; --i) {
    const std::string& name = tensors.Get(i).name();
    if (name.rfind("readout.", 0) == 0 || name == "gate.actor_skill" ||
        name == "gate.velocity_ema_m_s")
      tensors.DeleteSubrange(i, 1);
  }
  const Brain loaded = restore_brain(old, config_with(1));
  EXPECT_EQ(loaded.decoder().state().weight.abs().maxCoeff(), 0.0f);
  EXPECT_EQ(loaded.gate().state().actor_skill, 0.0f);
  EXPECT_EQ(loaded.gate().competence(), trained.gate().competence());
}

// A state holding a tensor its layout does not name (padding, a typo, another build's
// state) is refused, naming it and how many there are; the same tensor twice too. Only
// the decoder.* of brains saved before the readout are known to be retired.
TEST(BrainPersistence, TensorsTheLayoutDoesNotNameOrNamesTwiceAreRefused) {
  const proto::BrainState good = save_brain_state(Brain(config_with(1)));
  proto::BrainState padded = good;
  for (const char* name : {"snn.vv", "junk", "decoder.rates"}) {
    proto::Tensor* t = padded.add_tensors();
    t->set_name(name);
    t->add_floats(0.5f);
  }
  try {
    check_brain_state(padded);
    FAIL() << "a padded state passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("3 tensors"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'snn.vv'"), std::string::npos) << e.what();
  }
  proto::BrainState twice = good;
  *twice.add_tensors() = good.tensors(5);
  try {
    restore_brain(twice, config_with(1));
    FAIL() << "a state with a tensor twice restored";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(good.tensors(5).name()), std::string::npos) << e.what();
  }
  proto::BrainState retired = good;
  for (const char* name : {"decoder.rate", "decoder.baseline"}) {
    proto::Tensor* t = retired.add_tensors();
    t->set_name(name);
    t->add_floats(0.5f);
  }
  EXPECT_NO_THROW(check_brain_state(retired));
}

TEST(BrainPersistence, UnknownConfiguredPresetIsABrainStateError) {
  const proto::BrainState state = save_brain_state(Brain(config_with(1)));
  EXPECT_THROW(restore_brain(state, config_with(1, CpgKind::kSine, "freenove-999")), Error);
}

TEST(BrainCounters, SessionsAndStepsAccumulateAcrossSaves) {
  Brain brain(config_with(3));
  SyntheticBody body(3);
  brain.begin_session();
  run(brain, body, 120);
  brain.end_session();
  Brain next = restore_brain(save_brain_state(brain), config_with(3));
  next.begin_session();
  run(next, body, 80);
  next.end_session();
  EXPECT_EQ(next.counters().session_count, 2u);
  EXPECT_EQ(next.counters().total_steps, 200u);
  EXPECT_EQ(next.counters().session_steps, 80u);
}

TEST(BrainGate, FreshBrainStartsOnTheCpgAndALoadedOneKeepsItsCompetence) {
  Brain fresh(config_with(4));
  SyntheticBody body(4);
  MotorCommand command;
  fresh.step(body.sensors(), command);
  EXPECT_LT(fresh.report().competence, 0.01f);
  EXPECT_NEAR(fresh.report().cpg_weight, 0.90f, 0.01f);
  // The readout learns to walk by imitating the CPG, and competence follows its skill.
  run(fresh, body, 8000);
  const float earned = fresh.gate().competence();
  EXPECT_GT(earned, 0.9f);

  Brain loaded = restore_brain(save_brain_state(fresh), config_with(4));
  loaded.step(body.sensors(), command);
  EXPECT_NEAR(loaded.report().competence, earned, 0.01f);
  EXPECT_LT(loaded.report().cpg_weight, 0.45f);
}

TEST(BrainSteering, LightOnTheLeftTurnsLeftAndOnTheRightTurnsRight) {
  for (float heading : {0.4f, -0.4f}) {
    Brain brain(config_with(2));
    Sensors s;
    s.light_brightness = 0.8f;
    s.light_heading = heading;
    MotorCommand command;
    for (int i = 0; i < 20; ++i) brain.step(s, command);
    EXPECT_GT(brain.report().steer * heading, 0.0f) << "heading " << heading;
  }
  for (float heading : {0.3f, -0.3f}) {
    Brain brain(config_with(2));
    Sensors s;
    s.ball_visible = true;
    s.ball_distance_m = 2.0f;
    s.ball_heading = heading;
    MotorCommand command;
    for (int i = 0; i < 20; ++i) brain.step(s, command);
    EXPECT_GT(brain.report().steer * heading, 0.0f) << "ball heading " << heading;
  }
}

TEST(BrainSteering, ObstacleAheadBrakesTheGait) {
  Brain brain(config_with(2));
  Sensors s;
  s.range_m = 0.2f;
  MotorCommand command;
  brain.step(s, command);
  EXPECT_LT(brain.report().gait_amplitude, 1.0f);
  s.range_m = kRangeMaxM;
  brain.step(s, command);
  EXPECT_FLOAT_EQ(brain.report().gait_amplitude, 1.0f);
}

// The echo of a ball the robot is walking up to is the ball: no brake, no turn away, so the
// robot can touch it. An echo nearer than the ball's near side is an obstacle in between.
TEST(BrainSteering, TheEchoOfTheBallAheadDoesNotBrakeButAnObstacleBeforeItDoes) {
  const auto amplitude_with_echo = [](float range_m, float ball_distance_m, float ball_heading) {
    Brain brain(config_with(2));
    Sensors s;
    s.ball_visible = true;
    s.ball_distance_m = ball_distance_m;
    s.ball_heading = ball_heading;
    s.range_m = range_m;
    MotorCommand command;
    brain.step(s, command);
    return brain.report().gait_amplitude;
  };
  EXPECT_FLOAT_EQ(amplitude_with_echo(0.2f, 0.4f, 0.0f), 1.0f);    // the ball's near side
  EXPECT_FLOAT_EQ(amplitude_with_echo(0.15f, 0.4f, 0.05f), 1.0f);  // ahead, just off centre
  EXPECT_LT(amplitude_with_echo(0.2f, 0.4f, 0.5f), 1.0f);  // the ball aside: the echo is else
  EXPECT_LT(amplitude_with_echo(0.2f, 1.5f, 0.0f), 1.0f);  // something between it and the ball
}

}  // namespace
}  // namespace flocke
