// Small hand-made topologies for tests of single neurons and single synapses.
#pragma once

#include "core/spiking_network.h"
#include "core/topology.h"

namespace flocke::testing {

// A preset with every population empty and no projections; tests fill in what they need.
inline TopologyPreset empty_preset() {
  TopologyPreset preset = freenove_232_preset();
  preset.name = "test";
  for (auto& population : preset.populations) population.size = 0;
  preset.projections.clear();
  preset.bilateral_output_init = false;
  return preset;
}

// One neuron (in the MF slot) with the given parameters.
inline Topology single_neuron(const IzhikevichParams& params) {
  TopologyPreset preset = empty_preset();
  preset.populations[0].size = 1;
  preset.populations[0].params = params;
  Random random(1);
  return build_topology(preset, random);
}

}  // namespace flocke::testing
