// Topology presets, fingerprints and wiring (reference §1, decision 4).
#include "core/topology.h"

#include <algorithm>
#include <cstring>
#include <tuple>

#include "proto/error.h"

namespace flocke {
namespace {

// Cell sizes of one preset, in layout order MF, OUT, GrC, GoC, PkC, DCN, MH.
struct PopulationSizes {
  int mossy, output, granule, golgi, purkinje, nuclear, motor_hidden;
};

TopologyPreset make_preset(std::string name, const PopulationSizes& n, int mossy_fan_in) {
  using P = Population;
  TopologyPreset preset;
  preset.name = std::move(name);
  // Dale's law by cell type: sensory, granule and nuclear cells excite, Golgi and
  // Purkinje cells inhibit; the motor pools are 80 % excitatory as in the reference.
  preset.populations = {
      {P::kMossyFibre, n.mossy, kRegularSpiking, true, 1.0f},
      {P::kOutput, n.output, kRegularSpiking, false, 0.8f},
      {P::kGranule, n.granule, kRegularSpiking, true, 1.0f},
      {P::kGolgi, n.golgi, kIntrinsicallyBursting, true, 0.0f},
      {P::kPurkinje, n.purkinje, kChattering, true, 0.0f},
      {P::kNuclear, n.nuclear, kReboundBursting, true, 1.0f},
      {P::kMotorHidden, n.motor_hidden, kRegularSpiking, false, 0.8f},
  };
  // GrC -> GoC uses min(0.3, 200 / n_GrC), written out per preset.
  const float granule_to_golgi = std::min(0.3f, 200.0f / static_cast<float>(n.granule));
  const auto fan_in = static_cast<float>(mossy_fan_in);
  preset.projections = {
      {P::kMossyFibre, P::kGranule, WiringRule::kFixedFanIn, fan_in, 1.0f, 2.0f},
      {P::kGranule, P::kGolgi, WiringRule::kPairProbability, granule_to_golgi, 0.3f, 0.8f},
      {P::kGolgi, P::kGranule, WiringRule::kPairProbability, 0.02f, 0.2f, 0.4f},
      {P::kMossyFibre, P::kGolgi, WiringRule::kPairProbability, 0.1f, 0.5f, 1.0f},
      {P::kGranule, P::kOutput, WiringRule::kPairProbability, 0.02f, 0.3f, 0.8f},
  };
  if (n.motor_hidden > 0) {
    preset.projections.push_back(
        {P::kMossyFibre, P::kMotorHidden, WiringRule::kPairProbability, 0.1f, 0.5f, 1.5f});
    preset.projections.push_back(
        {P::kMotorHidden, P::kOutput, WiringRule::kPairProbability, 0.15f, 0.3f, 1.0f});
    preset.projections.push_back(
        {P::kMotorHidden, P::kMotorHidden, WiringRule::kPairProbability, 0.1f, 0.2f, 0.6f});
  }
  return preset;
}

// FNV-1a over the preset's bytes in a fixed order.
class Fnv1a {
 public:
  void add_bytes(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001B3ull;
    }
  }
  template <typename T>
  void add(const T& value) {
    add_bytes(&value, sizeof(value));
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xCBF29CE484222325ull;
};

void sort_rows_and_index(std::vector<std::tuple<std::uint32_t, std::uint32_t, float>>& coo,
                         int neuron_count, SynapseRows& rows) {
  std::sort(coo.begin(), coo.end(), [](const auto& x, const auto& y) {
    return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
  });
  rows.row_begin.assign(static_cast<std::size_t>(neuron_count) + 1, 0);
  rows.post.resize(coo.size());
  rows.weight.resize(coo.size());
  for (std::size_t s = 0; s < coo.size(); ++s) {
    const auto& [pre, post, weight] = coo[s];
    ++rows.row_begin[pre + 1];
    rows.post[s] = post;
    rows.weight[s] = weight;
  }
  for (int i = 0; i < neuron_count; ++i) rows.row_begin[i + 1] += rows.row_begin[i];
}

// Actuator pairs that mirror each other left/right in leg-major order (FL, FR, RL, RR).
constexpr std::array<std::pair<int, int>, 6> kMirrorActuators{
    {{0, 3}, {1, 4}, {2, 5}, {6, 9}, {7, 10}, {8, 11}}};

// Gives both output neurons of a mirror pair the same incoming weight magnitude: the
// mean of their two mean magnitudes, so neither side starts stronger.
void equalise_mirror_outputs(Topology& topology) {
  const PopulationRange out = topology.range(Population::kOutput);
  auto& rows = topology.synapses;
  std::vector<double> magnitude_sum(static_cast<std::size_t>(out.size), 0.0);
  std::vector<int> count(static_cast<std::size_t>(out.size), 0);
  for (int pre = 0; pre < topology.neuron_count; ++pre) {
    for (std::uint32_t s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      const int post = static_cast<int>(rows.post[s]);
      if (!out.contains(post)) continue;
      magnitude_sum[post - out.begin] += std::abs(rows.weight[s]);
      ++count[post - out.begin];
    }
  }
  std::vector<float> target(static_cast<std::size_t>(out.size), -1.0f);
  for (const auto& [left, right] : kMirrorActuators) {
    if (right >= out.size || count[left] == 0 || count[right] == 0) continue;
    const double mean =
        0.5 * (magnitude_sum[left] / count[left] + magnitude_sum[right] / count[right]);
    target[left] = target[right] = static_cast<float>(mean);
  }
  for (int pre = 0; pre < topology.neuron_count; ++pre) {
    for (std::uint32_t s = rows.row_begin[pre]; s < rows.row_begin[pre + 1]; ++s) {
      const int post = static_cast<int>(rows.post[s]);
      if (out.contains(post) && target[post - out.begin] >= 0.0f) {
        rows.weight[s] = topology.sign[pre] * target[post - out.begin];
      }
    }
  }
}

}  // namespace

std::string_view population_name(Population population) {
  switch (population) {
    case Population::kMossyFibre: return "MF";
    case Population::kOutput: return "OUT";
    case Population::kGranule: return "GrC";
    case Population::kGolgi: return "GoC";
    case Population::kPurkinje: return "PkC";
    case Population::kNuclear: return "DCN";
    case Population::kMotorHidden: return "MH";
  }
  return "?";
}

// Paper-2 Freenove brain: 232 neurons, no motor-hidden pool.
TopologyPreset freenove_232_preset() {
  return make_preset("freenove-232", {48, 12, 106, 18, 24, 24, 0}, 2);
}

// The HEAD Freenove brain: 560 neurons, ids 0/48/60/329/376/400/424.
TopologyPreset freenove_560_preset() {
  return make_preset("freenove-560", {48, 12, 269, 47, 24, 24, 136}, 2);
}

// Go2: the HEAD Go2 cell counts (567 GrC, 99 GoC, 286 MH) on our single 48-channel
// encoder (so 48 MF, not the reference's 304) and 12 actuators; 4 mossy fibres per GrC.
TopologyPreset go2_preset() { return make_preset("go2", {48, 12, 567, 99, 24, 24, 286}, 4); }

std::vector<std::string> preset_names() { return {"freenove-232", "freenove-560", "go2"}; }

TopologyPreset preset_by_name(std::string_view name) {
  if (name == "freenove-232") return freenove_232_preset();
  if (name == "freenove-560") return freenove_560_preset();
  if (name == "go2") return go2_preset();
  throw Error(ErrorKind::kInvalidArgument, "unknown topology preset '" + std::string(name) +
                                               "' (known: freenove-232, freenove-560, go2)");
}

std::uint64_t topology_fingerprint(const TopologyPreset& preset) {
  Fnv1a hash;
  hash.add_bytes(preset.name.data(), preset.name.size());
  for (const auto& p : preset.populations) {
    hash.add(static_cast<std::uint8_t>(p.population));
    hash.add(p.size);
    hash.add(p.params.a);
    hash.add(p.params.b);
    hash.add(p.params.c);
    hash.add(p.params.d);
    hash.add(static_cast<std::uint8_t>(p.is_protected));
    hash.add(p.excitatory_fraction);
  }
  for (const auto& j : preset.projections) {
    hash.add(static_cast<std::uint8_t>(j.from));
    hash.add(static_cast<std::uint8_t>(j.to));
    hash.add(static_cast<std::uint8_t>(j.rule));
    hash.add(j.amount);
    hash.add(j.weight_lo);
    hash.add(j.weight_hi);
  }
  hash.add(static_cast<std::uint8_t>(preset.bilateral_output_init));
  return hash.value();
}

std::string fingerprint_hex(std::uint64_t fingerprint) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string text(16, '0');
  for (int i = 15; i >= 0; --i, fingerprint >>= 4) text[i] = kDigits[fingerprint & 0xF];
  return text;
}

bool Topology::is_protected(int neuron) const {
  return preset.populations[static_cast<int>(population_of(neuron))].is_protected;
}

Population Topology::population_of(int neuron) const {
  for (int p = 0; p < kPopulationCount; ++p) {
    if (ranges[p].contains(neuron)) return static_cast<Population>(p);
  }
  throw Error(ErrorKind::kInvalidArgument,
              "neuron " + std::to_string(neuron) + " is outside the topology");
}

Topology layout_topology(const TopologyPreset& preset) {
  if (preset.populations.size() != kPopulationCount) {
    throw Error(ErrorKind::kInvalidArgument,
                "preset '" + preset.name + "' must list all 7 populations");
  }
  Topology topology;
  topology.preset = preset;
  topology.fingerprint = topology_fingerprint(preset);
  int begin = 0;
  for (int p = 0; p < kPopulationCount; ++p) {
    const auto& spec = preset.populations[p];
    if (static_cast<int>(spec.population) != p || spec.size < 0) {
      throw Error(ErrorKind::kInvalidArgument,
                  "preset '" + preset.name + "' has its populations out of order");
    }
    topology.ranges[p] = {begin, spec.size};
    begin += spec.size;
  }
  topology.neuron_count = begin;
  return topology;
}

Topology build_topology(const TopologyPreset& preset, Random& random) {
  Topology topology = layout_topology(preset);
  topology.sign.resize(topology.neuron_count);
  for (int p = 0; p < kPopulationCount; ++p) {
    const auto& spec = preset.populations[p];
    for (int i = topology.ranges[p].begin; i < topology.ranges[p].end(); ++i) {
      topology.sign[i] = random.uniform() < spec.excitatory_fraction ? 1.0f : -1.0f;
    }
  }

  std::vector<std::tuple<std::uint32_t, std::uint32_t, float>> coo;
  for (const auto& projection : preset.projections) {
    const PopulationRange from = topology.range(projection.from);
    const PopulationRange to = topology.range(projection.to);
    if (from.size == 0 || to.size == 0) continue;
    auto connect = [&](int pre, int post) {
      const float magnitude = random.uniform(projection.weight_lo, projection.weight_hi);
      coo.emplace_back(pre, post, topology.sign[pre] * magnitude);
    };
    if (projection.rule == WiringRule::kFixedFanIn) {
      const int fan_in = std::min(from.size, static_cast<int>(projection.amount));
      std::vector<int> sources(static_cast<std::size_t>(from.size));
      for (int post = to.begin; post < to.end(); ++post) {
        for (int i = 0; i < from.size; ++i) sources[i] = from.begin + i;
        // Partial Fisher-Yates: the first fan_in entries are distinct random sources.
        for (int i = 0; i < fan_in; ++i) {
          const int j =
              i + static_cast<int>(random.below(static_cast<std::uint32_t>(from.size - i)));
          std::swap(sources[i], sources[j]);
          connect(sources[i], post);
        }
      }
    } else {
      for (int pre = from.begin; pre < from.end(); ++pre) {
        for (int post = to.begin; post < to.end(); ++post) {
          if (pre != post && random.bernoulli(projection.amount)) connect(pre, post);
        }
      }
    }
  }
  sort_rows_and_index(coo, topology.neuron_count, topology.synapses);
  if (preset.bilateral_output_init) equalise_mirror_outputs(topology);
  return topology;
}

}  // namespace flocke
