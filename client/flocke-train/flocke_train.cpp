// flocke-train: a brain trained in a MuJoCo world for N steps, printing a summary (text or
// one JSON object). --bench measures physics alone against the full loop.
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "client/lib/brain_file.h"
#include "client/lib/frame_file.h"
#include "core/ablation.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "core/telemetry_frame.h"
#include "models/brain_defaults.h"
#include "models/mujoco_body.h"
#include "models/training.h"

namespace {

using flocke::TrainingSummary;

void print_progress_bar(long step, long steps, const TrainingSummary& s,
                        const flocke::Brain& brain) {
  const int width = 30;
  const int filled = static_cast<int>(width * step / std::max(1L, steps));
  fmt::print(
      stderr,
      "\r[{:<{}}] {:>3}%  step {}/{}  distance {:.2f} m  falls {}  competence {:.2f}  CPG {:.0f}%",
      std::string(static_cast<std::size_t>(filled), '#'), width, 100 * step / std::max(1L, steps),
      step, steps, s.distance_m, s.falls, brain.gate().competence(),
      100.0f * brain.gate().cpg_weight());
  std::fflush(stderr);
}

// A measured value for the JSON summary: rounded to `digits` decimals (a summary, not a
// dump), and null when it is not finite (nlohmann writes NaN and infinity as null).
double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::isfinite(value) ? std::round(value * scale) / scale : value;
}

void add_gait(nlohmann::ordered_json& j, const flocke::GaitMetrics& g) {
  j["lr_correlation"] = rounded(g.lr_correlation, 4);
  j["diagonal_correlation"] = rounded(g.diagonal_correlation, 4);
  j["spectral_entropy_bits"] = rounded(g.spectral_entropy_bits, 4);
  j["fundamental_energy"] = rounded(g.fundamental_energy, 4);
  j["gait_frequency_hz"] = rounded(g.gait_frequency_hz, 4);
  j["periodicity_deviation"] = rounded(g.periodicity_deviation, 4);
  j["joint_variance"] = rounded(g.joint_variance, 6);
  j["diagonal_asymmetry"] = rounded(g.diagonal_asymmetry, 5);
}

void print_gait(const std::string& label, const flocke::GaitMetrics& g) {
  fmt::print(
      "  {}: L/R r {:+.2f}, diagonal r {:+.2f}, {:.2f} Hz, spectral entropy {:.2f} bits, "
      "fundamental {:.1f}%,\n"
      "        periodicity CV {:.3f}, joint variance {:.4f}, diagonal asymmetry {:.4f}\n",
      label, g.lr_correlation, g.diagonal_correlation, g.gait_frequency_hz, g.spectral_entropy_bits,
      100.0 * g.fundamental_energy, g.periodicity_deviation, g.joint_variance,
      g.diagonal_asymmetry);
}

// "FROM:TO" as a span of steps, or an error a person can act on.
flocke::GaitWindow parse_gait_window(const std::string& text, long steps) {
  const auto colon = text.find(':');
  long from = -1, to = -1;
  try {
    if (colon != std::string::npos) {
      std::size_t used = 0;
      from = std::stol(text.substr(0, colon), &used);
      if (used != colon) from = -1;
      to = std::stol(text.substr(colon + 1), &used);
      if (used != text.size() - colon - 1) to = -1;
    }
  } catch (const std::exception&) {
    from = to = -1;
  }
  if (from < 0 || to < 0)
    throw std::invalid_argument("--gait-window '" + text +
                                "': give FROM:TO in steps, e.g. 1000:5000");
  if (to - from < 64 || to > steps) {
    throw std::invalid_argument(fmt::format(
        "--gait-window '{}': the span must hold at least 64 steps and end by --steps ({})", text,
        steps));
  }
  return {from, to};
}

// The run's summary as one JSON object, keys in this order.
nlohmann::ordered_json json_summary(const TrainingSummary& s, flocke::Course course,
                                    const std::vector<std::string>& without,
                                    const std::vector<flocke::GaitWindow>& windows) {
  nlohmann::ordered_json j;
  j["distance_m"] = rounded(s.distance_m, 4);
  j["falls"] = s.falls;
  j["upright_streak"] = s.upright_streak;
  j["competence"] = rounded(s.competence, 4);
  j["cpg_weight"] = rounded(s.cpg_weight, 4);
  j["mean_da"] = rounded(s.mean_da, 4);
  j["peak_firing_rate"] = rounded(s.peak_firing_rate, 4);
  j["targets_reached"] = s.targets_reached;
  j["lamp_reached_steps"] = s.lamp_reached_steps;
  j["max_light_heading_error_deg"] = rounded(s.max_light_heading_error_deg, 1);
  j["wall_hits"] = s.wall_hits;
  j["wall_avoids"] = s.wall_avoids;
  j["wall_trials"] = nlohmann::ordered_json::array();
  for (const auto& t : s.wall_trials) {
    j["wall_trials"].push_back({{"steps", t.steps},
                                {"closest_m", rounded(t.closest_m, 3)},
                                {"approach_deg", rounded(t.approach_deg, 1)},
                                {"start_m", rounded(t.start_m, 3)},
                                {"outcome", std::string(flocke::wall_outcome_name(t.outcome))}});
  }
  j["tumble_events"] = s.tumble_events;
  j["min_ball_distance_m"] = rounded(s.min_ball_distance_m, 4);
  j["ball_contact_frames"] = s.ball_contact_frames;
  j["ball_contact_episodes"] = s.ball_contact_episodes;
  j["min_ball_gap_m"] = s.min_ball_gap_m < 0.0
                            ? nlohmann::ordered_json()
                            : nlohmann::ordered_json(rounded(s.min_ball_gap_m, 4));
  j["curriculum_stage"] = s.curriculum_stage;
  j["mean_correction"] = rounded(s.mean_correction, 5);
  j["actor_share"] = rounded(s.actor_share, 3);
  j["steps"] = s.steps;
  j["course"] = std::string(flocke::course_name(course));  // the light and wall scenes'
  j["resets"] = s.resets;
  j["steps_per_second"] = rounded(s.steps_per_second, 1);
  j["physics_steps_per_second"] = rounded(s.physics_steps_per_second, 1);
  j["without"] = without;
  if (s.gait) add_gait(j, *s.gait);
  if (!windows.empty()) {
    j["gait_windows"] = nlohmann::ordered_json::array();
    for (std::size_t w = 0; w < windows.size() && w < s.window_gaits.size(); ++w) {
      nlohmann::ordered_json window{{"from_step", windows[w].from_step},
                                    {"to_step", windows[w].to_step}};
      add_gait(window, s.window_gaits[w]);
      j["gait_windows"].push_back(window);
    }
  }
  return j;
}

// Physics alone (the same model stepping the recorded commands) against brain + physics,
// in alternating rounds from the same start (a copy of the brain, the body reset), so both
// see the same machine; the median round of each is reported, with the range.
int run_bench(const flocke::Brain& initial_brain, flocke::MujocoBody& body, long steps,
              int rounds) {
  using Clock = std::chrono::steady_clock;
  std::vector<flocke::MotorCommand> commands(static_cast<std::size_t>(steps));
  flocke::Sensors sensors;
  std::vector<double> full, physics;
  for (int round = 0; round < rounds; ++round) {
    flocke::Brain brain = initial_brain;
    body.reset();
    const auto t0 = Clock::now();
    for (long i = 0; i < steps; ++i) {
      body.read(sensors);
      brain.step(sensors, commands[static_cast<std::size_t>(i)]);
      body.apply(commands[static_cast<std::size_t>(i)]);
      body.step();
    }
    const auto t1 = Clock::now();
    body.reset();
    for (long i = 0; i < steps; ++i) {
      body.read(sensors);
      body.apply(commands[static_cast<std::size_t>(i)]);
      body.step();
    }
    const auto t2 = Clock::now();
    full.push_back(steps / std::chrono::duration<double>(t1 - t0).count());
    physics.push_back(steps / std::chrono::duration<double>(t2 - t1).count());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const auto [full_min, full_max] = std::minmax_element(full.begin(), full.end());
  const auto [physics_min, physics_max] = std::minmax_element(physics.begin(), physics.end());
  const double full_median = median(full), physics_median = median(physics);
  fmt::print("{} rounds of {} steps, median (range):\n", rounds, steps);
  fmt::print("physics only: {:.0f} steps/s ({:.0f}-{:.0f})\n", physics_median, *physics_min,
             *physics_max);
  fmt::print(
      "full loop (brain + physics): {:.0f} steps/s ({:.0f}-{:.0f}), {:.0f} % of physics only\n",
      full_median, *full_min, *full_max, 100.0 * full_median / physics_median);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flocke-train: train a spiking brain in a MuJoCo world and print what it did"};
  std::string body_name = "freenove", scene = "flat", course = "seeded", cpg = "sine", preset,
              brain_path, save_path, drift_path, telemetry_path;
  long steps = 10000;
  std::uint64_t seed = 1;
  bool json = false, bench = false, gait = false;
  int bench_rounds = 5;
  double light_bearing_deg = 0.0;
  std::vector<std::string> without, gait_windows;
  app.add_option("--body", body_name, "body: freenove, go2")->capture_default_str();
  app.add_option("--scene", scene, "scene: flat, wall, light, ball, hills (seeded heightfield)")
      ->capture_default_str();
  app.add_option("--steps", steps, "control steps of 5 ms")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of a fresh brain and of the drift noise")
      ->capture_default_str();
  app.add_option("--brain", brain_path, "continue from this brain file instead of a fresh brain");
  app.add_option("--save", save_path, "write the trained brain here");
  app.add_option(
      "--preset", preset,
      "topology of a fresh brain (a loaded one must match); default freenove-560, go2 for the Go2");
  app.add_option("--cpg", cpg, "pattern generator of a fresh brain: sine, freenove, mogli")
      ->capture_default_str();
  app.add_option("--drift", drift_path, "hardware drift profile (JSON)");
  app.add_option("--course", course,
                 "light and wall scenes: seeded (three lamps 60-150 degrees off the robot's "
                 "heading, 3-4 m away, reached within 1 m; wall trials at a seeded angle of up to "
                 "35 degrees) or reference (lamps ahead; every wall trial head-on)")
      ->capture_default_str();
  auto* light_bearing = app.add_option(
      "--light-bearing", light_bearing_deg,
      "light scene, --course reference: bearing of the first lamp from the robot's heading, "
      "degrees (> 0 left; 180 = behind)");
  light_bearing->capture_default_str()->check(CLI::Range(-180.0, 180.0));
  app.add_flag("--json", json, "print one JSON object instead of text");
  app.add_option("--telemetry", telemetry_path,
                 "write every step's Frame to this file (FrameBatch records)");
  app.add_flag("--gait", gait, "add gait analysis of the last 8,192 steps to the summary");
  app.add_option("--gait-window", gait_windows,
                 "add gait analysis of the steps FROM:TO (repeatable; the paper's Table 6: "
                 "--gait-window 1000:5000 --gait-window 35000:49000)");
  app.add_flag("--bench", bench,
               "measure physics alone against the full loop (--steps each, in rounds), then exit");
  app.add_option("--bench-rounds", bench_rounds, "rounds of --bench; the median is reported")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  std::string mechanisms_help =
      "switch a mechanism off for this run, to measure what it does (repeatable):";
  for (const auto& m : flocke::ablatable_mechanisms())
    mechanisms_help += fmt::format("\n  {}: {}", m.name, m.effect);
  app.add_option("--without", without, mechanisms_help);
  CLI11_PARSE(app, argc, argv);

  try {
    if (!save_path.empty()) flocke::require_brain_file_folder(save_path);
    const flocke::BodyDescription description = flocke::body_description_by_name(body_name);
    const flocke::SceneKind scene_kind = flocke::scene_from_name(scene);
    flocke::TrainingConfig config;
    config.scene = scene_kind;
    config.steps = steps;
    config.seed = seed;
    config.analyze_gait = gait;
    for (const auto& window : gait_windows)
      config.gait_windows.push_back(parse_gait_window(window, steps));
    config.course = flocke::course_from_name(course);
    if (light_bearing->count() > 0 &&
        (scene_kind != flocke::SceneKind::kLight || config.course != flocke::Course::kReference))
      throw std::invalid_argument(
          "--light-bearing places the first lamp of the light scene's reference course: give "
          "--scene light --course reference");
    config.light_first_bearing_rad =
        static_cast<float>(light_bearing_deg * 3.14159265358979 / 180.0);
    if (!drift_path.empty()) config.drift = flocke::load_drift_profile(drift_path);

    const auto models = flocke::models_directory();
    flocke::MujocoBody body(
        flocke::World::load(models / description.file, models / flocke::scene_file(scene_kind)),
        description);
    flocke::BrainConfig brain_config = flocke::default_brain_config(
        description, {.preset = preset, .seed = seed, .cpg = flocke::cpg_kind_from_name(cpg)});
    for (const auto& mechanism : without) flocke::disable_mechanism(brain_config, mechanism);
    std::optional<flocke::Brain> loaded;
    if (!brain_path.empty()) {
      loaded.emplace(flocke::load_brain_file(brain_path, brain_config));
    } else {
      loaded.emplace(brain_config);
    }
    flocke::Brain& brain = *loaded;
    if (bench) return run_bench(brain, body, steps, bench_rounds);

    std::optional<flocke::FrameFileWriter> telemetry;
    flocke::proto::Frame frame;
    if (!telemetry_path.empty()) {
      telemetry.emplace(telemetry_path);
      config.observer = [&](long step, const flocke::Sensors& s,
                            const flocke::MotorCommand& command, const flocke::Brain& b,
                            const flocke::MujocoBody& m, bool episode_reset) {
        flocke::StepExtras extras;
        extras.episode_reset = episode_reset;
        extras.has_position = true;
        extras.x_m = m.x();
        extras.y_m = m.y();
        flocke::fill_step_frame(static_cast<std::uint64_t>(step), m.time_s(), s, command, b, extras,
                                frame);
        telemetry->add(frame);
      };
    }
    brain.begin_session();
    const bool bar = !json && ::isatty(STDERR_FILENO);
    const TrainingSummary summary = flocke::run_training(
        brain, body, config, [&](long step, long total, const TrainingSummary& so_far) {
          if (bar) print_progress_bar(step, total, so_far, brain);
        });
    if (bar) fmt::print(stderr, "\n");
    if (telemetry) telemetry->close();
    brain.end_session();
    if (!save_path.empty()) {
      flocke::write_brain_file(save_path, flocke::save_brain_state(brain));
      if (!without.empty()) {
        fmt::print(stderr,
                   "flocke-train: note: {} learnt without {}; the file does not record that\n",
                   save_path, fmt::join(without, ", "));
      }
    }

    if (json) {
      fmt::print("{}\n", json_summary(summary, config.course, without, config.gait_windows).dump());
    } else {
      fmt::print(
          "{} on {} ({} CPG{}), {} steps in {:.1f} s ({:.0f} steps/s; its time in physics, {:.0f} "
          "steps/s)\n",
          body_name,
          scene_kind == flocke::SceneKind::kLight || scene_kind == flocke::SceneKind::kWall
              ? fmt::format("{} ({} course)", scene, flocke::course_name(config.course))
              : scene,
          cpg, without.empty() ? "" : fmt::format(", without {}", fmt::join(without, ", ")),
          summary.steps, summary.seconds, summary.steps_per_second,
          summary.physics_steps_per_second);
      fmt::print("  distance {:.2f} m, falls {}, longest upright streak {}, resets {}\n",
                 summary.distance_m, summary.falls, summary.upright_streak, summary.resets);
      fmt::print(
          "  competence {:.3f}, CPG weight {:.1f}%, actor share {:.1f}% (second half), mean DA "
          "{:.3f}, peak firing {:.3f}, mean |corr| {:.4f}\n",
          summary.competence, 100.0f * summary.cpg_weight, 100.0 * summary.actor_share,
          summary.mean_da, summary.peak_firing_rate, summary.mean_correction);
      if (summary.gait) print_gait("gait", *summary.gait);
      for (std::size_t w = 0; w < summary.window_gaits.size(); ++w) {
        const auto& span = config.gait_windows[w];
        print_gait(fmt::format("gait, steps {}-{}", span.from_step, span.to_step),
                   summary.window_gaits[w]);
      }
      if (scene_kind == flocke::SceneKind::kLight) {
        fmt::print("  light targets reached {}{} (at steps {}), run-and-tumble events {}\n",
                   summary.targets_reached, config.course == flocke::Course::kSeeded ? " of 3" : "",
                   summary.lamp_reached_steps.empty()
                       ? std::string("none")
                       : fmt::format("{}", fmt::join(summary.lamp_reached_steps, ", ")),
                   summary.tumble_events);
        if (config.course == flocke::Course::kReference)
          fmt::print("  largest heading error after 10 s {}\n",
                     summary.max_light_heading_error_deg < 0.0
                         ? std::string("n/a (a run under 10 s)")
                         : fmt::format("{:.0f} deg", summary.max_light_heading_error_deg));
      }
      if (scene_kind == flocke::SceneKind::kWall) {
        fmt::print("  wall hits per quarter {} {} {} {}, trials that turned away {}\n",
                   summary.wall_hits[0], summary.wall_hits[1], summary.wall_hits[2],
                   summary.wall_hits[3], summary.wall_avoids);
        for (std::size_t i = 0; i < summary.wall_trials.size(); ++i) {
          const auto& t = summary.wall_trials[i];
          fmt::print("    trial {}: from {:.2f} m at {:+.0f} deg, {} steps, closest {:.2f} m, {}\n",
                     i + 1, t.start_m, t.approach_deg, t.steps, t.closest_m,
                     flocke::wall_outcome_name(t.outcome));
        }
      }
      if (scene_kind == flocke::SceneKind::kBall) {
        fmt::print("  closest to the ball {:.2f} m, curriculum stage {}\n",
                   summary.min_ball_distance_m, summary.curriculum_stage + 1);
        fmt::print("  ball contact: {} frames in {} episodes, nearest surface gap {}\n",
                   summary.ball_contact_frames, summary.ball_contact_episodes,
                   summary.min_ball_gap_m < 0.0 ? std::string("over 0.5 m")
                                                : fmt::format("{:.3f} m", summary.min_ball_gap_m));
      }
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flocke-train: {}\n", e.what());
    return 2;
  }
}
