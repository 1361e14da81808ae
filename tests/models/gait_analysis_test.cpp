// Gait metrics on traces whose answers are known: a clean trot, and noise.
#include "models/gait_analysis.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/random.h"

namespace flocke {
namespace {

constexpr double kDt = 0.005;

// A trot at `hz`: FL and RR in phase, FR and RL half a cycle later.
std::vector<JointArray> trot(double hz, int steps) {
  std::vector<JointArray> joints(static_cast<std::size_t>(steps));
  for (int t = 0; t < steps; ++t) {
    const double phase = 2.0 * 3.14159265358979 * hz * t * kDt;
    for (int leg = 0; leg < kLegCount; ++leg) {
      const double offset = (leg == kFrontLeft || leg == kRearRight) ? 0.0 : 3.14159265358979;
      for (int kind = 0; kind < kJointsPerLeg; ++kind) {
        joints[static_cast<std::size_t>(t)][joint_index(leg, kind)] =
            static_cast<float>(0.3 * std::sin(phase + offset));
      }
    }
  }
  return joints;
}

TEST(GaitAnalysis, CleanTrotIsAntiPhaseLeftRightInPhaseDiagonalAndPeriodic) {
  const GaitMetrics g = analyze_gait(trot(1.0, 4000), kDt);
  EXPECT_LT(g.lr_correlation, -0.99);
  EXPECT_GT(g.diagonal_correlation, 0.99);
  EXPECT_NEAR(g.gait_frequency_hz, 1.0, 0.06);
  EXPECT_GT(g.fundamental_energy, 0.9);
  EXPECT_LT(g.periodicity_deviation, 0.01);
  EXPECT_EQ(g.cycles, 19);
  EXPECT_NEAR(g.joint_variance, 0.045, 0.002);  // 0.3^2 / 2
  EXPECT_LT(g.diagonal_asymmetry, 1e-6);
}

TEST(GaitAnalysis, NoiseHasHighEntropyAndLittleFundamentalEnergy) {
  std::vector<JointArray> joints(4000);
  Random random(3);
  for (auto& q : joints) {
    for (float& x : q) x = 0.1f * random.normal();
  }
  const GaitMetrics noise = analyze_gait(joints, kDt);
  const GaitMetrics clean = analyze_gait(trot(1.0, 4000), kDt);
  EXPECT_GT(noise.spectral_entropy_bits, clean.spectral_entropy_bits + 5.0);
  EXPECT_LT(noise.fundamental_energy, 0.05);
  EXPECT_LT(std::abs(noise.lr_correlation), 0.1);
}

TEST(GaitAnalysis, TooShortATraceGivesZeros) {
  const GaitMetrics g = analyze_gait(trot(1.0, 20), kDt);
  EXPECT_EQ(g.cycles, 0);
  EXPECT_EQ(g.lr_correlation, 0.0);
}

}  // namespace
}  // namespace flocke
