// The training loop: a brain in a world for N control steps, with the scene's logic
// (phototaxis waypoints, wall episodes, ball curriculum), auto-resets and metrics. Server
// jobs and flocke-train call it; it returns the summary, and the brain keeps what it learnt.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/brain.h"
#include "core/step_figures.h"
#include "models/drift_profile.h"
#include "models/gait_analysis.h"
#include "models/mujoco_body.h"

namespace flocke {

enum class SceneKind { kFlat, kWall, kLight, kBall, kHills };
std::string_view scene_name(SceneKind scene);
// Throws Error(kInvalidArgument) naming the known scenes.
SceneKind scene_from_name(std::string_view name);
// The light and wall scenes' tasks. Seeded (the default): lamps lit well off the robot's
// path, and wall trials approached at a seeded angle from a seeded distance, so that a
// blind robot misses the lamps and a fresh one hits the wall. Reference: the reference's
// course, lamps ahead and every wall trial head-on from the start.
enum class Course { kSeeded, kReference };
std::string_view course_name(Course course);
// Throws Error(kInvalidArgument) naming the known courses.
Course course_from_name(std::string_view name);
// The scene's MJCF file, relative to models_directory().
std::string scene_file(SceneKind scene);

class MujocoBody;
// Called after every control step with what the brain saw and commanded (telemetry), and
// whether the step ended the episode (the body, and the brain's episode, were reset; the
// body is then already at its new start).
using StepObserver =
    std::function<void(long step, const Sensors& sensors, const MotorCommand& command,
                       const Brain& brain, const MujocoBody& body, bool episode_reset)>;

struct TrainingConfig {
  SceneKind scene = SceneKind::kFlat;
  long steps = 10000;
  std::uint64_t seed = 1;
  int reset_after_fallen_steps = 500;  // auto-reset after this many consecutive fallen steps
  int stuck_steps = 200;               // slow and tilted this long: reset
  int wall_pause_steps = 50;           // standing still after a wall hit
  int wall_grace_steps = 500;          // hits before this step do not count
  long wall_trial_max_steps = 12000;   // a wall trial this long ends, timed out (60 s)
  // Light and wall scenes: the seeded course or the reference's (drawn from `seed`, the
  // same course for every arm of an experiment).
  Course course = Course::kSeeded;
  // Light scene, reference course: the first lamp's bearing from the robot's heading (rad,
  // > 0 = left). 0 is the reference (3.5 m ahead, 0.5 m left); pi puts it behind the robot.
  float light_first_bearing_rad = 0.0f;
  std::optional<DriftProfile> drift;
  StepObserver observer;      // optional, per step
  bool analyze_gait = false;  // gait metrics over the last gait_window steps
  long gait_window = 8192;
  // Gait metrics over chosen spans of steps [from, to), each at least 64 steps (the
  // paper's Table 6 compares early 1,000-5,000 with late 35,000-49,000).
  std::vector<GaitWindow> gait_windows;
};

// One wall trial: from a start facing the wall to a hit, an avoidance or another reset.
struct WallTrial {
  // kOther: a fall or being stuck; kTimedOut: neither hit nor avoided within
  // TrainingConfig::wall_trial_max_steps (a robot that wandered off).
  enum class Outcome { kHit, kAvoided, kOther, kUnfinished, kTimedOut };
  long steps = 0;
  float closest_m = 4.0f;  // nearest sonar reading of the trial
  // The start's heading off the wall's normal (degrees, > 0 = turned left) and distance
  // from the wall's face along it; 0 and 0.7 m on the reference course.
  float approach_deg = 0.0f;
  float start_m = 0.7f;
  Outcome outcome = Outcome::kUnfinished;
};
std::string_view wall_outcome_name(WallTrial::Outcome outcome);

struct TrainingSummary {
  long steps = 0;
  double distance_m = 0.0;  // net forward travel: the sum of per-step progress along the heading
  int falls = 0;            // transitions into fallen
  long upright_streak = 0;  // longest run of steps not fallen
  float competence = 0.0f;  // at the end
  float cpg_weight = 0.0f;  // at the end
  double mean_da = 0.0;
  float peak_firing_rate = 0.0f;
  double mean_correction = 0.0;
  // The actor's share of the motor command over the whole run, as a robot session's
  // (core/step_figures.h): sum of mean |(1 - w) actor| over sum of mean |u|.
  double actor_share = 0.0;
  int targets_reached = 0;               // light waypoints
  std::vector<long> lamp_reached_steps;  // the step each was reached at
  // Light scene, reference course: the largest |heading| to the lamp after the first 2,000
  // steps (10 s to start walking and turn to it), degrees; < 0 without a light, on the
  // seeded course or in a shorter run.
  double max_light_heading_error_deg = -1.0;
  std::array<int, 4> wall_hits{};      // per quarter of the run
  int wall_avoids = 0;                 // wall trials that turned away without a hit
  std::vector<WallTrial> wall_trials;  // in order; the last may be unfinished
  int tumble_events = 0;
  double min_ball_distance_m = -1.0;  // < 0: no ball; centre of the body to centre of the ball
  long ball_contact_frames = 0;       // control steps with a ball-robot contact (MuJoCo's)
  int ball_contact_episodes = 0;      // runs of such steps
  // The nearest surface gap between the ball and the robot (0 = touched); < 0: never
  // within the ball geom's margin (0.5 m in scenes/ball.xml) or no ball.
  double min_ball_gap_m = -1.0;
  int curriculum_stage = 0;  // ball stage reached (0-based)
  int resets = 0;
  double seconds = 0.0;
  double steps_per_second = 0.0;  // the whole loop
  // The loop's own time in physics (sensor reads, commands, MuJoCo steps) as a rate; not
  // flocke-train --bench's physics-only replay, but close to it.
  double physics_steps_per_second = 0.0;
  std::optional<GaitMetrics> gait;
  std::vector<GaitMetrics> window_gaits;  // one per TrainingConfig::gait_windows
};

// One control step of a scene as three stages around the brain's step, for loops that own
// the step themselves (flocke-robot's sim backend); run_training is these stages in a loop.
// The scene's logic: lamp waypoints, the ball curriculum, wall trials, falls and resets.
class SceneRunner {
 public:
  // `body` (whose world must be the scene's) and `config` must outlive the runner;
  // config.steps sets the quarters of wall_hits.
  SceneRunner(MujocoBody& body, const TrainingConfig& config);
  ~SceneRunner();
  SceneRunner(const SceneRunner&) = delete;
  SceneRunner& operator=(const SceneRunner&) = delete;

  // The body's sensors with the scene's part: the lamp, the ball, the held sonar reading.
  void sense(long step, Sensors& sensors);
  // The command to the body (the stand pose while paused after a wall hit), one physics step.
  void actuate(const MotorCommand& command);
  // What the step led to: metrics, falls, wall trials. True when the body was reset (a
  // fall, stuck, a wall trial's end): the caller then resets the brain's episode.
  bool settle(long step, const Sensors& sensors, const BrainStepReport& report);
  // The summary of the steps settled so far, without what only the brain or the caller's
  // clock knows (competence, cpg_weight, tumble_events, seconds, steps_per_second, gait).
  TrainingSummary summary() const;

 private:
  struct Tasks;
  using Clock = std::chrono::steady_clock;
  MujocoBody& body_;
  const TrainingConfig& config_;
  std::unique_ptr<Tasks> tasks_;
  TrainingSummary summary_;
  MotorCommand stand_{};
  StepFigures figures_;  // the figures every run adds up (core/step_figures.h)
  int fallen_steps_ = 0, stuck_steps_ = 0, pause_steps_ = 0;
  long streak_ = 0;
  Clock::duration physics_time_{};  // reading sensors, applying commands and stepping MuJoCo
};

using TrainingProgress = std::function<void(long step, long steps, const TrainingSummary& so_far)>;

// Runs `brain` in `body` (whose world must be the scene's) for config.steps control steps.
TrainingSummary run_training(Brain& brain, MujocoBody& body, const TrainingConfig& config,
                             const TrainingProgress& progress = {});

}  // namespace flocke
