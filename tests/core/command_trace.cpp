// flocke-command-trace: the motor commands a brain gives on the deterministic synthetic
// body, step by step as exact hex floats, so two builds of the brain (x86-64 and aarch64
// under qemu, deploy/check-aarch64-commands.sh) can be compared bit for bit on one brain
// file. Also --compare A B: the first differing step and the largest difference of two
// traces; --compare-states A B: what differs first between two brain files. The mean
// compute time of Brain::step goes to stderr.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "client/lib/brain_file.h"
#include "client/lib/session_brain.h"
#include "client/lib/session_replay.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"

namespace {

struct TraceLine {
  long step = 0;
  std::vector<float> u;
};

std::vector<TraceLine> read_trace(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<TraceLine> lines;
  std::string text;
  while (std::getline(in, text)) {
    std::istringstream fields(text);
    TraceLine line;
    std::string word;
    if (!(fields >> word) || word != "step" || !(fields >> line.step)) continue;
    while (fields >> word) line.u.push_back(std::strtof(word.c_str(), nullptr));
    if (line.u.size() != static_cast<std::size_t>(flocke::kMotorCount))
      throw std::runtime_error(path + ": step " + std::to_string(line.step) + " has " +
                               std::to_string(line.u.size()) + " commands, not " +
                               std::to_string(flocke::kMotorCount));
    lines.push_back(std::move(line));
  }
  return lines;
}

// 0: identical; 1: they differ (first step, largest difference printed); 2: unreadable.
int compare_traces(const std::string& a_path, const std::string& b_path) {
  std::vector<TraceLine> a, b;
  try {
    a = read_trace(a_path);
    b = read_trace(b_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flocke-command-trace: %s\n", e.what());
    return 2;
  }
  if (a.empty()) {
    std::fprintf(stderr, "flocke-command-trace: %s has no steps\n", a_path.c_str());
    return 2;
  }
  const std::size_t common = std::min(a.size(), b.size());
  long first_step = -1, steps_differing = 0;
  int first_joint = -1;
  double max_abs = 0.0;
  long max_step = -1;
  for (std::size_t i = 0; i < common; ++i) {
    bool differs = false;
    for (int j = 0; j < flocke::kMotorCount; ++j) {
      const float x = a[i].u[j], y = b[i].u[j];
      if (x == y || (std::isnan(x) && std::isnan(y))) continue;
      differs = true;
      if (first_step < 0) first_step = a[i].step, first_joint = j;
      const double d = std::abs(static_cast<double>(x) - static_cast<double>(y));
      if (d > max_abs) max_abs = d, max_step = a[i].step;
    }
    steps_differing += differs;
  }
  if (first_step < 0 && a.size() == b.size()) {
    std::printf("identical: %zu steps x %d commands bit for bit\n", common, flocke::kMotorCount);
    return 0;
  }
  if (a.size() != b.size())
    std::printf("different lengths: %zu and %zu steps\n", a.size(), b.size());
  if (first_step >= 0) {
    const auto& fa = a[first_step - a[0].step].u[first_joint];
    const auto& fb = b[first_step - a[0].step].u[first_joint];
    std::printf(
        "differ: first at step %ld (motor %d: %a vs %a), %ld of %zu steps differ, max abs "
        "difference %.3g (step %ld)\n",
        first_step, first_joint, fa, fb, steps_differing, common, max_abs, max_step);
  }
  return 1;
}

// 0: the same state; 1: what differs first is printed; 2: unreadable.
int compare_states(const std::string& a_path, const std::string& b_path) {
  try {
    const std::string difference = flocke::client::brain_state_difference(
        flocke::read_brain_file(a_path), flocke::read_brain_file(b_path));
    if (difference.empty()) {
      std::printf("identical brain states\n");
      return 0;
    }
    std::printf("brain states differ: %s\n", difference.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flocke-command-trace: %s\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "flocke-command-trace: a brain's motor commands on the synthetic body, as hex floats"};
  std::string brain_path, save_path, body = "freenove";
  std::vector<std::string> compare, compare_state_files;
  std::optional<std::uint64_t> fresh_seed;
  std::uint64_t body_seed = 1;
  long steps = 1000;
  auto* brain_opt = app.add_option("--brain", brain_path,
                                   "a brain file (serialised BrainState, client/lib/brain_file.h)");
  app.add_option("--fresh-seed", fresh_seed, "a fresh brain of the body's defaults, this seed")
      ->excludes(brain_opt);
  app.add_option("--body", body, "body whose brain defaults apply: freenove, go2")
      ->capture_default_str();
  app.add_option("--steps", steps, "control steps")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--body-seed", body_seed, "seed of the synthetic body's sensor noise")
      ->capture_default_str();
  app.add_option("--save", save_path, "write the brain here after the run");
  app.add_option("--compare", compare, "compare two traces instead (exit 1 if they differ)")
      ->expected(2);
  app.add_option("--compare-states", compare_state_files,
                 "compare two brain files instead (exit 1 if they differ)")
      ->expected(2);
  CLI11_PARSE(app, argc, argv);

  if (!compare.empty()) return compare_traces(compare[0], compare[1]);
  if (!compare_state_files.empty())
    return compare_states(compare_state_files[0], compare_state_files[1]);
  if (brain_path.empty() && !fresh_seed) {
    std::fprintf(stderr, "flocke-command-trace: give --brain FILE or --fresh-seed N\n");
    return 2;
  }

  std::optional<flocke::Brain> made;
  try {
    flocke::client::SessionBrainSpec spec;
    spec.body = body;
    if (fresh_seed) {
      spec.fresh_seed = *fresh_seed;
      made.emplace(flocke::client::make_session_brain(spec, nullptr));
    } else {
      const flocke::proto::BrainState state = flocke::read_brain_file(brain_path);
      made.emplace(flocke::client::make_session_brain(spec, &state));
    }
    if (!save_path.empty()) flocke::require_brain_file_folder(save_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flocke-command-trace: %s\n", e.what());
    return 2;
  }
  flocke::Brain& brain = *made;
  brain.begin_session();
  flocke::SyntheticBody synthetic(body_seed);
  flocke::MotorCommand command;
  std::chrono::steady_clock::duration compute{};
  for (long step = 1; step <= steps; ++step) {
    const auto start = std::chrono::steady_clock::now();
    brain.step(synthetic.sensors(), command);
    compute += std::chrono::steady_clock::now() - start;
    std::printf("step %ld", step);
    for (const float u : command.u) std::printf(" %a", u);
    std::printf("\n");
    synthetic.apply(command);
  }
  brain.end_session();
  if (!save_path.empty()) {
    try {
      flocke::write_brain_file(save_path, flocke::save_brain_state(brain));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "flocke-command-trace: %s\n", e.what());
      return 2;
    }
  }
  std::fprintf(stderr, "flocke-command-trace: %ld steps, %s brain, mean %.2f us per Brain::step\n",
               steps, brain.config().preset.c_str(),
               std::chrono::duration<double, std::micro>(compute).count() / steps);
  return 0;
}
