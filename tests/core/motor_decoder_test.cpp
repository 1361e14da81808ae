// The motor readout: a fresh one commands nothing but its exploration; motor imitation
// teaches it a periodic, phase-locked command and a sustained one from the network's
// rates; reward learning adds what the gait's reward pays for; its gain silences it.
#include "core/motor_decoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace flocke {
namespace {

constexpr float kPi = 3.14159265f;
constexpr int kSubsteps = 3;

// Spike counts of a network whose first 16 mossy fibres fire in turn over a 40-step cycle
// (a phase code, as the encoder's CPG phase channels drive them), the rest silent.
class PhaseCodedNetwork {
 public:
  explicit PhaseCodedNetwork(const Topology& topology)
      : spikes_(static_cast<std::size_t>(topology.neuron_count), 0.0f) {}
  const float* step(int step) {
    std::fill(spikes_.begin(), spikes_.end(), 0.0f);
    const int cell = (step % kPeriod) * 16 / kPeriod;
    spikes_[static_cast<std::size_t>(cell)] = kSubsteps;
    return spikes_.data();
  }
  static float phase_rad(int step) {
    return 2.0f * kPi * static_cast<float>(step % kPeriod) / kPeriod;
  }
  static constexpr int kPeriod = 40;

 private:
  std::vector<float> spikes_;
};

Topology freenove_topology() {
  Random random(1);
  return build_topology(freenove_560_preset(), random);
}

// Mean over the last cycle of |actor - teacher| for actuator 0 while the readout runs
// `steps` with imitation at `share`; `teacher(step)` is actuator 0's target.
template <typename Teacher>
float imitation_error(MotorDecoder& decoder, int steps, float share, Teacher teacher,
                      float teacher_gain = 1.0f) {
  const Topology topology = freenove_topology();
  PhaseCodedNetwork network(topology);
  JointArray actor{}, target{}, gain{};
  gain.fill(1.0f);
  gain[0] = teacher_gain;
  float error = 0.0f;
  Random random(7);
  for (int step = 0; step < steps; ++step) {
    decoder.decode(network.step(step), kSubsteps, actor, random);
    target.fill(0.0f);
    target[0] = teacher(step);
    target[0] *= teacher_gain;  // what the CPG commands under the brainstem's gain
    decoder.learn(target, gain, share);
    // Against the whole pattern: the brain applies the gain to the actor after decoding.
    if (step >= steps - PhaseCodedNetwork::kPeriod) error += std::abs(actor[0] - teacher(step));
  }
  return error / PhaseCodedNetwork::kPeriod;
}

MotorDecoderConfig without_reward_learning() {
  MotorDecoderConfig config;
  config.reward_rate = 0.0f;
  return config;
}

TEST(MotorDecoder, AFreshReadoutCommandsNothingButItsExplorationWhateverTheNetworkFires) {
  const Topology topology = freenove_topology();
  MotorDecoder quiet(without_reward_learning(), topology), exploring({}, topology);
  PhaseCodedNetwork network(topology);
  JointArray actor{};
  Random random(7);
  float largest = 0.0f;
  for (int step = 0; step < 1000; ++step) {
    quiet.decode(network.step(step), kSubsteps, actor, random);
    for (float a : actor) ASSERT_EQ(a, 0.0f);
    exploring.decode(network.step(step), kSubsteps, actor, random);
    for (float a : actor) largest = std::max(largest, std::abs(a));
  }
  EXPECT_GT(largest, 0.0f);
  EXPECT_LT(largest, 0.15f);  // a few sd of 0.02: exploration, not a command
}

// A toy body whose speed is the actuator 0 stroke in phase with the network's cycle
// (smoothed over 10 steps, as a body answers a stride): imitating a 0.4 sine earns a
// speed; a larger stroke earns more, which only reward learning can find.
struct Stroke {
  float in_phase = 0.0f;  // mean actor[0] x sin(phase) over the last cycle, x 2
  float largest_v = 0.0f;
};
Stroke stroke_after(MotorDecoder& decoder, int steps, bool speed_known = true) {
  const Topology topology = freenove_topology();
  PhaseCodedNetwork network(topology);
  JointArray actor{}, target{}, gain{};
  gain.fill(1.0f);
  Random random(3);
  float speed = 0.0f;
  Stroke out;
  for (int step = 0; step < steps; ++step) {
    const float phase = PhaseCodedNetwork::phase_rad(step);
    decoder.decode(network.step(step), kSubsteps, actor, random);
    target.fill(0.0f);
    target[0] = 0.4f * std::sin(phase);
    decoder.learn(target, gain, 1.0f);
    speed += 0.1f * (actor[0] * std::sin(phase) - speed);
    decoder.learn_from_gait(speed_known ? speed : std::numeric_limits<float>::quiet_NaN(), 1.0f);
    if (step >= steps - PhaseCodedNetwork::kPeriod)
      out.in_phase += 2.0f * actor[0] * std::sin(phase) / PhaseCodedNetwork::kPeriod;
  }
  out.largest_v = decoder.state().reward_weight.abs().maxCoeff();
  return out;
}

TEST(MotorDecoder, RewardLearningAddsTheStrokeThatEarnsSpeedAndWithoutItTheCpgsStays) {
  for (const float rate : {10.0f, 20.0f, 40.0f}) {
    MotorDecoderConfig config;
    config.reward_rate = rate;
    MotorDecoder learning(config, freenove_topology());
    // Past the teacher's 0.4 (the control arm's).
    EXPECT_GT(stroke_after(learning, 40000).in_phase, 0.46f) << rate;
  }
  MotorDecoder control(without_reward_learning(), freenove_topology());
  EXPECT_NEAR(stroke_after(control, 40000).in_phase, 0.4f, 0.04f);
}

TEST(MotorDecoder, WithoutExplorationOrRewardLearningThereIsNoNoiseButVStillDrives) {
  const Topology topology = freenove_topology();
  MotorDecoder decoder({}, topology);
  PhaseCodedNetwork network(topology);
  JointArray actor{};
  Random random(7);
  for (int step = 0; step < 200; ++step)
    decoder.decode(network.step(step), kSubsteps, actor, random);
  float noise = 0.0f;
  for (float x : decoder.state().exploration) noise = std::max(noise, std::abs(x));
  EXPECT_GT(noise, 0.0f);
  decoder.decode(network.step(0), kSubsteps, actor, random, false);
  for (float x : decoder.state().exploration) EXPECT_EQ(x, 0.0f);
  // A loaded brain under --without r-stdp: no noise, and what V learnt still drives.
  MotorDecoder learnt(without_reward_learning(), topology);
  learnt.mutable_state().reward_weight.fill(0.5f);
  for (int step = 0; step < 200; ++step)
    learnt.decode(network.step(step), kSubsteps, actor, random);
  for (float x : learnt.state().exploration) EXPECT_EQ(x, 0.0f);
  float largest = 0.0f;
  for (float a : actor) largest = std::max(largest, std::abs(a));
  EXPECT_GT(largest, 0.0f);
}

TEST(MotorDecoder, AnUnknownSpeedTeachesNothingFromReward) {
  MotorDecoder decoder({}, freenove_topology());
  EXPECT_EQ(stroke_after(decoder, 3000, false).largest_v, 0.0f);
}

TEST(MotorDecoder, ImitationTeachesAPhaseLockedCommandAndWithoutItNothingIsLearnt) {
  const auto sine = [](int step) { return 0.4f * std::sin(PhaseCodedNetwork::phase_rad(step)); };
  MotorDecoder taught({}, freenove_topology());
  EXPECT_LT(imitation_error(taught, 20000, 1.0f, sine), 0.06f);  // mean |sine| is 0.25
  MotorDecoderConfig no_imitation;
  no_imitation.imitation_rate = 0.0f;
  MotorDecoder untaught(no_imitation, freenove_topology());
  EXPECT_GT(imitation_error(untaught, 20000, 1.0f, sine), 0.2f);  // the control arm
}

TEST(MotorDecoder, ASustainedCommandPasses) {
  // The old decoder subtracted each output's own slow mean, so nothing sustained could pass.
  MotorDecoder decoder({}, freenove_topology());
  EXPECT_LT(imitation_error(decoder, 20000, 1.0f, [](int) { return 0.5f; }), 0.02f);
}

// Under a brainstem gain (a turn shortening this leg's stride) the readout still learns
// the whole pattern; a leg the brainstem holds still teaches nothing.
TEST(MotorDecoder, ImitationLearnsThePatternUnderTheBrainstemsGain) {
  const auto sine = [](int step) { return 0.4f * std::sin(PhaseCodedNetwork::phase_rad(step)); };
  MotorDecoder halved({}, freenove_topology());
  EXPECT_LT(imitation_error(halved, 20000, 1.0f, sine, 0.5f), 0.06f);  // against the whole sine
  MotorDecoder held({}, freenove_topology());
  imitation_error(held, 5000, 1.0f, sine, 0.0f);
  const Eigen::Map<const Eigen::Matrix<float, kMotorCount, Eigen::Dynamic>> w(
      held.state().weight.data(), kMotorCount, held.read_cell_count());
  EXPECT_EQ(w.row(0).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(MotorDecoder, GainZeroSilencesATaughtReadout) {
  MotorDecoderConfig silenced;
  silenced.gain = 0.0f;
  MotorDecoder decoder(silenced, freenove_topology());
  const auto sine = [](int step) { return 0.4f * std::sin(PhaseCodedNetwork::phase_rad(step)); };
  imitation_error(decoder, 5000, 1.0f, sine);
  EXPECT_GT(decoder.state().weight.abs().maxCoeff(), 0.0f);  // it learnt ...
  const Topology topology = freenove_topology();
  PhaseCodedNetwork network(topology);
  JointArray actor{};
  Random random(7);
  decoder.decode(network.step(3), kSubsteps, actor, random);
  for (float a : actor) EXPECT_EQ(a, 0.0f);  // ... and commands nothing
}

}  // namespace
}  // namespace flocke
