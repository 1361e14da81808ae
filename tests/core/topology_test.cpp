// Topology presets: sizes, connectivity rules, protection, signs, bilateral init and the
// fingerprint.
#include "core/topology.h"
#include "proto/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace flocke {
namespace {

using P = Population;

int synapses_between(const Topology& t, P from, P to) {
  int count = 0;
  const auto& rows = t.synapses;
  for (int pre = t.range(from).begin; pre < t.range(from).end(); ++pre) {
    for (auto s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      count += t.range(to).contains(static_cast<int>(rows.post[s]));
    }
  }
  return count;
}

TEST(Topology, Freenove560HasTheReferenceLayout) {
  Random random(1);
  const Topology t = build_topology(freenove_560_preset(), random);
  EXPECT_EQ(t.neuron_count, 560);
  const int begins[] = {0, 48, 60, 329, 376, 400, 424};
  for (int p = 0; p < kPopulationCount; ++p) EXPECT_EQ(t.ranges[p].begin, begins[p]);
  // About 7,600 synapses as in the reference.
  EXPECT_NEAR(static_cast<double>(t.synapses.size()), 7600.0, 500.0);
}

TEST(Topology, PresetSizesMatchDecisionFour) {
  Random random(1);
  EXPECT_EQ(build_topology(freenove_232_preset(), random).neuron_count, 232);
  const Topology go2 = build_topology(go2_preset(), random);
  EXPECT_EQ(go2.neuron_count, 48 + 12 + 567 + 99 + 24 + 24 + 286);
}

TEST(Topology, EveryGranuleCellHasAFixedMossyFanIn) {
  for (const auto& [preset, fan_in] :
       {std::pair{freenove_560_preset(), 2}, std::pair{go2_preset(), 4}}) {
    Random random(9);
    const Topology t = build_topology(preset, random);
    std::vector<std::set<int>> sources(t.neuron_count);
    const auto& rows = t.synapses;
    for (int pre = t.range(P::kMossyFibre).begin; pre < t.range(P::kMossyFibre).end(); ++pre) {
      for (auto s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
        sources[rows.post[s]].insert(pre);
      }
    }
    for (int g = t.range(P::kGranule).begin; g < t.range(P::kGranule).end(); ++g) {
      ASSERT_EQ(static_cast<int>(sources[g].size()), fan_in) << preset.name << " GrC " << g;
    }
  }
}

TEST(Topology, NothingProjectsIntoPurkinjeOrNuclearCells) {
  Random random(2);
  const Topology t = build_topology(freenove_560_preset(), random);
  for (int from = 0; from < kPopulationCount; ++from) {
    EXPECT_EQ(synapses_between(t, static_cast<P>(from), P::kPurkinje), 0);
    EXPECT_EQ(synapses_between(t, static_cast<P>(from), P::kNuclear), 0);
  }
  EXPECT_GT(synapses_between(t, P::kGranule, P::kGolgi), 0);
  EXPECT_GT(synapses_between(t, P::kGolgi, P::kGranule), 0);
  EXPECT_GT(synapses_between(t, P::kMotorHidden, P::kOutput), 0);
}

TEST(Topology, OnlyMotorHiddenSynapsesOntoUnprotectedCellsArePlastic) {
  Random random(4);
  const Topology t = build_topology(freenove_560_preset(), random);
  for (int neuron = 0; neuron < t.neuron_count; ++neuron) {
    const P p = t.population_of(neuron);
    EXPECT_EQ(t.is_protected(neuron), p != P::kMotorHidden && p != P::kOutput) << neuron;
  }
}

TEST(Topology, WeightsCarryTheirSourceSign) {
  Random random(5);
  const Topology t = build_topology(freenove_560_preset(), random);
  const auto& rows = t.synapses;
  for (int pre = 0; pre < t.neuron_count; ++pre) {
    for (auto s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      ASSERT_EQ(std::signbit(rows.weight[s]), t.sign[pre] < 0.0f);
    }
  }
  for (int g = t.range(P::kGolgi).begin; g < t.range(P::kGolgi).end(); ++g)
    EXPECT_LT(t.sign[g], 0.0f);
  for (int m = t.range(P::kMossyFibre).begin; m < t.range(P::kMossyFibre).end(); ++m)
    EXPECT_GT(t.sign[m], 0.0f);
}

TEST(Topology, MirrorOutputNeuronsStartWithEqualInputStrength) {
  Random random(6);
  const Topology t = build_topology(freenove_560_preset(), random);
  const int out = t.range(P::kOutput).begin;
  std::vector<double> sum(12, 0.0);
  std::vector<int> count(12, 0);
  const auto& rows = t.synapses;
  for (int pre = 0; pre < t.neuron_count; ++pre) {
    for (auto s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      const int post = static_cast<int>(rows.post[s]) - out;
      if (post < 0 || post >= 12) continue;
      sum[post] += std::abs(rows.weight[s]);
      ++count[post];
    }
  }
  for (auto [l, r] : {std::pair{0, 3}, {1, 4}, {2, 5}, {6, 9}, {7, 10}, {8, 11}}) {
    ASSERT_GT(count[l], 0);
    ASSERT_GT(count[r], 0);
    EXPECT_NEAR(sum[l] / count[l], sum[r] / count[r], 1e-5) << l << "/" << r;
  }
}

TEST(Topology, SameSeedSameWiringOtherSeedOther) {
  Random a(10), b(10), c(11);
  const Topology ta = build_topology(freenove_560_preset(), a);
  const Topology tb = build_topology(freenove_560_preset(), b);
  const Topology tc = build_topology(freenove_560_preset(), c);
  EXPECT_EQ(ta.synapses.post, tb.synapses.post);
  EXPECT_EQ(ta.synapses.weight, tb.synapses.weight);
  EXPECT_NE(ta.synapses.post, tc.synapses.post);
}

TEST(Topology, FingerprintIdentifiesThePresetAndItsParameters) {
  EXPECT_EQ(topology_fingerprint(freenove_560_preset()),
            topology_fingerprint(freenove_560_preset()));
  EXPECT_NE(topology_fingerprint(freenove_560_preset()),
            topology_fingerprint(freenove_232_preset()));
  EXPECT_NE(topology_fingerprint(freenove_560_preset()), topology_fingerprint(go2_preset()));
  TopologyPreset changed = freenove_560_preset();
  changed.projections[2].amount = 0.03f;
  EXPECT_NE(topology_fingerprint(changed), topology_fingerprint(freenove_560_preset()));
  EXPECT_EQ(fingerprint_hex(0x1234abcdull), "000000001234abcd");
}

TEST(Topology, UnknownPresetNameIsAClearError) {
  EXPECT_EQ(preset_by_name("go2").name, "go2");
  try {
    preset_by_name("freenove-999");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("freenove-999"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("freenove-560"), std::string::npos);
  }
}

}  // namespace
}  // namespace flocke
