// The control loop and its timing.
#include "client/robot/control_loop.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/step_figures.h"
#include "core/telemetry_frame.h"
#include "proto/error.h"

namespace flocke::robot {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kStopCheck = std::chrono::milliseconds(50);

double micros(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

// Per-step samples in bounded memory: every step until the buffer is full, then every
// second one kept and every second one taken from then on (and so on), so a day-long
// session's percentiles come from an even thinning of all its steps.
class SampleBuffer {
 public:
  explicit SampleBuffer(std::size_t capacity) { samples_.reserve(capacity); }
  void add(float value) {
    if (++seen_ % stride_ != 0) return;
    if (samples_.size() == samples_.capacity()) {
      for (std::size_t i = 0; i < samples_.size() / 2; ++i) samples_[i] = samples_[2 * i + 1];
      samples_.resize(samples_.size() / 2);
      stride_ *= 2;
    }
    samples_.push_back(value);
  }
  std::vector<float>& samples() { return samples_; }

 private:
  std::vector<float> samples_;
  std::uint64_t seen_ = 0, stride_ = 1;
};

TimingFigures timing_of(std::vector<float>& samples) {
  TimingFigures t;
  if (samples.empty()) return t;
  double sum = 0.0;
  for (float s : samples) sum += s;
  t.mean_us = sum / static_cast<double>(samples.size());
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1));
    std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k),
                     samples.end());
    return static_cast<double>(samples[k]);
  };
  t.p50_us = at(0.50);
  t.p99_us = at(0.99);
  t.max_us = *std::max_element(samples.begin(), samples.end());
  return t;
}

// A late step is logged, the first ones each and then one in a hundred, so a slow machine
// does not drown its own log.
void log_late_step(long step, long late_steps, double over_us, double compute_us) {
  if (late_steps <= 10 || late_steps % 100 == 0) {
    fmt::print(stderr,
               "flocke-robot: step {} ended {:.1f} ms after its period ({} late so far; "
               "compute {:.2f} ms)\n",
               step, over_us / 1000.0, late_steps, compute_us / 1000.0);
  }
}

}  // namespace

SessionFigures run_control_loop(Brain& brain, RobotBackend& backend, const LoopOptions& options,
                                const LoopHooks& hooks, StopFlag& stop) {
  SessionFigures f;
  f.initial_competence = brain.gate().competence();
  f.initial_cpg_weight = brain.gate().cpg_weight();
  if (f.initial_competence >= 0.99f) f.steps_to_competence = 0;
  constexpr long kMaxSamples = 1 << 20;  // 4 MB a figure, however long the session
  const auto capacity = static_cast<std::size_t>(std::clamp(options.steps, 2L, kMaxSamples));
  SampleBuffer compute_us(capacity), io_us(capacity),
      jitter_us(options.rate_hz > 0.0 ? capacity : 2);

  if (!(options.rate_hz == 0.0 || (options.rate_hz >= kMinRateHz && options.rate_hz <= 1e6))) {
    throw Error(ErrorKind::kInvalidArgument,
                "a loop runs at 0 (as fast as possible) or 0.1 to 1,000,000 steps per second");
  }
  const bool paced = options.rate_hz > 0.0;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(paced ? 1.0 / options.rate_hz : 0.0));
  Sensors sensors;
  MotorCommand command;
  proto::Frame frame;
  StepFigures figures;
  const auto start = Clock::now();
  auto scheduled = start;
  long step = 0;
  for (; step < options.steps; ++step) {
    if (stop.load(std::memory_order_relaxed) != 0) break;
    if (paced) {
      // In slices, so a stop is seen within 50 ms however slow the rate.
      while (Clock::now() < scheduled && stop.load(std::memory_order_relaxed) == 0)
        std::this_thread::sleep_until(std::min(scheduled, Clock::now() + kStopCheck));
      if (stop.load(std::memory_order_relaxed) != 0) break;
      jitter_us.add(static_cast<float>(std::abs(micros(Clock::now() - scheduled))));
    }
    const auto t0 = Clock::now();
    backend.read(step, sensors);
    const auto t1 = Clock::now();
    brain.step(sensors, command);
    const auto t2 = Clock::now();
    backend.write(command);
    const BrainStepReport& report = brain.report();
    const bool reset = backend.settle(step, sensors, report);
    if (reset) brain.reset_episode();
    const auto t3 = Clock::now();
    StepExtras extras;
    extras.episode_reset = reset;
    extras.has_position = backend.position(extras.x_m, extras.y_m);
    extras.with_spikes = hooks.spikes_wanted && hooks.spikes_wanted();
    fill_step_frame(static_cast<std::uint64_t>(step), micros(t0 - start) / 1e6, sensors, command,
                    brain, extras, frame);
    const auto t4 = Clock::now();
    const double compute = micros(t2 - t1) + micros(t4 - t3);
    frame.set_compute_us(static_cast<float>(compute));
    if (hooks.on_frame) hooks.on_frame(frame);
    compute_us.add(static_cast<float>(compute));
    io_us.add(static_cast<float>(micros(t1 - t0) + micros(t3 - t2)));

    // The session's figures.
    if (f.steps_to_competence < 0 && report.competence >= 0.99f) f.steps_to_competence = step + 1;
    f.missing_readings += report.missing_readings;
    figures.add(sensors, report, sensors.fallen);
    if (reset) figures.body_reset();
    if (step < options.first_window_steps) {
      f.distance_first_window_m += figures.last_progress_m();
      f.falls_first_window += figures.fell_last_step() ? 1 : 0;
    }
    f.episode_resets += reset ? 1 : 0;

    if (paced) {
      scheduled += period;
      const auto now = Clock::now();
      if (now > scheduled) {
        ++f.late_steps;
        if (options.log_late_steps)
          log_late_step(step, f.late_steps, micros(now - scheduled), compute);
        // Never a burst to catch up: the next step starts a period from now.
        if (now - scheduled > period) scheduled = now;
      }
    }
    if (hooks.between_steps) hooks.between_steps(step + 1);
  }
  f.steps = step;
  f.seconds = micros(Clock::now() - start) / 1e6;
  f.end = step >= options.steps ? LoopEnd::kCompleted
          : stop.load() >= 2    ? LoopEnd::kStoppedAtOnce
                                : LoopEnd::kStopped;
  f.final_competence = brain.gate().competence();
  f.final_cpg_weight = brain.gate().cpg_weight();
  f.mean_da = figures.mean_dopamine();
  f.actor_share = figures.actor_share();
  f.peak_firing_rate = figures.peak_firing_fraction();
  f.distance_m = figures.distance_m();
  f.falls = figures.falls();
  f.compute = timing_of(compute_us.samples());
  f.io = timing_of(io_us.samples());
  f.start_jitter = timing_of(jitter_us.samples());
  return f;
}

}  // namespace flocke::robot
