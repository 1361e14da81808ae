// flocke-robot-loop-bench: the robot's control loop on the MuJoCo freenove body with a
// freenove-560 brain, frames built as a session streams them. Reports the loop's compute
// time per step (brain step and frame; p50, p99, max), the backend's time (physics), and
// what that costs at 50 Hz: the loop's share of one core, and the rate it could sustain.
// A second, paced run at --rate measures start jitter and late steps in real time.
// --spikes-rounds N: the unpaced run N times each without and with Frame.spikes filled (as
// while somebody watches the session), alternated, to show what the spike summary costs.
#include <fmt/core.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>

#include "client/flocke-robot/sim_backend.h"
#include "client/lib/session_brain.h"
#include "client/robot/control_loop.h"

namespace {

double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

void print(const char* what, const flocke::robot::SessionFigures& f, double cpu_s) {
  fmt::print("{}: {} steps in {:.2f} s, process CPU {:.2f} s\n", what, f.steps, f.seconds, cpu_s);
  fmt::print(
      "  compute (brain + frame) p50 {:.1f} us, p99 {:.1f} us, max {:.0f} us, mean {:.1f} us\n",
      f.compute.p50_us, f.compute.p99_us, f.compute.max_us, f.compute.mean_us);
  fmt::print("  backend (MuJoCo read, step, settle) p50 {:.1f} us, p99 {:.1f} us\n", f.io.p50_us,
             f.io.p99_us);
  if (f.start_jitter.max_us > 0)
    fmt::print("  start jitter p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us; late steps {}\n",
               f.start_jitter.p50_us, f.start_jitter.p99_us, f.start_jitter.max_us, f.late_steps);
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 20000;
  double paced_rate = 50.0;
  double paced_seconds = 10.0;
  CLI::App app{"flocke-robot-loop-bench: the robot loop's compute time per step"};
  app.add_option("--steps", steps, "steps of the unpaced run")->capture_default_str();
  app.add_option("--rate", paced_rate, "the paced run's rate (0: skip it)")->capture_default_str();
  app.add_option("--seconds", paced_seconds, "the paced run's length")->capture_default_str();
  int spikes_rounds = 0;
  app.add_option("--spikes-rounds", spikes_rounds,
                 "compare the unpaced run without and with the spike summary, N rounds each")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  using namespace flocke;
  client::SessionBrainSpec spec;
  proto::FrameBatch batch;
  robot::LoopHooks hooks;
  hooks.on_frame = [&batch](const proto::Frame& frame) {  // as SessionStream::add does
    *batch.add_frames() = frame;
    if (batch.frames_size() >= 50) batch.Clear();
  };
  {
    Brain brain = client::make_session_brain(spec, nullptr);
    robot::SimBackend body("freenove", SceneKind::kFlat, steps, 1);
    robot::LoopOptions loop;
    loop.steps = steps;
    loop.rate_hz = 0.0;
    robot::StopFlag stop{0};
    const double cpu0 = cpu_seconds();
    const auto f = robot::run_control_loop(brain, body, loop, hooks, stop);
    print("as fast as possible", f, cpu_seconds() - cpu0);
    fmt::print(
        "  at 50 Hz the loop's compute is {:.3f} % of one core (p99: {:.3f} %); "
        "it could run at {:.0f} Hz (p99)\n",
        f.compute.mean_us * 50.0 / 1e4, f.compute.p99_us * 50.0 / 1e4, 1e6 / f.compute.p99_us);
  }
  for (int round = 0; round < 2 * spikes_rounds; ++round) {
    const bool spikes = round % 2 == 1;
    robot::LoopHooks arm = hooks;
    std::size_t spike_bytes = 0;
    arm.on_frame = [&batch, &spike_bytes](const proto::Frame& frame) {
      spike_bytes = frame.spikes().size();
      *batch.add_frames() = frame;
      if (batch.frames_size() >= 50) batch.Clear();
    };
    arm.spikes_wanted = [spikes] { return spikes; };
    Brain brain = client::make_session_brain(spec, nullptr);
    robot::SimBackend body("freenove", SceneKind::kFlat, steps, 1);
    robot::LoopOptions loop;
    loop.steps = steps;
    loop.rate_hz = 0.0;
    robot::StopFlag stop{0};
    const auto f = robot::run_control_loop(brain, body, loop, arm, stop);
    fmt::print("spikes {} (round {}, {} bytes a frame): compute p50 {:.2f} us, p99 {:.2f} us, "
               "mean {:.2f} us\n",
               spikes ? "on " : "off", round / 2 + 1, spike_bytes, f.compute.p50_us,
               f.compute.p99_us, f.compute.mean_us);
  }
  if (paced_rate > 0.0) {
    Brain brain = client::make_session_brain(spec, nullptr);
    const long paced_steps = std::lround(paced_rate * paced_seconds);
    robot::SimBackend body("freenove", SceneKind::kFlat, paced_steps, 1);
    robot::LoopOptions loop;
    loop.steps = paced_steps;
    loop.rate_hz = paced_rate;
    robot::StopFlag stop{0};
    const double cpu0 = cpu_seconds();
    const auto f = robot::run_control_loop(brain, body, loop, hooks, stop);
    const double cpu = cpu_seconds() - cpu0;
    print(fmt::format("paced at {:.0f} Hz", paced_rate).c_str(), f, cpu);
    fmt::print("  the whole process (loop and physics) used {:.2f} % of one core\n",
               100.0 * cpu / f.seconds);
  }
  return 0;
}
