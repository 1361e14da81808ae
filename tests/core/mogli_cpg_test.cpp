// MogliCpg: half-centre alternation, the trot from any start, gait frequency, gain
// maturation, the autonomy floor, steering sign, coupling R-STDP and persistence.
#include "core/mogli_cpg.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "test_statistics.h"

namespace flocke {
namespace {

constexpr float kDt = 0.005f;  // one control step
constexpr int kTenSeconds = 2000;

using testing::pearson;

struct Trace {
  std::vector<std::vector<float>> joint = std::vector<std::vector<float>>(kMotorCount);
  std::vector<std::vector<float>> rate = std::vector<std::vector<float>>(kMogliNeuronCount);
  std::vector<float> phase;
};

Trace run(MogliCpg& cpg, const CpgDrive& drive, int steps, float dt = kDt) {
  Trace trace;
  JointArray out{};
  for (int i = 0; i < steps; ++i) {
    cpg.step(drive, dt, out);
    for (int j = 0; j < kMotorCount; ++j) trace.joint[j].push_back(out[j]);
    for (int n = 0; n < kMogliNeuronCount; ++n) trace.rate[n].push_back(cpg.state().rate[n]);
    trace.phase.push_back(cpg.phase_rad());
  }
  return trace;
}

// Upward zero crossings of a signal (interpolated sample times).
std::vector<double> upward_crossings(const std::vector<float>& signal) {
  std::vector<double> times;
  for (size_t t = 1; t < signal.size(); ++t) {
    if (signal[t - 1] < 0.0f && signal[t] >= 0.0f) {
      times.push_back(t - 1 + signal[t - 1] / (signal[t - 1] - signal[t]));
    }
  }
  return times;
}

// Frequency of the FL hip from its zero crossings after the first second.
double fl_hip_frequency_hz(const Trace& trace, float dt) {
  const std::vector<float>& hip = trace.joint[joint_index(kFrontLeft, kPitch)];
  const size_t skip = static_cast<size_t>(1.0f / dt);
  const std::vector<float> settled(hip.begin() + skip, hip.end());
  const std::vector<double> up = upward_crossings(settled);
  if (up.size() < 3) return 0.0;
  return (up.size() - 1) / ((up.back() - up.front()) * dt);
}

double mean_abs(const std::vector<float>& v, size_t from) {
  double sum = 0.0;
  for (size_t t = from; t < v.size(); ++t) sum += std::fabs(v[t]);
  return sum / (v.size() - from);
}

int hip(int leg) { return joint_index(leg, kPitch); }

void expect_trot(const Trace& trace, const char* label) {
  const auto& j = trace.joint;
  EXPECT_LE(pearson(j[hip(kFrontLeft)], j[hip(kFrontRight)]), -0.5) << label;
  EXPECT_LE(pearson(j[hip(kRearLeft)], j[hip(kRearRight)]), -0.5) << label;
  EXPECT_GE(pearson(j[hip(kFrontLeft)], j[hip(kRearRight)]), 0.5) << label;
  EXPECT_GE(pearson(j[hip(kFrontRight)], j[hip(kRearLeft)]), 0.5) << label;
}

TEST(MogliCpg, FlexorAndExtensorOfEveryJointAlternate) {
  for (int seed : {0, 3, 11}) {
    MogliCpg cpg;
    Random random(seed);
    if (seed != 0) cpg.reset(random);
    const Trace trace = run(cpg, CpgDrive{}, kTenSeconds);
    for (int j = 0; j < kMotorCount; ++j) {
      const std::vector<float>& flexor = trace.rate[2 * j];
      const std::vector<float>& extensor = trace.rate[2 * j + 1];
      EXPECT_LT(pearson(flexor, extensor), -0.4) << "seed " << seed << " joint " << j;
      // Never co-bursting: both above half their peak rate at the same step.
      const float peak_f = *std::max_element(flexor.begin(), flexor.end());
      const float peak_e = *std::max_element(extensor.begin(), extensor.end());
      ASSERT_GT(peak_f, 0.02f);
      ASSERT_GT(peak_e, 0.02f);
      int co_bursting = 0;
      for (size_t t = 0; t < flexor.size(); ++t) {
        if (flexor[t] > 0.5f * peak_f && extensor[t] > 0.5f * peak_e) ++co_bursting;
      }
      EXPECT_EQ(co_bursting, 0) << "seed " << seed << " joint " << j;
    }
  }
}

TEST(MogliCpg, TrotsFromItsDeterministicStart) {
  MogliCpg cpg;
  expect_trot(run(cpg, CpgDrive{}, kTenSeconds), "trot seed");
}

TEST(MogliCpg, CouplingFindsTheTrotFromRandomStarts) {
  for (int seed = 1; seed <= 6; ++seed) {
    MogliCpg cpg;
    Random random(seed);
    cpg.reset(random);
    expect_trot(run(cpg, CpgDrive{}, kTenSeconds), ("seed " + std::to_string(seed)).c_str());
  }
}

TEST(MogliCpg, WithoutCouplingTheLegsDoNotTrot) {
  // The trot is the coupling's doing: with it removed, random starts keep random phases.
  MogliCpgConfig config;
  config.coupling_current = 0.0f;
  int trotting = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    MogliCpg cpg(config);
    Random random(seed);
    cpg.reset(random);
    const Trace trace = run(cpg, CpgDrive{}, kTenSeconds);
    const auto& j = trace.joint;
    if (pearson(j[hip(kFrontLeft)], j[hip(kFrontRight)]) <= -0.5 &&
        pearson(j[hip(kFrontLeft)], j[hip(kRearRight)]) >= 0.5 &&
        pearson(j[hip(kRearLeft)], j[hip(kRearRight)]) <= -0.5) {
      ++trotting;
    }
  }
  EXPECT_LT(trotting, 3);
}

TEST(MogliCpg, OscillatesAtAGaitFrequencyForAnyControlPeriod) {
  MogliCpg fine;
  const double at_5ms = fl_hip_frequency_hz(run(fine, CpgDrive{}, kTenSeconds), kDt);
  EXPECT_GE(at_5ms, 0.5);
  EXPECT_LE(at_5ms, 2.0);
  MogliCpg coarse;
  const double at_20ms = fl_hip_frequency_hz(run(coarse, CpgDrive{}, 500, 0.02f), 0.02f);
  EXPECT_NEAR(at_20ms, at_5ms, 0.1 * at_5ms);
}

TEST(MogliCpg, FrequencyScaleSetsTheRhythm) {
  double previous = 0.0;
  for (float scale : {0.5f, 1.0f, 2.0f}) {
    CpgDrive drive;
    drive.frequency_scale = scale;
    MogliCpg cpg;
    const double f = fl_hip_frequency_hz(run(cpg, drive, 3000), kDt);
    EXPECT_GT(f, 1.2 * previous) << "scale " << scale;
    previous = f;
  }
}

TEST(MogliCpg, GainMaturesFromThreeToEightOverTwoThousandSteps) {
  MogliCpg cpg;
  EXPECT_FLOAT_EQ(cpg.output_gain(), 3.0f);
  JointArray out{};
  for (int i = 0; i < 1000; ++i) cpg.step(CpgDrive{}, kDt, out);
  EXPECT_FLOAT_EQ(cpg.output_gain(), 5.5f);
  for (int i = 0; i < 1000; ++i) cpg.step(CpgDrive{}, kDt, out);
  EXPECT_FLOAT_EQ(cpg.output_gain(), 8.0f);
  for (int i = 0; i < 500; ++i) cpg.step(CpgDrive{}, kDt, out);
  EXPECT_FLOAT_EQ(cpg.output_gain(), 8.0f);
  // The command is the smoothed rate difference times that gain and the joint factor.
  const float ema = cpg.state().output_ema[hip(kFrontLeft)];
  EXPECT_NEAR(out[hip(kFrontLeft)], std::clamp(ema * 8.0f, -1.0f, 1.0f), 1e-6f);
  EXPECT_NEAR(
      out[joint_index(kFrontLeft, kKnee)],
      std::clamp(cpg.state().output_ema[joint_index(kFrontLeft, kKnee)] * 8.0f * 0.8f, -1.0f, 1.0f),
      1e-6f);
  EXPECT_NEAR(out[joint_index(kFrontLeft, kYaw)],
              cpg.state().output_ema[joint_index(kFrontLeft, kYaw)] * 8.0f * 0.3f, 1e-6f);
}

TEST(MogliCpg, DriveNeverFallsBelowTheSeventyPercentFloor) {
  const MogliCpg cpg;
  CpgDrive full;
  const float full_drive = cpg.tonic_drive(full, true);
  EXPECT_NEAR(full_drive, 12.0f + 5.0f * full.norepinephrine, 1e-5f);
  for (float amplitude : {0.7f, 0.5f, 0.1f, 0.02f}) {
    CpgDrive weak;
    weak.amplitude_scale = amplitude;
    EXPECT_NEAR(cpg.tonic_drive(weak, true), 0.7f * full_drive, 1e-5f) << amplitude;
    EXPECT_NEAR(cpg.tonic_drive(weak, false), 0.7f * full_drive, 1e-5f) << amplitude;
  }
  CpgDrive strong;
  strong.amplitude_scale = 1.2f;
  EXPECT_NEAR(cpg.tonic_drive(strong, true), 1.2f * full_drive, 1e-4f);
}

TEST(MogliCpg, KeepsWalkingWhenAmplitudeIsAskedToBeTiny) {
  CpgDrive weak;
  weak.amplitude_scale = 0.1f;
  MogliCpg full_cpg, weak_cpg;
  const Trace full = run(full_cpg, CpgDrive{}, kTenSeconds);
  const Trace reduced = run(weak_cpg, weak, kTenSeconds);
  expect_trot(reduced, "amplitude 0.1");
  EXPECT_GT(mean_abs(reduced.joint[hip(kFrontLeft)], 1000),
            0.5 * mean_abs(full.joint[hip(kFrontLeft)], 1000));
}

TEST(MogliCpg, SteeringLeftSlowsAndShrinksTheLeftSide) {
  for (float steer : {0.5f, -0.5f}) {
    CpgDrive drive;
    drive.steer = steer;
    MogliCpg cpg;
    EXPECT_EQ(cpg.tonic_drive(drive, true) < cpg.tonic_drive(drive, false), steer > 0.0f);
    const Trace trace = run(cpg, drive, kTenSeconds);
    expect_trot(trace, steer > 0 ? "steer left" : "steer right");
    const double left =
        mean_abs(trace.joint[hip(kFrontLeft)], 1000) + mean_abs(trace.joint[hip(kRearLeft)], 1000);
    const double right = mean_abs(trace.joint[hip(kFrontRight)], 1000) +
                         mean_abs(trace.joint[hip(kRearRight)], 1000);
    if (steer > 0.0f) {
      EXPECT_LT(left, 0.8 * right);
    } else {
      EXPECT_LT(right, 0.8 * left);
    }
  }
}

TEST(MogliCpg, KneeIsLiftedWhileTheHipSwingsForward) {
  // Forward walk: the knee is flexed while the hip moves forward and extended while it
  // pushes back; walking backwards reverses that relation.
  for (bool reverse : {false, true}) {
    CpgDrive drive;
    drive.reverse = reverse;
    MogliCpg cpg;
    const Trace trace = run(cpg, drive, kTenSeconds);
    double relation = 0.0;
    for (int leg = 0; leg < kLegCount; ++leg) {
      const auto& h = trace.joint[hip(leg)];
      const auto& k = trace.joint[joint_index(leg, kKnee)];
      for (size_t t = 1000; t < h.size(); ++t) relation += (h[t] - h[t - 1]) * k[t];
    }
    if (reverse) {
      EXPECT_LT(relation, 0.0);
    } else {
      EXPECT_GT(relation, 0.0);
    }
  }
}

TEST(MogliCpg, PhaseCompletesOneTurnPerFlHipCycle) {
  MogliCpg cpg;
  const Trace trace = run(cpg, CpgDrive{}, kTenSeconds);
  int wraps = 0;
  for (size_t t = 1; t < trace.phase.size(); ++t) {
    ASSERT_GE(trace.phase[t], 0.0f);
    ASSERT_LT(trace.phase[t], 6.28318531f);
    if (trace.phase[t] < trace.phase[t - 1] - 3.0f) ++wraps;
  }
  const size_t cycles = upward_crossings(trace.joint[hip(kFrontLeft)]).size();
  EXPECT_GE(cycles, 5u);
  EXPECT_NEAR(wraps, static_cast<int>(cycles), 1);
}

TEST(MogliCpg, RewardedCoActivityStrengthensTheTrotCoupling) {
  MogliCpg rewarded, punished;
  JointArray out{};
  for (int i = 0; i < 4000; ++i) {
    rewarded.step(CpgDrive{}, kDt, out);
    rewarded.learn(1.0f);
    punished.step(CpgDrive{}, kDt, out);
    punished.learn(-1.0f);
  }
  const int fl = hip(kFrontLeft), fr = hip(kFrontRight), rr = hip(kRearRight);
  const float prior_contra = rewarded.prior_coupling()[fl * kMotorCount + fr];
  const float prior_diag = rewarded.prior_coupling()[fl * kMotorCount + rr];
  // Anti-phase legs get more inhibition, in-phase legs more excitation; punishment the
  // opposite.
  EXPECT_LT(rewarded.coupling(fl, fr), prior_contra - 1.0f);
  EXPECT_GT(rewarded.coupling(fl, rr), prior_diag + 1.0f);
  EXPECT_GT(punished.coupling(fl, fr), prior_contra + 1.0f);
  EXPECT_LT(punished.coupling(fl, rr), prior_diag - 1.0f);
  // The matrix stays symmetric and the innate wiring stays the wiring.
  for (int j = 0; j < kMotorCount; ++j) {
    for (int k = 0; k < kMotorCount; ++k) {
      EXPECT_FLOAT_EQ(rewarded.coupling(j, k), rewarded.coupling(k, j));
      if (rewarded.prior_coupling()[j * kMotorCount + k] == 0.0f) {
        EXPECT_EQ(rewarded.coupling(j, k), 0.0f);
      }
    }
  }
  expect_trot(run(rewarded, CpgDrive{}, kTenSeconds), "after reward");
}

TEST(MogliCpg, LearnedCouplingIsBounded) {
  MogliCpg cpg;
  JointArray out{};
  for (int i = 0; i < 3000; ++i) {
    cpg.step(CpgDrive{}, kDt, out);
    cpg.learn(i < 1500 ? 1e6f : -1e6f);
    for (float w : cpg.state().coupling) {
      ASSERT_GE(w, cpg.config().weight_min);
      ASSERT_LE(w, cpg.config().weight_max);
    }
  }
  for (float u : out) EXPECT_TRUE(std::isfinite(u));
}

TEST(MogliCpg, FullInhibitionHoldsTheStandPose) {
  MogliCpg cpg;
  CpgDrive stopped;
  stopped.inhibition = 0.0f;
  JointArray out{};
  out.fill(0.5f);
  for (int i = 0; i < 200; ++i) {
    cpg.step(stopped, kDt, out);
    for (float u : out) ASSERT_EQ(u, 0.0f);
  }
}

TEST(MogliCpg, RestoredStateContinuesBitIdentically) {
  MogliCpg original;
  Random random(7);
  original.reset(random);
  CpgDrive drive;
  drive.steer = 0.3f;
  JointArray out{};
  for (int i = 0; i < 1234; ++i) {
    original.step(drive, kDt, out);
    original.learn(0.5f);
  }
  MogliCpg restored;
  restored.mutable_state() = original.state();
  JointArray a{}, b{};
  for (int i = 0; i < 1000; ++i) {
    original.step(drive, kDt, a);
    original.learn(0.5f);
    restored.step(drive, kDt, b);
    restored.learn(0.5f);
    ASSERT_EQ(a, b) << "step " << i;
  }
  EXPECT_EQ(original.phase_rad(), restored.phase_rad());
}

}  // namespace
}  // namespace flocke
