// The motor readout: a fresh one commands nothing; motor imitation teaches it a periodic,
// phase-locked command and a sustained one from the network's rates; its gain silences it.
#include "core/motor_decoder.h"

#include <gtest/gtest.h>

#include <cmath>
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
  for (int step = 0; step < steps; ++step) {
    decoder.decode(network.step(step), kSubsteps, actor);
    target.fill(0.0f);
    target[0] = teacher(step);
    target[0] *= teacher_gain;  // what the CPG commands under the brainstem's gain
    decoder.learn(target, gain, share);
    // Against the whole pattern: the brain applies the gain to the actor after decoding.
    if (step >= steps - PhaseCodedNetwork::kPeriod) error += std::abs(actor[0] - teacher(step));
  }
  return error / PhaseCodedNetwork::kPeriod;
}

TEST(MotorDecoder, AFreshReadoutCommandsNothingWhateverTheNetworkFires) {
  const Topology topology = freenove_topology();
  MotorDecoder decoder({}, topology);
  PhaseCodedNetwork network(topology);
  JointArray actor{};
  for (int step = 0; step < 1000; ++step) {
    decoder.decode(network.step(step), kSubsteps, actor);
    for (float a : actor) ASSERT_EQ(a, 0.0f);
  }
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
  decoder.decode(network.step(3), kSubsteps, actor);
  for (float a : actor) EXPECT_EQ(a, 0.0f);  // ... and commands nothing
}

}  // namespace
}  // namespace flocke
