// flocke-bench: microseconds per brain control step for each topology preset (3 SNN
// substeps + decode + cerebellum + CPG + reflexes + gate + R-STDP), its parts, and the
// bytes of brain state. It measures; it asserts nothing.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"

namespace flocke {
namespace {

// A recorded stream of plausible sensor frames, replayed so the benchmark times the
// brain alone.
std::vector<Sensors> sensor_stream(std::size_t count) {
  Brain driver(BrainConfig{});
  SyntheticBody body(7);
  std::vector<Sensors> frames;
  frames.reserve(count);
  MotorCommand command;
  for (std::size_t i = 0; i < count; ++i) {
    frames.push_back(body.sensors());
    driver.step(body.sensors(), command);
    body.apply(command);
  }
  return frames;
}

const std::vector<Sensors>& frames() {
  static const std::vector<Sensors> stream = sensor_stream(2000);
  return stream;
}

BrainConfig config_for(const std::string& preset, CpgKind cpg) {
  BrainConfig config;
  config.preset = preset;
  config.cpg = cpg;
  if (preset == "go2") {
    config.body_mass_kg = 15.2f;
    config.standing_height_m = 0.27f;
  }
  return config;
}

void add_brain_counters(benchmark::State& state, const Brain& brain) {
  state.counters["state_bytes"] = static_cast<double>(brain_state_bytes(brain));
  state.counters["neurons"] = brain.network().topology().neuron_count;
  state.counters["synapses"] = static_cast<double>(brain.network().topology().synapses.size());
  state.counters["plastic"] = static_cast<double>(brain.network().plastic_synapses().size());
}

void brain_step(benchmark::State& state, std::string preset, CpgKind cpg) {
  Brain brain(config_for(preset, cpg));
  const auto& stream = frames();
  MotorCommand command;
  for (std::size_t i = 0; i < 500; ++i) brain.step(stream[i % stream.size()], command);  // warm up
  std::size_t i = 0;
  for (auto _ : state) {
    brain.step(stream[i++ % stream.size()], command);
    benchmark::DoNotOptimize(command);
  }
  add_brain_counters(state, brain);
}

void snn_substeps(benchmark::State& state, std::string preset) {
  Brain brain(config_for(preset, CpgKind::kSine));
  const auto& stream = frames();
  MotorCommand command;
  for (std::size_t i = 0; i < 500; ++i) brain.step(stream[i % stream.size()], command);
  for (auto _ : state) {
    brain.network().run_step(0.2f, brain.random());
    benchmark::DoNotOptimize(brain.network().step_spike_count().data());
  }
}

void rstdp_update(benchmark::State& state, std::string preset) {
  Brain brain(config_for(preset, CpgKind::kSine));
  const auto& stream = frames();
  MotorCommand command;
  for (std::size_t i = 0; i < 500; ++i) brain.step(stream[i % stream.size()], command);
  for (auto _ : state) {
    brain.network().mutable_state().eligibility.setConstant(0.5f);
    benchmark::DoNotOptimize(apply_rstdp(brain.network(), 0.5f, 0.0f, 0.3f, RStdpConfig{}));
  }
}

void save_state(benchmark::State& state, std::string preset) {
  Brain brain(config_for(preset, CpgKind::kSine));
  for (auto _ : state) benchmark::DoNotOptimize(save_brain_state(brain));
  add_brain_counters(state, brain);
}

void register_all() {
  for (const std::string preset : {"freenove-232", "freenove-560", "go2"}) {
    benchmark::RegisterBenchmark(("BrainStep/" + preset).c_str(), brain_step, preset,
                                 CpgKind::kSine)
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("BrainStep/freenove-560/freenove-cpg", brain_step,
                               std::string("freenove-560"), CpgKind::kFreenove)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("BrainStep/freenove-560/mogli-cpg", brain_step,
                               std::string("freenove-560"), CpgKind::kMogli)
      ->Unit(benchmark::kMicrosecond);
  for (const std::string preset : {"freenove-232", "freenove-560", "go2"}) {
    benchmark::RegisterBenchmark(("SnnThreeSubsteps/" + preset).c_str(), snn_substeps, preset)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("RStdpUpdate/" + preset).c_str(), rstdp_update, preset)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("SaveBrainState/" + preset).c_str(), save_state, preset)
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace
}  // namespace flocke

int main(int argc, char** argv) {
  flocke::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
