// Ablations: one mechanism of the brain switched off through its configuration.
#include "core/ablation.h"

#include <array>
#include <limits>
#include <string>

#include "proto/error.h"

namespace flocke {
namespace {

constexpr std::array kMechanisms{
    AblatableMechanism{
        "obstacle-reflex",
        "the brainstem's brake, stop, back-off and turn from the sonar are gone, and with them the "
        "avoidance microzone's teacher (the cerebellum's obstacle climbing fibres and DCN brake "
        "stay)"},
    AblatableMechanism{
        "avoidance-learning",
        "the avoidance microzone neither learns nor turns (a loaded brain's learnt turn too): only "
        "the innate turn reflex turns away"},
    AblatableMechanism{"phototaxis", "the phototaxis PID and the light memory steer nothing"},
    AblatableMechanism{"run-and-tumble", "never tumbles towards the light"},
    AblatableMechanism{"vor", "the visual orienting reflex does not turn towards a seen ball"},
    AblatableMechanism{"actor",
                       "the readout's gain is 0: the network commands nothing, so the motors get "
                       "the CPG, the correction and the reflexes only (and competence stays low)"},
    AblatableMechanism{
        "r-stdp",
        "R-STDP changes no weight (its learning rate is 0) and the readout learns nothing from "
        "reward (no exploration, V stays; its motor imitation stays); the network still runs"},
    AblatableMechanism{"cerebellum",
                       "the cerebellum's motor correction is 0 (it still learns and brakes); the "
                       "avoidance microzone is separate (avoidance-learning)"},
    AblatableMechanism{"network",
                       "the CPG alone drives the motors (the seed's CPG-only arm): its weight is "
                       "1 and its amplitude matures on its own clock; the actor, R-STDP and the "
                       "cerebellum's correction are off (the reflexes and steering stay)"},
};

}  // namespace

std::span<const AblatableMechanism> ablatable_mechanisms() { return kMechanisms; }

void disable_mechanism(BrainConfig& config, std::string_view name) {
  if (name == "obstacle-reflex") {
    config.obstacle.range_max_m = 0.0f;  // nothing is ever in range
  } else if (name == "avoidance-learning") {
    config.avoidance.ltd_rate = 0.0f;
    config.avoidance.turn_gain = 0.0f;  // a loaded brain's learnt weights turn nothing either
  } else if (name == "phototaxis") {
    config.phototaxis.output_limit = 0.0f;  // also bounds the light memory's steer
  } else if (name == "run-and-tumble") {
    config.run_and_tumble.tumble_min_brightness = std::numeric_limits<float>::infinity();
  } else if (name == "vor") {
    config.vor.max_output = 0.0f;
  } else if (name == "actor") {
    config.decoder.gain = 0.0f;
  } else if (name == "r-stdp") {
    config.rstdp.base_rate = 0.0f;
    config.decoder.reward_rate = 0.0f;
  } else if (name == "cerebellum") {
    config.cerebellum.mix_end = 0.0f;  // the correction's scale at full ramp
  } else if (name == "network") {
    config.cpg_only = true;
    for (const char* part : {"actor", "r-stdp", "cerebellum"}) disable_mechanism(config, part);
  } else {
    std::string known;
    for (const auto& m : kMechanisms) known += (known.empty() ? "" : ", ") + std::string(m.name);
    throw Error(ErrorKind::kInvalidArgument, "unknown mechanism '" + std::string(name) +
                                                 "' to switch off (known: " + known + ")");
  }
}

}  // namespace flocke
