// The robot's control loop: read the body, step the brain, write the command, settle, and
// record the step as a telemetry frame, at a fixed rate (or as fast as possible), until
// the steps are done or a stop is asked. It measures its own timing: per-step compute time
// and the start jitter; a step that overruns its period is counted and logged, never
// skipped. The figures of the session (the A/B table's rows) are gathered as it runs.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "client/robot/robot_backend.h"
#include "proto/frame.pb.h"

namespace flocke::robot {

// How a loop ends: every step done, a stop asked (the body goes to its stand pose and the
// brain is pushed), or an immediate stop (a second SIGINT: nothing more is done).
enum class LoopEnd { kCompleted, kStopped, kStoppedAtOnce };

// 0 = run on, 1 = stop after this step, 2 = stop at once. Signal handlers and the remote
// stop set it; the loop reads it every step.
using StopFlag = std::atomic<int>;

inline constexpr double kMinRateHz = 0.1;

struct LoopOptions {
  long steps = 3000;
  double rate_hz = 50.0;           // control steps per wall-clock second; 0 = as fast as possible
  long first_window_steps = 2000;  // the "first 2,000 steps" rows of the A/B table
  bool log_late_steps = true;      // on standard error (counted either way)
};

struct LoopHooks {
  // Every step's frame, in order from sequence 0 (the session stream or offline spool).
  std::function<void(const proto::Frame&)> on_frame;
  // Whether the frames should carry the network's spikes (somebody watches the session).
  std::function<bool()> spikes_wanted;
  // Between steps, after `step` steps: autosave checks and progress (cheap, not per step's
  // deadline critical).
  std::function<void(long steps_done)> between_steps;
};

// Percentiles of a per-step duration, microseconds.
struct TimingFigures {
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0, mean_us = 0.0;
};

struct SessionFigures {
  long steps = 0;
  double seconds = 0.0;
  LoopEnd end = LoopEnd::kCompleted;
  float initial_competence = 0.0f;  // the gate before the first step
  float initial_cpg_weight = 0.0f;
  long steps_to_competence = -1;  // first step count with competence >= 0.99 (0: from the start)
  float final_competence = 0.0f;
  float final_cpg_weight = 0.0f;
  float peak_firing_rate = 0.0f;
  double mean_da = 0.0;
  double distance_m = 0.0;  // summed forward progress (0 where the body cannot measure it)
  int falls = 0;
  double distance_first_window_m = 0.0;
  int falls_first_window = 0;
  double actor_share = 0.0;  // sum |(1 - w) actor| / sum |u| over the session
  int episode_resets = 0;
  int missing_readings = 0;  // sensor readings the brain's guard replaced
  // Compute: brain step and frame (the robot's own work); io: the backend's read, write
  // and settle (I2C on the Pi, the physics in simulation).
  TimingFigures compute, io;
  TimingFigures start_jitter;  // |actual - scheduled start| of each step, rate > 0
  long late_steps = 0;         // steps that ended after their period
};

// Runs `brain` on `backend`. The brain's session bookkeeping (begin/end_session) is the
// caller's. Allocates its timing buffers once, before the first step (bounded: a long
// session's timing figures come from an even thinning of its steps).
SessionFigures run_control_loop(Brain& brain, RobotBackend& backend, const LoopOptions& options,
                                const LoopHooks& hooks, StopFlag& stop);

}  // namespace flocke::robot
