// flocke ab: the persistence experiment (Table 5) through real sessions, arms A (fresh),
// B (the trained head) and C (fresh with B's gate and CPG state), on the MuJoCo backend.
#include <fmt/core.h>

#include "client/flocke-robot/sim_backend.h"
#include "client/flocke/cli_context.h"
#include "client/robot/ab_experiment.h"
#include "client/robot/session_length.h"
#include "client/robot/stop_signals.h"

namespace flocke::cli {

void add_ab_command(CLI::App& app, CliContext& ctx) {
  auto* c = app.add_subcommand(
      "ab", "the persistence experiment: fresh (A), trained head (B), fresh + B's gate (C)");
  struct Args {
    std::string brain, body = "freenove", scene = "flat", duration;
    long steps = 0;
    double rate_hz = 0.0;
    int seeds = 1;
    std::uint64_t seed = 1;
    bool prepare = false;
    int prepare_sessions = 2;
    long prepare_steps = 5000;
  };
  auto a = std::make_shared<Args>();
  c->add_option("--brain", a->brain, "the brain (made by --prepare if new)")->required();
  c->add_option("--body", a->body, "freenove or go2, for a new brain")->capture_default_str();
  c->add_option("--scene", a->scene, "flat, wall, light, ball or hills")->capture_default_str();
  c->add_option("--steps", a->steps, "control steps per arm (default 3000)")
      ->check(CLI::Range(1L, 10'000'000L));
  c->add_option("--duration", a->duration, "wall-clock length of each arm at --rate: 60s, 2m");
  c->add_option("--rate", a->rate_hz, "steps per second; 0 = as fast as possible")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& t) -> std::string {
            const double r = std::strtod(t.c_str(), nullptr);  // NaN fails both comparisons
            return r == 0.0 || (r >= robot::kMinRateHz && r <= 100000.0)
                       ? ""
                       : "must be 0 or 0.1 to 100000";
          },
          "HZ"));
  c->add_option("--seeds", a->seeds, "runs per arm (mean ± sd)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  c->add_option("--seed", a->seed, "the first fresh brain's seed")->capture_default_str();
  c->add_flag("--prepare", a->prepare,
              "train the head first (robot sessions), making the brain if new");
  c->add_option("--prepare-sessions", a->prepare_sessions)
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  c->add_option("--prepare-steps", a->prepare_steps, "steps per preparing session")
      ->capture_default_str()
      ->check(CLI::Range(1L, 10'000'000L));
  c->callback([&ctx, a] {
    robot::AbOptions o;
    ctx.connect();  // the same server, token and TLS as every verb; fails early if away
    o.connect = ctx.connect_options();
    o.brain = a->brain;
    o.body = a->body;
    o.loop.steps = robot::session_steps(a->steps, a->duration, a->rate_hz);
    o.loop.rate_hz = a->rate_hz;
    o.seeds = a->seeds;
    o.first_seed = a->seed;
    o.prepare = a->prepare;
    o.prepare_sessions = a->prepare_sessions;
    o.prepare_steps = a->prepare_steps;
    o.log = [](const std::string& line) { fmt::print(stderr, "flocke ab: {}\n", line); };
    const SceneKind scene = scene_from_name(a->scene);
    static robot::StopFlag stop{0};
    robot::install_stop_signals(stop);
    const robot::BackendFactory backend = [scene](const std::string& body, long steps,
                                                  std::uint64_t seed) {
      return std::make_unique<robot::SimBackend>(body, scene, steps, seed);
    };
    const auto result = robot::run_ab_experiment(o, backend, stop);
    if (ctx.json) {
      fmt::print("{}\n", robot::ab_json(result).dump());
    } else {
      fmt::print("brain '{}', B from version {}; {} steps per arm, {} seed(s); branches ab/{}/\n",
                 a->brain, result.head_version.substr(0, 12), o.loop.steps, a->seeds, result.run);
      fmt::print("{}", robot::ab_table(result));
    }
    if (!result.error.empty())
      throw Error(ErrorKind::kUnavailable, "the experiment stopped early: " + result.error);
    if (stop.load() != 0) throw Error(ErrorKind::kUnavailable, "the experiment was stopped");
  });
}

}  // namespace flocke::cli
