// flocke-robot: one robot session. Pulls the brain (or starts a fresh one), runs it at the
// rate on a backend (sim: MuJoCo; hardware: the Pi; synthetic: a MuJoCo-free stand-in),
// streams every frame to the server, pushes the learnt brain and prints the summary.
// `flocke-robot sync DIR` uploads offline sessions; `flocke-robot pull DIR` takes a brain
// offline. Exit status 0 ok, 1 failed, 2 bad usage, 3 the end is spooled (server away).
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <memory>

#include "client/lib/server_connection.h"
#include "client/robot/hardware_backend.h"
#include "client/robot/robot_session.h"
#include "client/robot/session_length.h"
#include "client/robot/stop_signals.h"
#include "client/robot/synthetic_backend.h"
#include "proto/names.h"
#include "proto/wire_defaults.h"
#ifdef FLOCKE_HAVE_MUJOCO
#include "client/flocke-robot/sim_backend.h"
#endif

namespace {

using namespace flocke;
using namespace flocke::robot;

// The body of an offline folder's brain: the one `flocke-robot pull` recorded in its origin,
// checked against --body; freenove for a folder that never saw a server.
std::string offline_body(const std::filesystem::path& dir, const std::string& asked) {
  std::ifstream origin(dir / "origin");
  std::string brain, version, body;
  std::getline(origin, brain);
  std::getline(origin, version);
  std::getline(origin, body);
  if (!body.empty() && !asked.empty() && body != asked) {
    throw Error(ErrorKind::kInvalidArgument, dir.string() + " holds a " + body + " brain, not a " +
                                                 asked +
                                                 " one: leave --body out or use another folder");
  }
  return !body.empty() ? body : asked.empty() ? "freenove" : asked;
}

struct RunArgs {
#ifdef FLOCKE_HAVE_MUJOCO
  std::string backend = "sim";
#else
  std::string backend = "hardware";  // the Pi's build has no simulator
#endif
  std::string server, token, token_file, brain, body, scene = "flat", duration, offline;
  HardwareOptions hardware;
  bool self_test = false;
  std::string spool = "flocke-spool", branch, start;
  long steps = 0;
  double rate_hz = 50.0;
  bool fresh = false, json = false, quiet = false;
  std::uint64_t seed = 1;
  double autosave_min = 5.0;
};

std::unique_ptr<RobotBackend> open_backend(const RunArgs& a, long steps) {
  if (a.backend == "synthetic") return std::make_unique<SyntheticBackend>(a.seed);
  if (a.backend == "hardware") return open_hardware_backend(a.hardware);
  if (a.backend == "sim") {
#ifdef FLOCKE_HAVE_MUJOCO
    return std::make_unique<SimBackend>(a.body.empty() ? "freenove" : a.body,
                                        scene_from_name(a.scene), steps, a.seed);
#else
    (void)steps;
    throw Error(ErrorKind::kUnavailable,
                "this flocke-robot was built without MuJoCo (the Pi build): use --backend "
                "hardware or synthetic");
#endif
  }
  throw Error(ErrorKind::kInvalidArgument,
              "unknown backend '" + a.backend + "' (known: sim, hardware, synthetic)");
}

void print_summary(const nlohmann::ordered_json& s) {
  const auto num = [&](const char* key) { return s.value(key, 0.0); };
  fmt::print("steps {:.0f} in {:.1f} s ({})\n", num("steps"), num("seconds"),
             s.value("end", std::string("?")));
  const double to_competence = num("steps_to_competence");
  fmt::print("competence {:.3f} -> {:.3f} ({}), CPG weight {:.3f} -> {:.3f}\n",
             num("initial_competence"), num("final_competence"),
             to_competence < 0 ? std::string("0.99 not reached")
                               : fmt::format("0.99 after {:.0f} steps", to_competence),
             num("initial_cpg_weight"), num("final_cpg_weight"));
  fmt::print(
      "distance {:.3f} m, falls {:.0f}, actor share {:.4f}, peak firing {:.3f}, mean DA "
      "{:.3f}\n",
      num("distance_m"), num("falls"), num("actor_share"), num("peak_firing_rate"), num("mean_da"));
  fmt::print("experience {:.0f} steps / {:.0f} sessions before, {:.0f} / {:.0f} after\n",
             num("prior_steps"), num("prior_sessions"), num("after_steps"), num("after_sessions"));
  fmt::print(
      "loop compute p50 {:.1f} us, p99 {:.1f} us; start jitter p99 {:.0f} us; late steps "
      "{:.0f}\n",
      num("compute_p50_us"), num("compute_p99_us"), num("jitter_p99_us"), num("late_steps"));
}

client::ConnectOptions connect_options(const RunArgs& a) {
  client::ConnectOptions c;
  c.server = a.server.empty() ? client::default_server() : a.server;
  c.token = !a.token.empty()        ? a.token
            : !a.token_file.empty() ? client::token_from_file(a.token_file)
                                    : client::default_token();
  c.client_name = "flocke-robot";
  c.attempts = 3;
  return c;
}

int run(const RunArgs& a) {
  const long steps = session_steps(a.steps, a.duration, a.rate_hz);
  if (!a.branch.empty() && (!is_valid_ref_name(a.branch) || a.branch == "head")) {
    throw Error(ErrorKind::kInvalidArgument,
                "--branch '" + a.branch +
                    "' is not a branch name: names of a-z, 0-9, '.', '_', '-' joined by '/', "
                    "not head (leave --branch out to push to head)");
  }
  static StopFlag stop{0};  // the signal handlers' flag lives as long as the process
  install_stop_signals(stop);
  const auto log = [quiet = a.quiet](const std::string& line) {
    if (!quiet) fmt::print(stderr, "flocke-robot: {}\n", line);
  };
  RunArgs with_hardware = a;
  with_hardware.hardware.rate_hz = a.rate_hz;
  with_hardware.hardware.emergency_stop_asked = stop_signal_received;
  // The dry run's servo lines are its output: they are printed even with --quiet.
  with_hardware.hardware.log = [quiet = a.quiet, dry = a.hardware.dry_run](const std::string& l) {
    if (!quiet || (dry && l.rfind("dry run", 0) == 0)) fmt::print(stderr, "flocke-robot: {}\n", l);
  };
  auto backend = open_backend(with_hardware, steps);
  LoopOptions loop;
  loop.steps = steps;
  loop.rate_hz = a.rate_hz;
  loop.log_late_steps = !a.quiet;

  if (!a.offline.empty()) {
    OfflineOptions o;
    o.dir = a.offline;
    o.brain_spec.body = offline_body(a.offline, a.body);
    o.brain_spec.fresh_seed = a.seed;
    o.fresh = a.fresh;
    o.loop = loop;
    o.log = log;
    const OfflineResult r = run_offline_session(*backend, o, stop);
    if (r.session_dir.empty()) return 130;
    const auto& summary = r.summary;
    if (a.json)
      fmt::print("{}\n", summary.dump());
    else
      print_summary(summary);
    return 0;
  }

  if (a.brain.empty()) throw Error(ErrorKind::kInvalidArgument, "--brain is required online");
  RobotSessionOptions o;
  o.connect = connect_options(a);
  o.brain = a.brain;
  o.brain_spec.body = a.body;
  o.brain_spec.fresh_seed = a.seed;
  o.fresh = a.fresh;
  o.start_spec = a.start;
  o.push_branch = a.branch;
  o.loop = loop;
  o.autosave_every = std::chrono::seconds(std::lround(a.autosave_min * 60.0));
  o.spool_dir = a.spool;
  o.log = log;
  const int recovered = finish_unfinished_sessions(o);
  if (recovered > 0) log(fmt::format("finished {} session(s) an earlier run left", recovered));
  if (stop.load() != 0) {
    log("stopped before the session started");
    return 130;
  }
  const RobotSessionResult r = run_robot_session(*backend, o, stop);
  if (a.json) {
    nlohmann::ordered_json out;
    out["session"] = r.session_id;
    out["start_version"] = r.start_version;
    out["end_version"] = r.end_version;
    out["ref"] = r.ref;
    out["kept_as_branch"] = r.kept_as_branch;
    out["spooled"] = r.spooled;
    out["frames_stored"] = r.frames_stored;
    out["summary"] = r.summary;
    fmt::print("{}\n", out.dump());
  } else {
    print_summary(r.summary);
  }
  if (r.spooled) {
    log("the server was not reached in time: the session's end waits in " + a.spool +
        "; the next flocke-robot run sends it");
    return 3;
  }
  if (r.kept_as_branch) {
    log(
        fmt::format("brain '{}' {}: this session's learning is kept as branch '{}' ({}), "
                    "nothing overwritten",
                    a.brain,
                    a.fresh ? "has a head a fresh brain does not replace"
                            : "moved on during this session (another push landed first)",
                    r.ref, r.end_version.substr(0, 12)));
  } else {
    log(fmt::format("session {} ended; brain pushed as {} ({}), {} frames stored", r.session_id,
                    r.end_version.substr(0, 12), r.ref.empty() ? "no ref moved" : r.ref,
                    r.frames_stored));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  RunArgs a;
  CLI::App app{"flocke-robot: run one robot session of a brain (pull, run, stream, push)"};
  app.add_option("--server", a.server,
                 std::string("HOST:PORT [$FLOCKE_SERVER, else ") + wire::kDefaultServer + "]");
  app.set_config("--config", "",
                 "TOML file of these options (keys: the long names, such as "
                 "server = \"host:7433\"); flags override it");
  app.allow_config_extras(CLI::config_extras_mode::error);  // a misspelt key is an error
  app.add_option("--token", a.token, "robot token [$FLOCKE_TOKEN, else ./flocke-data/admin.token]");
  app.add_option("--token-file", a.token_file, "read the robot token from this file (mode 0600)");
  app.add_option("--brain", a.brain, "the brain's name on the server");
  app.add_option("--backend", a.backend, "sim (MuJoCo), hardware (the Pi) or synthetic")
      ->capture_default_str();
  app.add_option("--body", a.body, "freenove or go2 (default: the brain's own)");
  app.add_option("--scene", a.scene, "sim scene: flat, wall, light, ball, hills")
      ->capture_default_str();
  app.add_option("--duration", a.duration, "wall-clock length at --rate: 60s, 2m, 1h");
  app.add_option("--steps", a.steps, "control steps (default 3000)")
      ->check(CLI::Range(1L, kMaxSessionSteps));
  app.add_option("--rate", a.rate_hz, "control steps per second; 0 = as fast as possible")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& t) -> std::string {
            const double r = std::strtod(t.c_str(), nullptr);
            // NaN fails every comparison, so it is refused too.
            return r == 0.0 || (r >= kMinRateHz && r <= 100000.0) ? ""
                                                                  : "must be 0 or 0.1 to 100000";
          },
          "HZ"));
  app.add_flag("--fresh", a.fresh,
               "a fresh brain instead of the head (pushed to a branch if the brain has a head)");
  app.add_option("--seed", a.seed, "a fresh brain's seed, and the sim's")->capture_default_str();
  app.add_option("--start", a.start, "start from this version or ref instead of head");
  app.add_option("--branch", a.branch, "push to this branch, never head");
  app.add_option("--autosave", a.autosave_min, "minutes between autosave pushes; 0 = none")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& t) -> std::string {
            const double m = std::strtod(t.c_str(), nullptr);
            return m == 0.0 || (m >= 0.5 && m <= 1440.0) ? "" : "must be 0 or 0.5 to 1440 minutes";
          },
          "MIN"));
  app.add_option("--spool", a.spool, "folder for frames and ends not yet on the server")
      ->capture_default_str();
  app.add_option("--offline", a.offline,
                 "no server: the brain from and to this folder, frames spooled there");
  app.add_flag("--json", a.json, "print the result as JSON");
  auto* hw = app.add_option_group("hardware", "the Pi's devices (--backend hardware)");
  hw->add_option("--i2c", a.hardware.i2c_device, "I2C bus of the servo board and IMU")
      ->capture_default_str();
  hw->add_option("--gpio-chip", a.hardware.gpio_chip, "GPIO chip of the sonar")
      ->capture_default_str();
  hw->add_option("--sonar-trigger", a.hardware.sonar_trigger_line, "sonar trigger GPIO line")
      ->capture_default_str()
      ->check(CLI::Range(0, 511));
  hw->add_option("--sonar-echo", a.hardware.sonar_echo_line, "sonar echo GPIO line")
      ->capture_default_str()
      ->check(CLI::Range(0, 511));
  hw->add_option("--imu-axes", a.hardware.imu_axes,
                 "the IMU chip's axes as the body's x (forward), y (left), z (up), such as "
                 "y,-x,z (--self-test shows whether pitch and roll read right)")
      ->capture_default_str();
  hw->add_option("--calibration", a.hardware.calibration_file,
                 "servo offsets: lines of \"CHANNEL OFFSET_DEG\"")
      ->check(CLI::ExistingFile);
  hw->add_flag("--dry-run", a.hardware.dry_run,
               "write nothing to the devices: log every step's servo angles instead");
  hw->add_flag("--self-test", a.self_test,
               "probe the servo board, IMU and sonar, print what was found, and exit");
  app.add_flag("-q,--quiet", a.quiet, "no progress on standard error");

  auto* sync = app.add_subcommand("sync", "upload a folder's offline sessions, each once");
  std::string sync_dir;
  sync->add_option("dir", sync_dir)->required();
  auto* pull = app.add_subcommand("pull", "write a brain version into a folder for --offline");
  std::string pull_dir, pull_spec;
  pull->add_option("dir", pull_dir)->required();
  pull->add_option("--spec", pull_spec, "version or ref (default head)");
  for (auto* sub : {sync, pull}) {
    sub->fallthrough();
  }
  app.fallthrough();
  try {
    app.parse(argc, argv);
    if (sync->parsed()) {
      if (a.brain.empty()) throw Error(ErrorKind::kInvalidArgument, "sync needs --brain");
      const auto report =
          sync_offline(connect_options(a), a.brain, sync_dir,
                       [&](const std::string& l) { fmt::print(stderr, "flocke-robot: {}\n", l); });
      fmt::print("{} session(s) uploaded, {} uploaded before\n", report.uploaded, report.already);
      return 0;
    }
    if (pull->parsed()) {
      if (a.brain.empty()) throw Error(ErrorKind::kInvalidArgument, "pull needs --brain");
      const auto version = pull_for_offline(connect_options(a), a.brain, pull_spec, pull_dir);
      fmt::print("brain '{}' version {} written to {}\n", a.brain, version.substr(0, 12), pull_dir);
      return 0;
    }
    if (a.self_test) {
      const HardwareProbe probe = probe_hardware(a.hardware);
      fmt::print("{}", probe.report);
      return probe.servo_board ? 0 : 1;
    }
    if (!a.token.empty() && !a.token_file.empty())
      throw Error(ErrorKind::kInvalidArgument, "give --token or --token-file, not both");
    return run(a);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  } catch (const Error& e) {
    fmt::print(stderr, "flocke-robot: {}\n", e.what());
    return e.kind() == ErrorKind::kInvalidArgument ? 2 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flocke-robot: {}\n", e.what());
    return 1;
  }
}
