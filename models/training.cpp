// The training loop and its scene logic (reference sections 6 and 12).
#include "models/training.h"

#include "models/hills_terrain.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/random.h"
#include "core/steering.h"
#include "proto/error.h"

namespace flocke {
namespace {

constexpr float kPi = 3.14159265f;
using Clock = std::chrono::steady_clock;
constexpr long kHeadingSettleSteps = 2000;  // before this, the light's heading error is not scored

// Heading of a point from the body, (angle - yaw) / pi, > 0 = on the left.
float heading_to(const MujocoBody& body, float x, float y) {
  return wrap_angle(std::atan2(y - body.y(), x - body.x()) - body.yaw()) / kPi;
}

// The light task. The reference course: a lamp placed ahead of the robot, reached within
// 2 m, then the next one placed; a lamp the robot has walked more than 4.5 m away from is
// placed again (the same waypoint, from where the robot now is), as the reference's light
// scene does. It is a straight walk: a robot that does not seek the light reaches every
// lamp too. The seeded course: three lamps, each lit when the one before is reached, well
// off the robot's path (3-4 m away, 60-150 degrees to either side of its heading then),
// reached within 1 m; after the third the lamp is dark. A robot walking straight never
// comes within 2.6 m of one.
class LightTask {
 public:
  LightTask(MujocoBody& body, const TrainingConfig& config)
      : body_(body), course_(config.course), random_(config.seed ^ kCourseSeedSalt) {
    lamp_ = body.world().model()->body_mocapid[body.world().id_of(mjOBJ_BODY, "lamp", "body")];
    if (course_ == Course::kReference)
      place_reference(config.light_first_bearing_rad);
    else
      place_seeded();
  }
  // The lamp's part of the sensors; returns true when the lamp was reached this step.
  bool update(Sensors& s) {
    bool reached = false;
    if (!dark()) {
      const float d = distance();
      reached = d < reached_m();
      if (reached) ++next_;
      if (course_ == Course::kReference && (reached || d > kLostM)) place_reference();
      if (course_ == Course::kSeeded && reached) place_seeded();
    }
    s.light_brightness = 0.0f;
    s.light_heading = 0.0f;
    if (!dark()) {
      const float now = distance();
      s.light_brightness = std::min(1.0f, 3.0f / ((0.5f + now) * (0.5f + now)));
      s.light_heading = heading_to(body_, lamp_x_, lamp_y_);
    }
    return reached;
  }
  bool dark() const { return course_ == Course::kSeeded && next_ >= kSeededLamps; }

 private:
  static constexpr std::uint64_t kCourseSeedSalt = 0x11647c0u;  // the course, not the brain
  static constexpr float kLostM = 4.5f;
  static constexpr int kSeededLamps = 3;
  float reached_m() const { return course_ == Course::kReference ? 2.0f : 1.0f; }
  // The current waypoint relative to the robot: 3.5 m ahead in x and a cycling lateral
  // offset, the whole offset turned by `bearing_rad` about the robot.
  void place_reference(float bearing_rad = 0.0f) {
    static constexpr float kOffsets[] = {0.5f, -0.8f, 1.0f, -1.0f, 0.5f, -0.5f, 0.8f, -0.8f};
    const float ahead = 3.5f, side = kOffsets[next_ % 8];
    const float c = std::cos(bearing_rad), s = std::sin(bearing_rad);
    move_lamp(body_.x() + c * ahead - s * side, body_.y() + s * ahead + c * side);
  }
  void place_seeded() {
    if (dark()) return hide();
    const float side = random_.bernoulli(0.5f) ? 1.0f : -1.0f;
    const float bearing = side * random_.uniform(60.0f, 150.0f) * kPi / 180.0f;
    const float range = random_.uniform(3.0f, 4.0f);
    const float angle = body_.yaw() + bearing;
    move_lamp(body_.x() + range * std::cos(angle), body_.y() + range * std::sin(angle));
  }
  void hide() { body_.world().data()->mocap_pos[3 * lamp_ + 2] = -1.0; }  // under the floor
  void move_lamp(float x, float y) {
    lamp_x_ = x;
    lamp_y_ = y;
    double* pos = body_.world().data()->mocap_pos + 3 * lamp_;
    pos[0] = lamp_x_;
    pos[1] = lamp_y_;
  }
  float distance() const { return std::hypot(lamp_x_ - body_.x(), lamp_y_ - body_.y()); }

  MujocoBody& body_;
  Course course_;
  Random random_;
  int lamp_ = 0;
  int next_ = 0;  // index of the current waypoint
  float lamp_x_ = 0.0f, lamp_y_ = 0.0f;
};

// The ball task: a curriculum of five start positions relative to the robot; a stage is
// passed when the robot touches the ball (a MuJoCo contact; the reference passed it within
// 0.5 m, where the ball was moved on before the robot got there), and after 2 s with it the
// ball is placed at the next stage's start; an episode ends when the ball is lost (> 8 m) after
// step 5,000.
class BallTask {
 public:
  explicit BallTask(MujocoBody& body) : body_(body) {
    const mjModel* m = body.world().model();
    const int joint = body.world().id_of(mjOBJ_JOINT, "ball", "joint");
    qpos_ = m->jnt_qposadr[joint];
    dof_ = m->jnt_dofadr[joint];
    geom_ = body.world().id_of(mjOBJ_GEOM, "ball", "geom");
    place();
  }
  // After the physics step: the ball's contacts with the robot as MuJoCo has them. A
  // contact frame is a control step with an active ball-robot contact; an episode is a run
  // of them, a gap under 0.1 s (a foot flickering on the ball) not ending it; the gap is the
  // nearest surface distance MuJoCo reports within the ball's margin.
  void observe_contacts(TrainingSummary& summary) {
    const MujocoBody::Proximity p = body_.proximity_to(geom_);
    if (p.touching) {
      touched_ = true;
      ++summary.ball_contact_frames;
      if (steps_apart_ >= kEpisodeGapSteps) ++summary.ball_contact_episodes;
      steps_apart_ = 0;
    } else if (steps_apart_ < kEpisodeGapSteps) {
      ++steps_apart_;
    }
    if (std::isfinite(p.nearest_gap_m) &&
        (summary.min_ball_gap_m < 0.0 || p.nearest_gap_m < summary.min_ball_gap_m))
      summary.min_ball_gap_m = std::max(0.0, p.nearest_gap_m);
  }
  void update(Sensors& s, long step, TrainingSummary& summary) {
    const float d = distance();
    if (summary.min_ball_distance_m < 0.0 || d < summary.min_ball_distance_m)
      summary.min_ball_distance_m = d;
    if (touched_ && linger_ < 0) linger_ = kLingerSteps;  // touched: stay with the ball a while
    if (linger_ > 0 && --linger_ == 0) {
      linger_ = -1;  // then the next, harder start (the last stage repeats)
      if (stage_ < 4) ++stage_;
      place();
    } else if (step > 5000 && d > 8.0f) {
      body_.reset();  // lost the ball: the episode starts again at this stage
      place();
      ++summary.resets;
    }
    summary.curriculum_stage = std::max(summary.curriculum_stage, stage_);
    s.ball_visible = true;
    s.ball_distance_m = distance();
    s.ball_heading = heading_to(body_, ball_x(), ball_y());
  }

 private:
  void place() {
    static constexpr float kStages[5][2] = {
        {1.5f, 0.0f}, {2.0f, 0.5f}, {2.5f, 1.0f}, {3.0f, 1.5f}, {3.0f, 2.0f}};
    mjData* d = body_.world().data();
    d->qpos[qpos_] = body_.x() + kStages[stage_][0];
    d->qpos[qpos_ + 1] = body_.y() + kStages[stage_][1];
    d->qpos[qpos_ + 2] = 0.1;
    d->qpos[qpos_ + 3] = 1.0;
    d->qpos[qpos_ + 4] = d->qpos[qpos_ + 5] = d->qpos[qpos_ + 6] = 0.0;
    for (int i = 0; i < 6; ++i) d->qvel[dof_ + i] = 0.0;
    mj_forward(body_.world().model(), d);
    touched_ = false;
    linger_ = -1;  // a ball lost while lingering: the new one must be touched too
  }
  float ball_x() const { return static_cast<float>(body_.world().data()->qpos[qpos_]); }
  float ball_y() const { return static_cast<float>(body_.world().data()->qpos[qpos_ + 1]); }
  float distance() const { return std::hypot(ball_x() - body_.x(), ball_y() - body_.y()); }

  MujocoBody& body_;
  static constexpr int kLingerSteps = 400;  // 2 s at the ball before the next stage
  int qpos_ = 0, dof_ = 0, geom_ = 0, stage_ = 0;
  static constexpr int kEpisodeGapSteps = 20;  // 0.1 s without contact ends an episode
  int steps_apart_ = kEpisodeGapSteps;         // control steps since the last contact
  bool touched_ = false;                       // this stage's ball was touched: the stage is passed
  int linger_ = -1;                            // steps left at a reached ball, -1 while approaching
};

// The wall task: trials from the start, facing the wall. A trial ends with a hit (the sonar
// under 10 cm, or any part of the robot touching the wall), with the wall avoided (having
// come within 50 cm, the sonar sees nothing nearer than 0.8 m for 100 steps), or timed out.
class WallTask {
 public:
  using Outcome = WallTrial::Outcome;

  WallTask(MujocoBody& body, const TrainingConfig& config)
      : body_(body),
        wall_(body.world().id_of(mjOBJ_GEOM, "wall", "geom")),
        course_(config.course),
        random_(config.seed ^ kCourseSeedSalt) {
    if (course_ == Course::kSeeded) start_trial();
  }

  // The body at the next trial's start: the reference's, facing the wall head-on from the
  // origin; or seeded, aimed at a point of the wall's face (within 0.5 m of its middle) at
  // an angle of up to 35 degrees off its normal, from 0.5-0.9 m away along that line. A
  // glancing approach sees the wall late and along a slant, and the fixed-side turn reflex
  // turns the robot into the wall on one side: the head-on brake no longer saves a naive
  // robot every time.
  void start_trial() {
    if (course_ == Course::kReference) return body_.reset();
    const mjModel* m = body_.world().model();
    const double face_x = m->geom_pos[3 * wall_] - m->geom_size[3 * wall_];
    const float angle = random_.uniform(-kMaxApproachRad, kMaxApproachRad);
    const float aim_y = random_.uniform(-0.5f, 0.5f);
    const float range = random_.uniform(0.5f, 0.9f);
    body_.reset(static_cast<float>(face_x) - range * std::cos(angle),
                aim_y - range * std::sin(angle), angle);
    trial_.approach_deg = angle * 180.0f / kPi;
    trial_.start_m = range;
  }

  // The sonar's hysteresis (reference wall scene): a reading under 2 m is held for 50 steps
  // after the echo is lost, so a robot turning away does not forget the wall at once.
  void hold_range(Sensors& s) {
    if (obstacle_within(s.range_m, kHoldBelowM)) {
      held_range_m_ = s.range_m;
      hold_steps_ = kHoldSteps;
    } else if (hold_steps_ > 0) {
      --hold_steps_;
      s.range_m = held_range_m_;
    }
  }

  // How this step ends the trial (a hit or the wall avoided), if it does.
  std::optional<Outcome> update(const Sensors& s, long step, int grace_steps, long max_steps) {
    ++trial_.steps;
    if (obstacle_within(s.range_m, trial_.closest_m)) trial_.closest_m = s.range_m;
    if (step > grace_steps && (s.range_m < kHitRangeM || body_.touches(wall_))) {
      return Outcome::kHit;
    }
    // Came close: within 50 cm, and nearer than it started (a start 0.5 m from the wall is
    // no approach yet).
    if (trial_.steps == 1) first_range_m_ = s.range_m;
    if (obstacle_within(s.range_m, std::min(kCloseRangeM, first_range_m_ - kApproachM)))
      came_close_ = true;
    clear_steps_ = came_close_ && !obstacle_within(s.range_m, kClearRangeM) ? clear_steps_ + 1 : 0;
    if (clear_steps_ >= kClearSteps) return Outcome::kAvoided;
    if (trial_.steps >= max_steps) return Outcome::kTimedOut;
    return std::nullopt;
  }
  // Ends the trial with `outcome` and starts the next.
  WallTrial restart(WallTrial::Outcome outcome) {
    WallTrial ended = trial_;
    ended.outcome = outcome;
    trial_ = WallTrial{};
    start_trial();
    came_close_ = false;
    clear_steps_ = 0;
    hold_steps_ = 0;
    return ended;
  }
  const WallTrial& current() const { return trial_; }

 private:
  static constexpr float kHitRangeM = 0.10f;
  // Near enough that the approach was the trial's: where the learnt turn acts (a trained
  // brain turns away before the reflex's 30 cm; at 0.30 its trials never ended).
  static constexpr float kCloseRangeM = 0.50f;
  static constexpr float kApproachM = 0.10f;
  static constexpr float kClearRangeM = 0.80f;
  static constexpr int kClearSteps = 100;
  static constexpr float kHoldBelowM = 2.0f;
  static constexpr int kHoldSteps = 50;
  static constexpr std::uint64_t kCourseSeedSalt = 0x3a11u;  // the course, not the brain
  static constexpr float kMaxApproachRad = 35.0f * kPi / 180.0f;
  MujocoBody& body_;
  int wall_ = 0;
  Course course_;
  Random random_;
  WallTrial trial_;
  bool came_close_ = false;
  float first_range_m_ = kRangeMaxM;  // the sonar at the trial's first step
  int clear_steps_ = 0;
  float held_range_m_ = kRangeMaxM;
  int hold_steps_ = 0;
};

}  // namespace

std::string_view wall_outcome_name(WallTrial::Outcome outcome) {
  switch (outcome) {
    case WallTrial::Outcome::kHit: return "hit";
    case WallTrial::Outcome::kAvoided: return "avoided";
    case WallTrial::Outcome::kOther: return "other";
    case WallTrial::Outcome::kTimedOut: return "timed-out";
    case WallTrial::Outcome::kUnfinished: return "unfinished";
  }
  return "?";
}

std::string_view scene_name(SceneKind scene) {
  switch (scene) {
    case SceneKind::kFlat: return "flat";
    case SceneKind::kWall: return "wall";
    case SceneKind::kLight: return "light";
    case SceneKind::kBall: return "ball";
    case SceneKind::kHills: return "hills";
  }
  return "?";
}

SceneKind scene_from_name(std::string_view name) {
  if (name == "flat") return SceneKind::kFlat;
  if (name == "wall") return SceneKind::kWall;
  if (name == "light") return SceneKind::kLight;
  if (name == "ball") return SceneKind::kBall;
  if (name == "hills") return SceneKind::kHills;
  throw Error(ErrorKind::kInvalidArgument,
              "unknown scene '" + std::string(name) + "' (known: flat, wall, light, ball, hills)");
}

std::string_view course_name(Course course) {
  return course == Course::kReference ? "reference" : "seeded";
}

Course course_from_name(std::string_view name) {
  if (name == "seeded") return Course::kSeeded;
  if (name == "reference") return Course::kReference;
  throw Error(ErrorKind::kInvalidArgument,
              "unknown course '" + std::string(name) + "' (known: seeded, reference)");
}

std::string scene_file(SceneKind scene) {
  return "scenes/" + std::string(scene_name(scene)) + ".xml";
}

struct SceneRunner::Tasks {
  std::optional<LightTask> light;
  std::optional<BallTask> ball;
  std::optional<WallTask> wall;
};

SceneRunner::SceneRunner(MujocoBody& body, const TrainingConfig& config)
    : body_(body), config_(config), tasks_(std::make_unique<Tasks>()) {
  if (config.drift) body.set_drift(*config.drift, config.seed);
  if (config.scene == SceneKind::kLight) tasks_->light.emplace(body, config);
  if (config.scene == SceneKind::kWall) tasks_->wall.emplace(body, config);
  if (config.scene == SceneKind::kBall) tasks_->ball.emplace(body);
  if (config.scene == SceneKind::kHills) {
    // Each seed its own hills; the body starts again on the drawn ground.
    const int geom = body.terrain_geom();
    if (geom < 0)
      throw Error(ErrorKind::kInvalidArgument,
                  scene_file(config.scene) + ": the hills scene has no heightfield");
    draw_hills(body.world().model(), body.world().model()->geom_dataid[geom], config.seed);
    body.reset();
  }
}

SceneRunner::~SceneRunner() = default;

void SceneRunner::sense(long step, Sensors& sensors) {
  const auto read_start = Clock::now();
  body_.read(sensors);
  physics_time_ += Clock::now() - read_start;
  auto& light = tasks_->light;
  if (light && light->update(sensors)) {
    ++summary_.targets_reached;
    summary_.lamp_reached_steps.push_back(step);
  }
  // Scored on the reference course only: the seeded one lights every lamp far to one side.
  if (light && config_.course == Course::kReference && step >= kHeadingSettleSteps) {
    summary_.max_light_heading_error_deg =
        std::max(summary_.max_light_heading_error_deg, 180.0 * std::abs(sensors.light_heading));
  }
  if (tasks_->ball) tasks_->ball->update(sensors, step, summary_);
  if (tasks_->wall) tasks_->wall->hold_range(sensors);
}

void SceneRunner::actuate(const MotorCommand& command) {
  const auto apply_start = Clock::now();
  body_.apply(pause_steps_ > 0 ? stand_ : command);
  body_.step();
  physics_time_ += Clock::now() - apply_start;
  if (pause_steps_ > 0) --pause_steps_;
}

bool SceneRunner::settle(long step, const Sensors& sensors, const BrainStepReport& report) {
  const bool fallen = body_.fallen();
  figures_.add(sensors, report, fallen);
  if (tasks_->ball) tasks_->ball->observe_contacts(summary_);

  streak_ = fallen ? 0 : streak_ + 1;
  summary_.upright_streak = std::max(summary_.upright_streak, streak_);
  fallen_steps_ = fallen ? fallen_steps_ + 1 : 0;
  const bool slow_and_tilted =
      std::abs(sensors.forward_progress_m) < 0.005f * sensors.dt_s && sensors.upright < 0.7f;
  stuck_steps_ = slow_and_tilted ? stuck_steps_ + 1 : 0;

  bool reset =
      fallen_steps_ >= config_.reset_after_fallen_steps || stuck_steps_ >= config_.stuck_steps;
  if (auto& wall = tasks_->wall) {
    const auto outcome =
        wall->update(sensors, step, config_.wall_grace_steps, config_.wall_trial_max_steps);
    if (outcome == WallTrial::Outcome::kHit) {
      ++summary_.wall_hits[std::min(3L, 4 * step / std::max(1L, config_.steps))];
      pause_steps_ = config_.wall_pause_steps;
    }
    if (outcome == WallTrial::Outcome::kAvoided) ++summary_.wall_avoids;
    reset = reset || outcome.has_value();
    if (reset) {
      // The next trial starts again facing the wall (never against it).
      summary_.wall_trials.push_back(wall->restart(outcome.value_or(WallTrial::Outcome::kOther)));
    }
  } else if (reset) {
    // Where it is, except off the hills' edge (nothing to stand on): back to the start.
    const int hills = body_.terrain_geom();
    if (hills >= 0 && !on_heightfield(body_.world().model(), hills, body_.x(), body_.y(), 2.0))
      body_.reset();
    else
      body_.reset(body_.x(), body_.y(), body_.yaw());
  }
  if (reset) {
    ++summary_.resets;
    fallen_steps_ = stuck_steps_ = 0;
    figures_.body_reset();
  }
  summary_.steps = step + 1;
  return reset;
}

TrainingSummary SceneRunner::summary() const {
  TrainingSummary s = summary_;
  const double steps = static_cast<double>(s.steps);
  s.mean_da = figures_.mean_dopamine();
  s.mean_correction = figures_.mean_correction();
  s.actor_share = figures_.actor_share();
  s.peak_firing_rate = figures_.peak_firing_fraction();
  s.distance_m = figures_.distance_m();
  s.falls = figures_.falls();
  const double physics_s = std::chrono::duration<double>(physics_time_).count();
  s.physics_steps_per_second = physics_s > 0.0 ? steps / physics_s : 0.0;
  const auto& wall = tasks_->wall;
  if (wall && wall->current().steps > 0) s.wall_trials.push_back(wall->current());
  return s;
}

TrainingSummary run_training(Brain& brain, MujocoBody& body, const TrainingConfig& config,
                             const TrainingProgress& progress) {
  SceneRunner scene(body, config);
  Sensors sensors;
  MotorCommand command;
  const int tumbles_before = brain.run_and_tumble().tumble_count();
  const long report_every = std::max(1L, config.steps / 100);
  std::vector<JointArray> gait_trace;
  if (config.analyze_gait)
    gait_trace.reserve(static_cast<std::size_t>(std::min(config.steps, config.gait_window)));
  std::vector<std::vector<JointArray>> window_traces(config.gait_windows.size());
  for (std::size_t w = 0; w < window_traces.size(); ++w) {
    const GaitWindow& span = config.gait_windows[w];
    window_traces[w].reserve(static_cast<std::size_t>(std::max(0L, span.to_step - span.from_step)));
  }
  const auto start = Clock::now();
  for (long step = 0; step < config.steps; ++step) {
    scene.sense(step, sensors);
    brain.step(sensors, command);
    scene.actuate(command);
    if (config.analyze_gait && step >= config.steps - config.gait_window)
      gait_trace.push_back(sensors.joint_angle_rad);
    for (std::size_t w = 0; w < window_traces.size(); ++w) {
      const GaitWindow& span = config.gait_windows[w];
      if (step >= span.from_step && step < span.to_step)
        window_traces[w].push_back(sensors.joint_angle_rad);
    }
    const bool reset = scene.settle(step, sensors, brain.report());
    if (reset) brain.reset_episode();
    if (config.observer) config.observer(step, sensors, command, brain, body, reset);
    if (progress && (step + 1) % report_every == 0)
      progress(step + 1, config.steps, scene.summary());
  }

  TrainingSummary summary = scene.summary();
  summary.steps = config.steps;
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  summary.steps_per_second = summary.seconds > 0.0 ? config.steps / summary.seconds : 0.0;
  summary.competence = brain.gate().competence();
  summary.cpg_weight = brain.gate().cpg_weight();
  summary.tumble_events = brain.run_and_tumble().tumble_count() - tumbles_before;
  if (config.analyze_gait) summary.gait = analyze_gait(gait_trace, sensors.dt_s);
  for (const auto& trace : window_traces)
    summary.window_gaits.push_back(analyze_gait(trace, sensors.dt_s));
  return summary;
}

}  // namespace flocke
