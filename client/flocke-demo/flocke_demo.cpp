// flocke-demo: a brain driven for N steps by a synthetic body, printing its metrics.
// The stand-in for the sim A/B persistence experiment until a simulator and the server
// exist: run it fresh, save, run it again from the saved brain and compare.
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <optional>

#include "client/lib/brain_file.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"

namespace {

struct RunTotals {
  double dopamine = 0.0;
  double correction = 0.0;
  float peak_firing = 0.0f;
  long steps_to_full_competence = -1;
};

void print_progress(const flocke::Brain& brain, long step, long steps, float distance) {
  const auto& r = brain.report();
  fmt::print(
      "step {:>7}/{}  competence {:.3f}  CPG {:4.1f}%  DA {:.2f}  NE {:.2f}  firing {:.3f}  "
      "reward {:+6.2f}  |corr| {:.4f}  distance {:.2f} m\n",
      step, steps, r.competence, 100.0f * r.cpg_weight, r.dopamine, r.norepinephrine,
      r.firing_fraction, r.reward, r.mean_abs_correction, distance);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flocke-demo: run a spiking brain on a synthetic body and print its metrics"};
  std::string preset = "freenove-560", cpg = "sine", load_path, save_path;
  long steps = 10000, report_every = 1000;
  std::uint64_t seed = 1;
  bool json = false;
  app.add_option("--preset", preset, "topology preset: freenove-232, freenove-560, go2")
      ->capture_default_str();
  app.add_option("--steps", steps, "control steps to run")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of a fresh brain and of the synthetic body")
      ->capture_default_str();
  app.add_option("--cpg", cpg, "pattern generator: sine, freenove, mogli")->capture_default_str();
  app.add_option("--load", load_path, "continue from this brain file instead of a fresh brain");
  app.add_option("--save", save_path, "write the brain here at the end");
  app.add_option("--report-every", report_every, "steps between progress lines (0: none)")
      ->capture_default_str();
  app.add_flag("--json", json, "print one JSON summary line instead of text");
  CLI11_PARSE(app, argc, argv);

  flocke::BrainConfig config;
  config.preset = preset;
  config.seed = seed;
  try {
    config.cpg = flocke::cpg_kind_from_name(cpg);
    flocke::preset_by_name(preset);
  } catch (const flocke::Error& e) {
    fmt::print(stderr, "flocke-demo: {}\n", e.what());
    return 2;
  }

  if (!save_path.empty()) {
    try {
      flocke::require_brain_file_folder(save_path);
    } catch (const flocke::Error& e) {
      fmt::print(stderr, "flocke-demo: {}\n", e.what());
      return 2;
    }
  }

  std::optional<flocke::Brain> loaded;
  try {
    if (!load_path.empty()) {
      loaded.emplace(flocke::load_brain_file(load_path, config));
    } else {
      loaded.emplace(config);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "flocke-demo: {}\n", e.what());
    return 2;
  }
  flocke::Brain& brain = *loaded;
  brain.begin_session();

  flocke::SyntheticBody body(seed);
  flocke::MotorCommand command;
  RunTotals totals;
  const float initial_competence = brain.gate().competence();
  const float initial_cpg_weight = brain.gate().cpg_weight();
  const auto start = std::chrono::steady_clock::now();
  for (long step = 1; step <= steps; ++step) {
    brain.step(body.sensors(), command);
    body.apply(command);
    const auto& r = brain.report();
    totals.dopamine += r.dopamine;
    totals.correction += r.mean_abs_correction;
    totals.peak_firing = std::max(totals.peak_firing, r.firing_fraction);
    if (totals.steps_to_full_competence < 0 && r.competence >= 0.99f)
      totals.steps_to_full_competence = step;
    if (!json && report_every > 0 && step % report_every == 0)
      print_progress(brain, step, steps, body.distance_m());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  brain.end_session();

  if (!save_path.empty()) {
    try {
      flocke::write_brain_file(save_path, flocke::save_brain_state(brain));
    } catch (const std::exception& e) {
      fmt::print(stderr, "flocke-demo: {}\n", e.what());
      return 2;
    }
  }

  const auto& counters = brain.counters();
  if (json) {
    fmt::print(
        "{{\"preset\":\"{}\",\"cpg\":\"{}\",\"steps\":{},\"initial_competence\":{:.4f},"
        "\"initial_cpg_weight\":{:.4f},\"final_competence\":{:.4f},\"final_cpg_weight\":{:.4f},"
        "\"steps_to_competence_099\":{},\"mean_da\":{:.4f},\"peak_firing_rate\":{:.4f},"
        "\"mean_correction\":{:.5f},\"distance_m\":{:.3f},\"session_count\":{},\"total_steps\":{},"
        "\"us_per_step\":{:.2f},\"state_bytes\":{}}}\n",
        preset, cpg, steps, initial_competence, initial_cpg_weight, brain.gate().competence(),
        brain.gate().cpg_weight(), totals.steps_to_full_competence, totals.dopamine / steps,
        totals.peak_firing, totals.correction / steps, body.distance_m(), counters.session_count,
        counters.total_steps, 1e6 * seconds / steps, flocke::brain_state_bytes(brain));
    return 0;
  }
  fmt::print("\n{} brain, {} CPG, {} steps in {:.2f} s ({:.1f} us/step, {:.0f} steps/s)\n", preset,
             cpg, steps, seconds, 1e6 * seconds / steps, steps / seconds);
  fmt::print("  at step 1:      competence {:.3f}, CPG weight {:.1f}%\n", initial_competence,
             100 * initial_cpg_weight);
  fmt::print("  at the end:     competence {:.3f}, CPG weight {:.1f}%\n", brain.gate().competence(),
             100 * brain.gate().cpg_weight());
  fmt::print("  competence 0.99 reached at step {}\n", totals.steps_to_full_competence);
  fmt::print("  mean DA {:.3f}, peak firing rate {:.3f}, mean |correction| {:.4f}\n",
             totals.dopamine / steps, totals.peak_firing, totals.correction / steps);
  fmt::print("  brain: {} sessions, {} total steps, {} bytes of state{}\n", counters.session_count,
             counters.total_steps, flocke::brain_state_bytes(brain),
             save_path.empty() ? "" : ", saved to " + save_path);
  return 0;
}
