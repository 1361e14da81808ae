// Network topologies: the explicit presets (freenove-232, freenove-560, go2), their
// fingerprint, and the wiring built from a preset and a seed.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/izhikevich.h"
#include "core/random.h"

namespace flocke {

// Cell populations, in the order they are laid out in the network (reference §1).
enum class Population : std::uint8_t {
  kMossyFibre = 0,   // MF: one input neuron per sensor channel
  kOutput = 1,       // OUT: one motor neuron per actuator, decoded into the actor
  kGranule = 2,      // GrC: cerebellar granule cells (read by the cerebellum)
  kGolgi = 3,        // GoC: inhibitory feedback onto granule cells
  kPurkinje = 4,     // PkC: push/pull pair per actuator, driven by the cerebellum
  kNuclear = 5,      // DCN: deep cerebellar nuclei, driven by the cerebellum
  kMotorHidden = 6,  // MH: recurrent motor pool, the only plastic part of the SNN
};
inline constexpr int kPopulationCount = 7;
std::string_view population_name(Population population);

struct PopulationSpec {
  Population population;
  int size = 0;
  IzhikevichParams params;
  // Protected populations take part in no R-STDP: a synapse with a protected end is fixed.
  bool is_protected = true;
  // Share of excitatory neurons (+1 sign); the rest are inhibitory (-1).
  float excitatory_fraction = 1.0f;
};

enum class WiringRule : std::uint8_t {
  kFixedFanIn,       // every target gets exactly `amount` distinct random sources
  kPairProbability,  // every (source, target) pair is connected with probability `amount`
};

struct ProjectionSpec {
  Population from;
  Population to;
  WiringRule rule;
  float amount;
  float weight_lo;  // magnitudes drawn uniformly in [lo, hi], signed by the source
  float weight_hi;
};

struct TopologyPreset {
  std::string name;
  std::vector<PopulationSpec> populations;  // layout order, one entry per Population
  std::vector<ProjectionSpec> projections;
  // Mirror actuator pairs start with equal input strength (reference §1 "bilateral init").
  bool bilateral_output_init = true;
};

TopologyPreset freenove_232_preset();
TopologyPreset freenove_560_preset();
TopologyPreset go2_preset();
// The preset names that preset_by_name accepts.
std::vector<std::string> preset_names();
// Throws Error(kInvalidArgument) naming the known presets when `name` is none of them.
TopologyPreset preset_by_name(std::string_view name);

// A hash of everything in the preset that shapes a brain (sizes, cell parameters,
// projections). Brains of different fingerprints cannot be loaded into each other.
std::uint64_t topology_fingerprint(const TopologyPreset& preset);
std::string fingerprint_hex(std::uint64_t fingerprint);

struct PopulationRange {
  int begin = 0;
  int size = 0;
  int end() const { return begin + size; }
  bool contains(int neuron) const { return neuron >= begin && neuron < begin + size; }
};

// Synapses in compressed sparse rows by presynaptic neuron, so a spike delivers along
// one contiguous row. Weights carry the source's sign.
struct SynapseRows {
  std::vector<std::uint32_t> row_begin;  // size neurons + 1
  std::vector<std::uint32_t> post;
  std::vector<float> weight;
  std::size_t size() const { return post.size(); }
};

// A preset realised for one seed: neuron layout, signs and synapses.
struct Topology {
  TopologyPreset preset;
  std::uint64_t fingerprint = 0;
  std::array<PopulationRange, kPopulationCount> ranges{};
  int neuron_count = 0;
  std::vector<float> sign;  // per neuron, +1 or -1
  SynapseRows synapses;

  const PopulationRange& range(Population p) const { return ranges[static_cast<int>(p)]; }
  bool is_protected(int neuron) const;
  Population population_of(int neuron) const;
};

// Lays out the populations and draws the wiring from `random`.
Topology build_topology(const TopologyPreset& preset, Random& random);

// Sets the layout part (ranges, fingerprint) of a topology from its preset, with no
// synapses; used when the synapses come from a saved brain.
Topology layout_topology(const TopologyPreset& preset);

}  // namespace flocke
