// Shared test helpers: a temporary store file, real brain states and a plastic-weight
// perturbation like a short learning session's.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "core/brain.h"
#include "core/brain_state.h"
#include "storage/brain_registry.h"

namespace flocke::storage::testing {

// A fresh directory per test, removed afterwards.
class TempStore : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("flocke-storage-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path store_path() const { return dir_ / "registry.db"; }

  std::filesystem::path dir_;
};

inline proto::BrainState fresh_state(const std::string& preset = "freenove-560",
                                     std::uint64_t seed = 1) {
  BrainConfig config;
  config.preset = preset;
  config.seed = seed;
  Brain brain(config);
  return save_brain_state(brain);
}

inline std::uint64_t fingerprint_of(const proto::BrainState& state) {
  return state.topology_fingerprint();
}

inline proto::Tensor* tensor(proto::BrainState& state, const std::string& name) {
  for (auto& t : *state.mutable_tensors()) {
    if (t.name() == name) return &t;
  }
  ADD_FAILURE() << "no tensor " << name;
  return nullptr;
}

// Indices of the plastic synapses in "topology.weight" (the wiring depends on the seed).
inline std::vector<std::uint32_t> plastic_synapses(const std::string& preset, std::uint64_t seed) {
  BrainConfig config;
  config.preset = preset;
  config.seed = seed;
  Brain brain(config);
  return brain.network().plastic_synapses();
}

// Changes `fraction` of the plastic weights by a small step, as a learning session does.
inline void perturb_plastic_weights(proto::BrainState& state,
                                    const std::vector<std::uint32_t>& plastic, double fraction,
                                    std::mt19937& rng) {
  auto* weights = tensor(state, "topology.weight")->mutable_floats();
  std::uniform_int_distribution<std::size_t> pick(0, plastic.size() - 1);
  std::uniform_real_distribution<float> step(-0.01f, 0.01f);
  const auto n = static_cast<std::size_t>(fraction * static_cast<double>(plastic.size()) + 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    float& w = weights->at(static_cast<int>(plastic[pick(rng)]));
    w += step(rng);
  }
  auto* counters = state.mutable_counters();
  counters->set_total_steps(counters->total_steps() + 3000);
  counters->set_session_count(counters->session_count() + 1);
}

inline Author robot(const std::string& name = "dog-1") { return Author{AuthorKind::kRobot, name}; }

// A clock the test moves by hand, for RegistryOptions::clock (leases, retention ages).
class FakeClock {
 public:
  Clock clock() const {
    return [now = now_] { return now->load(); };
  }
  void advance(std::chrono::milliseconds by) { *now_ += by.count(); }
  std::int64_t now() const { return now_->load(); }

 private:
  std::shared_ptr<std::atomic<std::int64_t>> now_ =
      std::make_shared<std::atomic<std::int64_t>>(1'700'000'000'000);
};

inline RegistryOptions options_with(const FakeClock& clock) {
  RegistryOptions options;
  options.clock = clock.clock();
  return options;
}

// A store with one freenove-560 brain "rex" whose head is a fresh state (`first_`), on a
// clock of the test's own.
class StoreWithBrain : public TempStore {
 protected:
  void SetUp() override {
    TempStore::SetUp();
    reg_.emplace(store_path(), options_with(clock_));
    state_ = fresh_state();
    reg_->create_brain("rex", "freenove", "freenove-560", state_.topology_fingerprint());
    first_ = reg_->push("rex", state_, PushOptions{"", robot(), "fresh", {}, {}, {}}).version.id;
  }

  FakeClock clock_;
  std::optional<BrainRegistry> reg_;
  proto::BrainState state_;
  std::string first_;
};

}  // namespace flocke::storage::testing

#include "core/synthetic_body.h"
#include "core/telemetry_frame.h"
#include "proto/frame.pb.h"

namespace flocke::storage::testing {

// A brain trained session after session on the synthetic body, as a robot would run it:
// each of `sessions` sessions `steps` control steps on a body of its own; the state after
// each session.
inline std::vector<proto::BrainState> trained_sessions(const std::string& preset,
                                                       std::uint64_t seed, int sessions,
                                                       long steps = 3000) {
  BrainConfig config;
  config.preset = preset;
  config.seed = seed;
  Brain brain(config);
  MotorCommand command;
  std::vector<proto::BrainState> states;
  for (int s = 0; s < sessions; ++s) {
    SyntheticBody body(seed * 1000 + static_cast<std::uint64_t>(s));
    brain.begin_session();
    for (long i = 0; i < steps; ++i) {
      brain.step(body.sensors(), command);
      body.apply(command);
    }
    brain.end_session();
    states.push_back(save_brain_state(brain));
  }
  return states;
}

// Telemetry as a robot streams it: a brain on the synthetic body, one frame per 20 ms
// control step, cut into batches of `batch_frames`.
inline std::vector<proto::FrameBatch> telemetry(std::size_t frames, std::size_t batch_frames,
                                                std::uint64_t seed = 1) {
  BrainConfig config;
  config.seed = seed;
  Brain brain(config);
  SyntheticBody body(seed);
  MotorCommand command;
  std::vector<proto::FrameBatch> batches;
  for (std::size_t i = 0; i < frames; ++i) {
    if (i % batch_frames == 0) {
      batches.emplace_back();
      batches.back().set_first_sequence(i);
    }
    const Sensors sensors = body.sensors();
    brain.step(sensors, command);
    body.apply(command);
    fill_frame(i, 0.02 * static_cast<double>(i), sensors, command, brain.report(),
               *batches.back().add_frames());
  }
  return batches;
}

}  // namespace flocke::storage::testing
