// Registry speed: commit (push) and checkout of a brain version, for freenove-560 and go2,
// on a real SQLite file in WAL mode. Each commit is one learning session's change (1 % of
// the plastic weights and the counters) on top of the previous version.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "core/brain.h"
#include "core/brain_state.h"
#include "storage/brain_registry.h"

namespace flocke {
namespace {

struct RegistryFixture {
  explicit RegistryFixture(const std::string& preset) {
    dir = std::filesystem::temp_directory_path() / ("flocke-registry-bench-" + preset + "-" + std::to_string(getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    BrainConfig config;
    config.preset = preset;
    Brain brain(config);
    plastic = brain.network().plastic_synapses();
    state = save_brain_state(brain);
    registry.emplace(dir / "registry.db");
    registry->create_brain("rex", "robot", preset, state.topology_fingerprint());
    head = registry->push("rex", state, storage::PushOptions{"", {storage::AuthorKind::kRobot, "dog"}, "", {}, {}}).version.id;
  }
  ~RegistryFixture() {
    registry.reset();
    std::filesystem::remove_all(dir);
  }
  void learn() {
    auto* weights = state.mutable_tensors();
    for (auto& t : *weights) {
      if (t.name() != "topology.weight") continue;
      for (std::size_t i = 0; i < plastic.size() / 100 + 1; ++i) t.set_floats(static_cast<int>(plastic[rng() % plastic.size()]), 0.001f * static_cast<float>(rng() % 1000));
    }
    state.mutable_counters()->set_total_steps(state.counters().total_steps() + 3000);
  }
  std::string push() {
    head = registry->push("rex", state, storage::PushOptions{head, {storage::AuthorKind::kRobot, "dog"}, "", {}, {}}).version.id;
    return head;
  }

  std::filesystem::path dir;
  std::vector<std::uint32_t> plastic;
  proto::BrainState state;
  std::optional<storage::BrainRegistry> registry;
  std::string head;
  std::mt19937 rng{7};
};

void BM_Commit(benchmark::State& bench, const std::string& preset) {
  RegistryFixture f(preset);
  for (auto _ : bench) {
    bench.PauseTiming();
    f.learn();
    bench.ResumeTiming();
    benchmark::DoNotOptimize(f.push());
  }
  bench.counters["store_bytes_per_version"] =
      static_cast<double>(f.registry->size().chunk_payload_bytes) / static_cast<double>(f.registry->size().versions);
}

// Checkout of the newest of 60 versions: its chunks sit at the end of delta chains.
void BM_Checkout(benchmark::State& bench, const std::string& preset) {
  RegistryFixture f(preset);
  for (int i = 0; i < 60; ++i) {
    f.learn();
    f.push();
  }
  for (auto _ : bench) benchmark::DoNotOptimize(f.registry->checkout(f.head));
}

BENCHMARK_CAPTURE(BM_Commit, freenove_560, std::string("freenove-560"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Commit, go2, std::string("go2"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Checkout, freenove_560, std::string("freenove-560"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Checkout, go2, std::string("go2"))->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flocke
