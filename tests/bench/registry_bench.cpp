// Registry speed: commit (push) and checkout of brain versions, for freenove-560 and go2,
// on a real SQLite file in WAL mode with synchronous=FULL (each push is on disk when it
// returns). Each commit is a real learning session's brain (3,000 synthetic-body steps)
// pushed on the previous one; the *_1pct variants change 1 % of the plastic weights
// instead, the lighter load earlier figures used.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <random>

#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"
#include "core/telemetry_frame.h"
#include "storage/brain_registry.h"

namespace flocke {
namespace {

// Commits push this many different sessions (one each iteration, so none repeats content);
// checkouts read back the first kCheckoutVersions.
constexpr int kSessions = 200;
constexpr int kCheckoutVersions = 48;

// The brain after each of kSessions real sessions, computed once per preset.
const std::vector<proto::BrainState>& real_sessions(const std::string& preset) {
  static std::map<std::string, std::vector<proto::BrainState>> cache;
  auto& states = cache[preset];
  if (states.empty()) {
    BrainConfig config;
    config.preset = preset;
    Brain brain(config);
    MotorCommand command;
    for (int s = 0; s < kSessions; ++s) {
      SyntheticBody body(1000 + static_cast<std::uint64_t>(s));
      brain.begin_session();
      for (int i = 0; i < 3000; ++i) {
        brain.step(body.sensors(), command);
        body.apply(command);
      }
      brain.end_session();
      states.push_back(save_brain_state(brain));
    }
  }
  return states;
}

struct RegistryFixture {
  RegistryFixture(const std::string& preset, bool one_percent) : one_percent(one_percent) {
    dir = std::filesystem::temp_directory_path() /
          ("flocke-registry-bench-" + preset + "-" + std::to_string(getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    BrainConfig config;
    config.preset = preset;
    Brain brain(config);
    plastic = brain.network().plastic_synapses();
    state = save_brain_state(brain);
    if (!one_percent) sessions = &real_sessions(preset);
    registry.emplace(dir / "registry.db");
    registry->create_brain("rex", "robot", preset, state.topology_fingerprint());
    head = registry->push("rex", state, options("")).version.id;
  }
  ~RegistryFixture() {
    registry.reset();
    std::filesystem::remove_all(dir);
  }
  static storage::PushOptions options(const std::string& parent) {
    storage::PushOptions o;
    o.parent = parent;
    o.author = {storage::AuthorKind::kRobot, "dog"};
    return o;
  }
  // The next session's brain.
  void learn() {
    if (!one_percent) {
      state = (*sessions)[static_cast<std::size_t>(pushed % kSessions)];
      return;
    }
    auto* weights = state.mutable_tensors();
    for (auto& t : *weights) {
      if (t.name() != "topology.weight") continue;
      for (std::size_t i = 0; i < plastic.size() / 100 + 1; ++i)
        t.set_floats(static_cast<int>(plastic[rng() % plastic.size()]),
                     0.001f * static_cast<float>(rng() % 1000));
    }
    state.mutable_counters()->set_total_steps(state.counters().total_steps() + 3000);
  }
  std::string push() {
    head = registry->push("rex", state, options(head)).version.id;
    ++pushed;
    return head;
  }

  bool one_percent;
  std::filesystem::path dir;
  std::vector<std::uint32_t> plastic;
  const std::vector<proto::BrainState>* sessions = nullptr;
  proto::BrainState state;
  std::optional<storage::BrainRegistry> registry;
  std::string head;
  long pushed = 0;
  std::mt19937 rng{7};
};

// The p50 and p99 of per-operation wall times, as counters (milliseconds).
void set_percentiles(benchmark::State& bench, std::vector<double>& ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  bench.counters["p50_ms"] = ms[ms.size() / 2];
  bench.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void BM_Commit(benchmark::State& bench, const std::string& preset, bool one_percent) {
  RegistryFixture f(preset, one_percent);
  std::vector<double> ms;
  for (auto _ : bench) {
    bench.PauseTiming();
    f.learn();
    bench.ResumeTiming();
    const auto start = Clock::now();
    benchmark::DoNotOptimize(f.push());
    ms.push_back(ms_since(start));
  }
  set_percentiles(bench, ms);
  bench.counters["store_bytes_per_version"] =
      static_cast<double>(f.registry->size().chunk_payload_bytes) /
      static_cast<double>(f.registry->size().versions);
}

// Checkout of the newest of kCheckoutVersions versions, and of every version in turn (every
// depth of the delta chains). A fresh registry each time: no piece is in memory.
void BM_Checkout(benchmark::State& bench, const std::string& preset, bool one_percent) {
  RegistryFixture f(preset, one_percent);
  std::vector<std::string> ids;
  for (int i = 0; i < kCheckoutVersions; ++i) {
    f.learn();
    ids.push_back(f.push());
  }
  const bool every_version = bench.range(0) == 1;
  std::vector<double> ms;
  std::size_t next = 0;
  for (auto _ : bench) {
    const std::string& id = every_version ? ids[next++ % ids.size()] : f.head;
    const auto start = Clock::now();
    benchmark::DoNotOptimize(f.registry->checkout(id));
    ms.push_back(ms_since(start));
  }
  set_percentiles(bench, ms);
}

// Telemetry as a robot streams it: freenove-560 on the synthetic body at 50 Hz.
const std::vector<proto::Frame>& telemetry_hour() {
  static const std::vector<proto::Frame> frames = [] {
    std::vector<proto::Frame> out(180'000);  // one hour at 50 Hz
    Brain brain(BrainConfig{});
    SyntheticBody body(3);
    MotorCommand command;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const Sensors sensors = body.sensors();
      brain.step(sensors, command);
      body.apply(command);
      fill_frame(i, 0.02 * static_cast<double>(i), sensors, command, brain.report(), out[i]);
    }
    return out;
  }();
  return frames;
}

// Frames per second into one store, in batches of `range(0)` frames (50 = one second of
// a robot's 50 Hz telemetry per batch, as flocke-robot sends them).
void BM_FrameIngest(benchmark::State& bench) {
  RegistryFixture f("freenove-560", true);
  const auto& frames = telemetry_hour();
  const auto batch_frames = static_cast<std::size_t>(bench.range(0));
  auto& log = f.registry->sessions();
  const std::int64_t session = log.start("rex", "dog", storage::SessionKind::kHardware, f.head);
  proto::FrameBatch batch;
  std::size_t at = 0;
  for (auto _ : bench) {
    bench.PauseTiming();
    batch.Clear();
    batch.set_first_sequence(at);
    for (std::size_t k = 0; k < batch_frames; ++k) {
      proto::Frame* frame = batch.add_frames();
      *frame = frames[(at + k) % frames.size()];
      frame->set_sequence(at + k);
    }
    bench.ResumeTiming();
    log.append(session, batch);
    at += batch_frames;
  }
  bench.SetItemsProcessed(static_cast<std::int64_t>(at));
}

// The store one robot's hour of 50 Hz telemetry takes, in one-second batches.
void BM_StoreSizePerHour(benchmark::State& bench) {
  const auto& frames = telemetry_hour();
  for (auto _ : bench) {
    RegistryFixture f("freenove-560", true);
    auto& log = f.registry->sessions();
    const std::int64_t session = log.start("rex", "dog", storage::SessionKind::kHardware, f.head);
    proto::FrameBatch batch;
    for (std::size_t at = 0; at < frames.size(); at += 50) {
      batch.Clear();
      batch.set_first_sequence(at);
      for (std::size_t k = 0; k < 50; ++k) *batch.add_frames() = frames[at + k];
      log.append(session, batch);
    }
    const auto info = log.info(session);
    f.registry.reset();  // checkpoints the WAL into the file
    bench.counters["frame_MB_per_hour"] = static_cast<double>(info.stored_bytes) / 1e6;
    bench.counters["file_MB_per_hour"] =
        static_cast<double>(std::filesystem::file_size(f.dir / "registry.db")) / 1e6;
    bench.counters["bytes_per_frame"] =
        static_cast<double>(info.stored_bytes) / static_cast<double>(info.frame_count);
  }
}

// Wall-clock time throughout: waiting for the file system is part of a store's cost.
BENCHMARK(BM_FrameIngest)->Arg(50)->Arg(500)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_StoreSizePerHour)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Commit, freenove_560, std::string("freenove-560"), false)
    ->Iterations(kSessions)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Commit, go2, std::string("go2"), false)
    ->Iterations(kSessions)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Commit, freenove_560_1pct, std::string("freenove-560"), true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Commit, go2_1pct, std::string("go2"), true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// Arg 0: the head; 1: every version in turn.
BENCHMARK_CAPTURE(BM_Checkout, freenove_560, std::string("freenove-560"), false)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Checkout, go2, std::string("go2"), false)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace flocke
