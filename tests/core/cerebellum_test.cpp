// The cerebellum: sparse PF wiring, Golgi control, calcium-graded LTD and CF-silent LTP,
// DCN rebound, the push-minus-pull correction with its ramp and upright gate, episode
// reset, and exact continuation from a restored state.
#include "core/cerebellum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/inferior_olive.h"
#include "core/random.h"

namespace flocke {
namespace {

constexpr int kSubsteps = 3;
constexpr int kGranules = 269;

CerebellumConfig config_269() { return CerebellumConfig{}; }

// Spike counts of one step: cells [0, active) spike with probability p in each substep.
std::vector<float> granule_counts(Random& random, int active, float p) {
  std::vector<float> counts(kGranules, 0.0f);
  for (int i = 0; i < active; ++i) {
    for (int k = 0; k < kSubsteps; ++k) counts[i] += random.bernoulli(p) ? 1.0f : 0.0f;
  }
  return counts;
}

ClimbingFibres uniform_cf(float value) {
  ClimbingFibres cf;
  cf.fill(value);
  return cf;
}

float weight_sum(const Cerebellum& cb, int purkinje) {
  const auto& s = cb.state();
  float sum = 0.0f;
  for (std::uint32_t j = s.synapse_begin[purkinje]; j < s.synapse_begin[purkinje + 1]; ++j) {
    sum += s.weight[j];
  }
  return sum;
}

TEST(Cerebellum, ParallelFibresAreSparseWithScaledInitialWeights) {
  const CerebellumConfig config = config_269();
  const float w0 = 0.5f / std::sqrt(config.pf_probability * kGranules);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Random random(seed);
    const Cerebellum cb(config, kGranules, random);
    const auto& s = cb.state();
    const double fraction = static_cast<double>(cb.synapse_count()) / (kGranules * kPurkinjeCount);
    EXPECT_NEAR(fraction, config.pf_probability, 0.03);
    for (int k = 0; k < kPurkinjeCount; ++k) {
      const int fan_in = static_cast<int>(s.synapse_begin[k + 1] - s.synapse_begin[k]);
      EXPECT_GT(fan_in, 0.25 * kGranules);
      EXPECT_LT(fan_in, 0.55 * kGranules);
    }
    for (float w : s.weight) {
      EXPECT_GE(w, config.weight_spread_lo * w0 * 0.999f);
      EXPECT_LE(w, config.weight_spread_hi * w0 * 1.001f);
    }
    // Each PkC has its own draw of parallel fibres.
    const auto first = std::vector<std::uint32_t>(s.synapse_granule.begin() + s.synapse_begin[0],
                                                  s.synapse_granule.begin() + s.synapse_begin[1]);
    const auto second = std::vector<std::uint32_t>(s.synapse_granule.begin() + s.synapse_begin[1],
                                                   s.synapse_granule.begin() + s.synapse_begin[2]);
    EXPECT_NE(first, second);
    EXPECT_TRUE(cb.state_fits(s));
  }
}

TEST(Cerebellum, SameSeedSameWiringOtherSeedOther) {
  Random a(5), b(5), c(6);
  const Cerebellum x(config_269(), kGranules, a), y(config_269(), kGranules, b),
      z(config_269(), kGranules, c);
  EXPECT_EQ(x.state().synapse_granule, y.state().synapse_granule);
  EXPECT_EQ(x.state().weight, y.state().weight);
  EXPECT_NE(x.state().synapse_granule, z.state().synapse_granule);
}

TEST(Cerebellum, GolgiBiasRisesWhenTooManyGranuleCellsAreActive) {
  Random random(1);
  Cerebellum cb(config_269(), kGranules, random);
  const std::vector<float> all_firing(kGranules, static_cast<float>(kSubsteps));
  float previous_bias = cb.state().golgi_bias;
  for (int t = 0; t < 50; ++t) {
    cb.update(all_firing, kSubsteps, uniform_cf(0.0f), 0.0f, 1.0f);
    EXPECT_GT(cb.state().golgi_bias, previous_bias) << "step " << t;
    previous_bias = cb.state().golgi_bias;
  }
  EXPECT_GT(cb.state().active_fraction, cb.config().target_sparseness);
  EXPECT_GT(cb.granule_threshold(), cb.config().granule_threshold_base);
  for (int t = 0; t < 1000; ++t) cb.update(all_firing, kSubsteps, uniform_cf(0.0f), 0.0f, 1.0f);
  EXPECT_FLOAT_EQ(cb.state().golgi_bias, cb.config().golgi_bias_max);
}

TEST(Cerebellum, GolgiBiasFallsWhenGranuleCellsAreSilent) {
  Random random(1);
  Cerebellum cb(config_269(), kGranules, random);
  const std::vector<float> silent(kGranules, 0.0f);
  float previous_bias = cb.state().golgi_bias;
  for (int t = 0; t < 50; ++t) {
    cb.update(silent, kSubsteps, uniform_cf(0.0f), 0.0f, 1.0f);
    EXPECT_LT(cb.state().golgi_bias, previous_bias) << "step " << t;
    previous_bias = cb.state().golgi_bias;
  }
  EXPECT_LT(cb.granule_threshold(), cb.config().granule_threshold_base);
  for (int t = 0; t < 2000; ++t) cb.update(silent, kSubsteps, uniform_cf(0.0f), 0.0f, 1.0f);
  EXPECT_FLOAT_EQ(cb.state().golgi_bias, cb.config().golgi_bias_min);
  EXPECT_GE(cb.granule_threshold(), cb.config().granule_threshold_min);
}

TEST(Cerebellum, CalciumRisesInProportionToClimbingFibreStrength) {
  Random random(1);
  Cerebellum cb(config_269(), kGranules, random);
  ClimbingFibres cf;
  for (int k = 0; k < kPurkinjeCount; ++k) cf[k] = 0.04f * static_cast<float>(k + 1);
  cb.update(std::vector<float>(kGranules, 0.0f), kSubsteps, cf, 0.0f, 1.0f);
  const float per_cf = cb.state().calcium[0] / cf[0];
  EXPECT_GT(per_cf, 0.0f);
  for (int k = 0; k < kPurkinjeCount; ++k) {
    EXPECT_NEAR(cb.state().calcium[k], per_cf * cf[k], 1e-5f) << "PkC " << k;
  }
}

TEST(Cerebellum, SilentClimbingFibrePotentiatesOnlyActiveParallelFibres) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Random random(seed);
    Cerebellum cb(config_269(), kGranules, random);
    const std::vector<float> initial = cb.state().weight;
    constexpr int kActive = 30;
    for (int t = 0; t < 100; ++t) {
      cb.update(granule_counts(random, kActive, 0.3f), kSubsteps, uniform_cf(0.0f), 0.3f, 1.0f);
      for (int k = 0; k < kPurkinjeCount; ++k) {
        ASSERT_GT(cb.ltp()[k], 0.0f);
        ASSERT_EQ(cb.ltd()[k], 0.0f);
      }
    }
    const auto& s = cb.state();
    for (std::size_t j = 0; j < s.weight.size(); ++j) {
      if (s.synapse_granule[j] < kActive) {
        EXPECT_GT(s.weight[j], initial[j]);
      } else {
        EXPECT_EQ(s.weight[j], initial[j]);
      }
    }
  }
}

TEST(Cerebellum, DopamineBoostsLtpAndSuppressesLtd) {
  Random random(1);
  const Cerebellum start(config_269(), kGranules, random);
  const std::vector<float> counts = granule_counts(random, 40, 0.3f);
  auto run = [&](float cf, float dopamine) {
    Cerebellum cb = start;
    for (int t = 0; t < 5; ++t) cb.update(counts, kSubsteps, uniform_cf(cf), dopamine, 1.0f);
    return cb;
  };
  const CerebellumConfig& c = start.config();
  const Cerebellum ltp_low = run(0.0f, 0.0f), ltp_high = run(0.0f, 1.0f);
  EXPECT_NEAR(ltp_high.ltp()[0] / ltp_low.ltp()[0], 1.0f + c.da_ltp_gain, 1e-3f);
  const Cerebellum ltd_low = run(0.5f, 0.0f), ltd_high = run(0.5f, 1.0f);
  EXPECT_GT(ltd_low.ltd()[0], 0.0f);
  EXPECT_NEAR(ltd_high.ltd()[0] / ltd_low.ltd()[0], 1.0f - c.da_ltd_suppression, 1e-3f);
}

TEST(Cerebellum, WeightsStayBetweenZeroAndTwo) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Random random(seed);
    Cerebellum cb(config_269(), kGranules, random);
    const std::vector<float> all_firing(kGranules, static_cast<float>(kSubsteps));
    for (int t = 0; t < 1500; ++t) cb.update(all_firing, kSubsteps, uniform_cf(0.0f), 1.0f, 1.0f);
    const auto& w = cb.state().weight;
    EXPECT_EQ(*std::max_element(w.begin(), w.end()), cb.config().weight_max);
    for (int t = 0; t < 1500; ++t) cb.update(all_firing, kSubsteps, uniform_cf(1.0f), 0.0f, 1.0f);
    EXPECT_EQ(*std::min_element(w.begin(), w.end()), 0.0f);
    EXPECT_GE(*std::min_element(w.begin(), w.end()), 0.0f);
    EXPECT_TRUE(cb.state_fits(cb.state()));
  }
}

// The wall blog's asymmetric CF (collision: 0.9 push, 0.1 pull), fed from a sustained
// 5 cm ultrasonic range through the olive: the push cells get more LTD, and once the
// obstacle is gone the correction is push-minus-pull > 0 on every actuator, first
// through the DCN rebound and then, after the rebound has died away, through the learnt
// weight difference (measured against a twin that never saw the obstacle). While the CF
// lasts, the push calcium inhibits the push DCN more, so the correction is negative then.
TEST(Cerebellum, AsymmetricObstacleCfTeachesPositiveCorrection) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    struct Run {
      Random random;
      Cerebellum cb;
      InferiorOlive olive;
      Sensors sensors;
      std::uint64_t step = 1;
      void operator()(float range_m, bool granules_active) {
        sensors.range_m = range_m;
        const ClimbingFibres& cf = olive.update(sensors, MotorCommand{}, 0.0f, step++, 0.2f);
        const std::vector<float> counts = granules_active ? granule_counts(random, 100, 0.1f)
                                                          : std::vector<float>(kGranules, 0.0f);
        cb.update(counts, kSubsteps, cf, 0.5f, 1.0f);
      }
    };
    Random random(seed);
    const Cerebellum fresh(config_269(), kGranules, random);
    Run run{random, fresh, InferiorOlive{}, Sensors{}};
    run.sensors.height_m = run.olive.standing_height_m();
    run.sensors.forward_velocity_m_s = 0.5f;  // moving as desired: no velocity CF

    // Past the ramp without learning (no granule activity), then context without error.
    for (int t = 0; t < fresh.config().ramp_steps; ++t) run(kRangeMaxM, false);
    for (int t = 0; t < 60; ++t) run(kRangeMaxM, true);
    ASSERT_FLOAT_EQ(run.cb.ramp(), 1.0f);
    Run twin = run;  // the same robot, but the obstacle never appears

    PurkinjeArray weight_before{};
    for (int k = 0; k < kPurkinjeCount; ++k) weight_before[k] = weight_sum(run.cb, k);
    PurkinjeArray ltd_total{};
    for (int t = 0; t < 10; ++t) {
      run(0.05f, true);
      twin(kRangeMaxM, true);
      for (int a = 0; a < kMotorCount; ++a) {
        EXPECT_GT(run.cb.ltd()[push_index(a)], run.cb.ltd()[pull_index(a)]) << "actuator " << a;
        // The push CF's calcium does not turn at once into a pull: the pair's nuclei read
        // their common calcium.
        EXPECT_GT(run.cb.correction()[a], -0.02f) << "actuator " << a << " step " << t;
      }
      for (int k = 0; k < kPurkinjeCount; ++k) ltd_total[k] += run.cb.ltd()[k];
    }
    for (int a = 0; a < kMotorCount; ++a) {
      const int push = push_index(a), pull = pull_index(a);
      EXPECT_GT(weight_before[push] - weight_sum(run.cb, push),
                weight_before[pull] - weight_sum(run.cb, pull));
    }

    // Obstacle gone: the push calcium decays with the pull calcium, so the rebound that
    // follows inhibits and releases both nuclei of a pair alike.
    for (int t = 0; t < 10; ++t) {
      run(kRangeMaxM, true);
      twin(kRangeMaxM, true);
    }

    // After the rebound has died away, the depressed push weights leave a lasting
    // push-minus-pull correction over the twin's.
    for (int t = 0; t < 80; ++t) {
      run(kRangeMaxM, true);
      twin(kRangeMaxM, true);
    }
    float learnt = 0.0f, mean_correction = 0.0f;
    for (int a = 0; a < kMotorCount; ++a) {
      EXPECT_LT(run.cb.rebound()[push_index(a)], 1e-3f);
      const float gained = run.cb.correction()[a] - twin.cb.correction()[a];
      EXPECT_GT(gained, 1e-3f) << "actuator " << a;
      learnt += gained / kMotorCount;
      mean_correction += run.cb.correction()[a] / kMotorCount;
    }
    EXPECT_GT(mean_correction, 1e-3f);
    const std::string tag = "seed" + std::to_string(seed);
    RecordProperty(tag + "_ltd_push_over_pull", std::to_string(ltd_total[0] / ltd_total[1]));
    RecordProperty(tag + "_mean_correction", std::to_string(mean_correction));
    RecordProperty(tag + "_learnt_correction", std::to_string(learnt));
    RecordProperty(tag + "_twin_correction", std::to_string(twin.cb.mean_abs_correction()));
  }
}

TEST(Cerebellum, DcnReboundsAboveBaselineAfterInhibitionAndDecaysBack) {
  Random random(1);
  Cerebellum cb(config_269(), kGranules, random);
  const std::vector<float> silent(kGranules, 0.0f);
  for (int t = 0; t < 50; ++t) cb.update(silent, kSubsteps, uniform_cf(0.0f), 0.0f, 1.0f);
  const float baseline = cb.dcn()[0];

  // Strong climbing-fibre drive fills the Purkinje calcium and inhibits the DCN.
  for (int t = 0; t < 30; ++t) cb.update(silent, kSubsteps, uniform_cf(1.0f), 0.0f, 1.0f);
  const float inhibited = cb.dcn()[0];
  EXPECT_LT(inhibited, baseline - 0.3f);

  std::vector<float> after;
  for (int t = 0; t < 200; ++t) {
    cb.update(silent, kSubsteps, uniform_cf(0.0f), 0.0f, 1.0f);
    after.push_back(cb.dcn()[0]);
  }
  const auto peak = std::max_element(after.begin(), after.end());
  EXPECT_GT(*peak, baseline + 0.1f);
  EXPECT_LT(peak - after.begin(), 20);
  for (auto it = peak + 1; it != after.end(); ++it) EXPECT_LE(*it, *(it - 1) + 1e-6f);
  EXPECT_NEAR(after.back(), baseline, 0.01f);
  RecordProperty("baseline", std::to_string(baseline));
  RecordProperty("inhibited", std::to_string(inhibited));
  RecordProperty("peak", std::to_string(*peak));
}

// Correction of a steady push/pull asymmetry at a given step and upright: the push cells'
// parallel fibres fully depressed (as by LTD), learning frozen, every granule cell firing.
float steady_correction(int steps, float upright) {
  Random random(1);
  CerebellumConfig config = config_269();
  config.ltd_rate = config.ltp_rate = 0.0f;
  Cerebellum cb(config, kGranules, random);
  auto& s = cb.mutable_state();
  for (int a = 0; a < kMotorCount; ++a) {
    const int k = push_index(a);
    for (auto i = s.synapse_begin[k]; i < s.synapse_begin[k + 1]; ++i) s.weight[i] = 0.0f;
  }
  const std::vector<float> firing(kGranules, 1.0f);
  for (int t = 0; t < steps; ++t) cb.update(firing, kSubsteps, ClimbingFibres{}, 0.0f, upright);
  return cb.correction()[0];
}

TEST(Cerebellum, CorrectionFadesInOverTheRamp) {
  const float full = steady_correction(3000, 1.0f);
  ASSERT_LT(std::fabs(full), 1.0f);  // not clipped, so the ratios below are the ramp's
  ASSERT_GT(std::fabs(full), 0.1f);
  // 1 %: the apical voltage (tau 80 steps) is still within 0.3 % of its end value at 500.
  EXPECT_NEAR(steady_correction(500, 1.0f), 0.25f * full, 0.01f * std::fabs(full));
  EXPECT_NEAR(steady_correction(1000, 1.0f), 0.5f * full, 0.01f * std::fabs(full));
  EXPECT_NEAR(steady_correction(2000, 1.0f), full, 0.01f * std::fabs(full));
}

TEST(Cerebellum, CorrectionIsGatedByUpright) {
  const float full = steady_correction(2500, 1.0f);
  EXPECT_NEAR(steady_correction(2500, 0.5f), 0.5f * full, 1e-5f);
  EXPECT_EQ(steady_correction(2500, 0.0f), 0.0f);
  EXPECT_EQ(steady_correction(2500, -0.3f), 0.0f);
  EXPECT_EQ(steady_correction(2500, 1.7f), full);
}

TEST(Cerebellum, CorrectionIsClippedToPlusMinusOne) {
  Random random(1);
  Cerebellum cb(config_269(), kGranules, random);
  cb.mutable_state().step = cb.config().ramp_steps;
  auto& s = cb.mutable_state();
  for (int a = 0; a < kMotorCount; ++a) s.rebound[push_index(a)] = 1.0f;  // DCN push at max
  ClimbingFibres cf{};
  for (int a = 0; a < kMotorCount; ++a) cf[pull_index(a)] = 1.0f;
  cb.update(std::vector<float>(kGranules, 0.0f), kSubsteps, cf, 0.0f, 1.0f);
  ASSERT_GT(cb.dcn()[0] - cb.dcn()[1], 1.0f);
  for (int a = 0; a < kMotorCount; ++a) EXPECT_EQ(cb.correction()[a], 1.0f);
  EXPECT_EQ(cb.mean_abs_correction(), 1.0f);
}

TEST(Cerebellum, EpisodeResetClearsEpisodeStateAndKeepsLearning) {
  Random random(2);
  Cerebellum cb(config_269(), kGranules, random);
  for (int t = 0; t < 300; ++t) {
    cb.update(granule_counts(random, 50, 0.2f), kSubsteps, uniform_cf(t % 50 < 5 ? 0.8f : 0.0f),
              0.4f, 1.0f);
  }
  const Cerebellum::State before = cb.state();
  cb.reset_episode();
  const auto& s = cb.state();
  for (float e : s.eligibility) EXPECT_EQ(e, 0.0f);
  for (int i = 0; i < kGranules; ++i) {
    EXPECT_FLOAT_EQ(s.granule_rate[i], 0.5f * before.granule_rate[i] + 0.0075f);
  }
  for (int k = 0; k < kPurkinjeCount; ++k) {
    EXPECT_EQ(s.v_apical[k], 0.0f);
    EXPECT_EQ(s.v_basal[k], 0.0f);
    EXPECT_EQ(s.calcium[k], 0.0f);
    EXPECT_EQ(s.v_soma[k], 0.0f);
    EXPECT_EQ(s.refractory[k], 0);
    EXPECT_EQ(s.activity[k], 0.0f);
    EXPECT_EQ(s.inhibition[k], 0.0f);
    EXPECT_EQ(s.rebound[k], 0.0f);
  }
  for (float c : s.correction) EXPECT_EQ(c, 0.0f);
  EXPECT_EQ(s.weight, before.weight);
  EXPECT_EQ(s.golgi_bias, before.golgi_bias);
  EXPECT_EQ(s.step, before.step);
  // Purkinje state was not all zero before, so the reset did something.
  EXPECT_GT(*std::max_element(before.v_apical.begin(), before.v_apical.end()), 0.0f);
  EXPECT_GT(*std::max_element(before.rebound.begin(), before.rebound.end()), 0.0f);
}

void expect_same_state(const Cerebellum::State& a, const Cerebellum::State& b) {
  EXPECT_EQ(a.granule_rate, b.granule_rate);
  EXPECT_EQ(a.golgi_bias, b.golgi_bias);
  EXPECT_EQ(a.granule_threshold, b.granule_threshold);
  EXPECT_EQ(a.synapse_begin, b.synapse_begin);
  EXPECT_EQ(a.synapse_granule, b.synapse_granule);
  EXPECT_EQ(a.weight, b.weight);
  EXPECT_EQ(a.eligibility, b.eligibility);
  EXPECT_EQ(a.v_apical, b.v_apical);
  EXPECT_EQ(a.v_basal, b.v_basal);
  EXPECT_EQ(a.calcium, b.calcium);
  EXPECT_EQ(a.v_soma, b.v_soma);
  EXPECT_EQ(a.refractory, b.refractory);
  EXPECT_EQ(a.activity, b.activity);
  EXPECT_EQ(a.inhibition, b.inhibition);
  EXPECT_EQ(a.rebound, b.rebound);
  EXPECT_EQ(a.dcn, b.dcn);
  EXPECT_EQ(a.correction, b.correction);
  EXPECT_EQ(a.step, b.step);
}

TEST(Cerebellum, RestoredStateContinuesBitIdentically) {
  Random random(3), inputs(11);
  Cerebellum original(config_269(), kGranules, random);
  auto drive = [&](Cerebellum& cb, Random& r, int steps) {
    for (int t = 0; t < steps; ++t) {
      ClimbingFibres cf;
      for (float& x : cf) x = r.bernoulli(0.1f) ? r.uniform() : 0.0f;
      const std::vector<float> counts = granule_counts(r, 60, 0.2f);
      cb.update(counts, kSubsteps, cf, r.uniform(), r.uniform(0.5f, 1.0f));
    }
  };
  drive(original, inputs, 400);

  Random other(99);
  Cerebellum restored(config_269(), kGranules, other);
  ASSERT_NE(restored.state().synapse_granule, original.state().synapse_granule);
  restored.mutable_state() = original.state();
  ASSERT_TRUE(restored.state_fits(restored.state()));

  Random inputs_copy = inputs;
  drive(original, inputs, 400);
  drive(restored, inputs_copy, 400);
  expect_same_state(original.state(), restored.state());
}

TEST(Cerebellum, StateFitsRejectsMismatchedOrCorruptState) {
  Random random(4);
  const Cerebellum cb(config_269(), kGranules, random);
  Cerebellum::State bad = cb.state();
  bad.granule_rate.pop_back();
  EXPECT_FALSE(cb.state_fits(bad));
  bad = cb.state();
  bad.synapse_granule[3] = kGranules;
  EXPECT_FALSE(cb.state_fits(bad));
  bad = cb.state();
  bad.weight.push_back(0.1f);
  EXPECT_FALSE(cb.state_fits(bad));
  bad = cb.state();
  bad.weight[0] = -0.1f;
  EXPECT_FALSE(cb.state_fits(bad));
  EXPECT_TRUE(cb.state_fits(cb.state()));
}

}  // namespace
}  // namespace flocke
