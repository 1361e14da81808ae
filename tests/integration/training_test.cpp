// The training loop in reduced form: a fresh brain on the Freenove in each scene, several
// seeds. (The full seed experiments are in the closing notes; these keep the mechanisms.)
#include "models/training.h"

#include "core/ablation.h"
#include "models/brain_defaults.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string_view>
#include <vector>

namespace flocke {
namespace {

struct TrainingRun {
  TrainingSummary summary;
  float final_x = 0.0f;
  float max_abs_yaw_rad = 0.0f;
  float learnt_turn_at_25cm = 0.0f;  // the avoidance microzone's turn, probed at the end
  float learnt_turn_at_70cm = 0.0f;
  float first_light_heading = 0.0f;  // light scene: heading of the lamp at the first and last step
  float last_light_heading = 0.0f;
  float max_light_brightness_rise = 0.0f;  // largest one-step brightening (a lamp placed nearer)
  float last_light_brightness = 0.0f;
  // Seeded light course: the lamp's heading and brightness when each was lit (the first
  // step, and each step the brightness fell by more than half: a lamp reached at 1 m, then
  // the next one lit 3-4 m away).
  std::vector<std::pair<float, float>> lamps_lit;
  int longest_held_range_steps = 0;  // most consecutive steps with one unchanged range < 2 m
  int holds_then_clear = 0;          // such runs of 50 steps followed by nothing in range
  float lowest_ground_m = 0.0f;      // the ground under the body along its path (hills)
  float highest_ground_m = 0.0f;
};

// What to train: a fresh brain of the body's default preset in one scene.
struct Setup {
  SceneKind scene = SceneKind::kFlat;
  long steps = 1000;
  std::uint64_t seed = 1;
  bool go2 = false;  // the Go2 stand-in instead of the Freenove
  CpgKind cpg = CpgKind::kSine;
  std::optional<DriftProfile> drift{};
  float light_first_bearing_rad = 0.0f;
  std::vector<std::string_view> without{};  // mechanisms switched off (core/ablation.h)
  bool gait = false;  // gait analysis of the run's last 8,192 steps (or all of a shorter run)
  // The light and wall scenes' course; these tests were written on the reference's.
  Course course = Course::kReference;
};

TrainingRun train(const Setup& setup) {
  const BodyDescription d = setup.go2 ? go2_description() : freenove_description();
  MujocoBody body(
      World::load(models_directory() / d.file, models_directory() / scene_file(setup.scene)), d);
  BrainConfig config =
      default_brain_config(d, {.preset = "", .seed = setup.seed, .cpg = setup.cpg});
  for (std::string_view mechanism : setup.without) disable_mechanism(config, mechanism);
  Brain brain(config);
  TrainingConfig training;
  training.scene = setup.scene;
  training.steps = setup.steps;
  training.seed = setup.seed;
  training.drift = setup.drift;
  training.light_first_bearing_rad = setup.light_first_bearing_rad;
  training.course = setup.course;
  training.analyze_gait = setup.gait;
  training.gait_window = std::min(setup.steps, training.gait_window);
  TrainingRun run;
  float previous_brightness = 0.0f, previous_range = -1.0f;
  int same_range_steps = 0;
  training.observer = [&run, &previous_brightness, &previous_range, &same_range_steps](
                          long step, const Sensors& s, const MotorCommand&, const Brain&,
                          const MujocoBody& b, bool) {
    run.max_abs_yaw_rad = std::max(run.max_abs_yaw_rad, std::abs(b.yaw()));
    const float ground_m = b.ground_z(b.x(), b.y());
    run.lowest_ground_m = std::min(run.lowest_ground_m, ground_m);
    run.highest_ground_m = std::max(run.highest_ground_m, ground_m);
    if (step == 0) run.first_light_heading = s.light_heading;
    if (step == 0 || (previous_brightness - s.light_brightness > 0.5f && s.light_brightness > 0.0f))
      run.lamps_lit.emplace_back(s.light_heading, s.light_brightness);
    if (step > 0)
      run.max_light_brightness_rise =
          std::max(run.max_light_brightness_rise, s.light_brightness - previous_brightness);
    previous_brightness = s.light_brightness;
    // The gait sways the sonar, so equal readings in a row are the scene's hold.
    if (s.range_m < 2.0f && s.range_m == previous_range) {
      ++same_range_steps;
    } else {
      run.longest_held_range_steps = std::max(run.longest_held_range_steps, same_range_steps);
      if (same_range_steps == 50 && s.range_m >= kRangeMaxM) ++run.holds_then_clear;
      same_range_steps = 0;
    }
    previous_range = s.range_m;
    run.last_light_heading = s.light_heading;
    run.last_light_brightness = s.light_brightness;
  };
  run.summary = run_training(brain, body, training);
  run.final_x = body.x();
  AvoidanceMicrozone probe = brain.avoidance();
  run.learnt_turn_at_25cm = probe.update(0.25f, 0.0f);
  probe = brain.avoidance();
  run.learnt_turn_at_70cm = probe.update(0.70f, 0.0f);
  return run;
}

TEST(Training, FreenoveWalksForwardOnFlatGroundWithoutFalling) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kFlat, 4000, seed});
    EXPECT_EQ(run.summary.falls, 0) << seed;
    EXPECT_EQ(run.summary.upright_streak, 4000) << seed;
    EXPECT_GT(run.summary.distance_m, 0.05) << seed;
    EXPECT_GT(run.final_x, 0.05f) << seed;
    EXPECT_GT(run.summary.competence, 0.9f) << seed;  // the gate handed over
  }
}

// The Mogli oscillator walks in MuJoCo with a trot: left and right hips in anti-phase,
// diagonal hips in phase.
TEST(Training, MogliOscillatorTrotsOnFlatGroundWithoutFalling) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({.scene = SceneKind::kFlat,
                                   .steps = 8000,
                                   .seed = seed,
                                   .cpg = CpgKind::kMogli,
                                   .gait = true});
    EXPECT_EQ(run.summary.falls, 0) << seed;
    EXPECT_GT(run.summary.distance_m, 0.0) << seed;
    ASSERT_TRUE(run.summary.gait.has_value()) << seed;
    EXPECT_LE(run.summary.gait->lr_correlation, -0.5) << seed;
    EXPECT_GE(run.summary.gait->diagonal_correlation, 0.5) << seed;
  }
}

TEST(Training, AtTheWallTheReflexTurnsTheRobotAndTeachesTheAvoidanceMicrozone) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kWall, 5000, seed});
    EXPECT_GT(run.max_abs_yaw_rad, 0.5f) << seed;       // turned away from the wall (> 29 degrees)
    EXPECT_GT(run.learnt_turn_at_25cm, 0.05f) << seed;  // learnt where the reflex turned
    EXPECT_LT(run.learnt_turn_at_70cm, 0.01f) << seed;  // not where no reflex followed
    EXPECT_GT(run.summary.mean_correction, 0.0003) << seed;  // the cerebellum corrects
    EXPECT_LT(run.summary.cpg_weight, 0.9f) << seed;
  }
}

// The first head-on trial ends in a hit: the reflex alone brakes and turns too late. What it
// taught the avoidance microzone turns the robot earlier in the next trials: the second is
// avoided, and each comes less near the wall than the one before.
TEST(Training, AfterAHitTheLearntTurnKeepsTheRobotFurtherAwayTrialByTrial) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kWall, 20000, seed});
    const auto& trials = run.summary.wall_trials;
    ASSERT_GE(trials.size(), 3u) << seed;
    EXPECT_EQ(trials[0].outcome, WallTrial::Outcome::kHit) << seed;
    EXPECT_EQ(trials[1].outcome, WallTrial::Outcome::kAvoided) << seed;
    EXPECT_GT(trials[1].closest_m, trials[0].closest_m + 0.02f) << seed;
    EXPECT_GT(trials[2].closest_m, trials[1].closest_m + 0.01f) << seed;
  }
}

// The control arm: with the innate reflex alone the robot brakes and turns too late and
// slides into the wall in its first trial, and in the next: it learns nothing.
TEST(Training, WithoutAvoidanceLearningEveryWallTrialEndsInAHit) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({.scene = SceneKind::kWall,
                                   .steps = 20000,
                                   .seed = seed,
                                   .without = {"avoidance-learning"}});
    ASSERT_GE(run.summary.wall_trials.size(), 3u) << seed;
    for (int t = 0; t < 2; ++t)
      EXPECT_EQ(run.summary.wall_trials[t].outcome, WallTrial::Outcome::kHit) << seed << " " << t;
  }
}

// The seeded course: every trial starts facing the wall from its own angle (up to 35
// degrees off the normal) and distance (0.5-0.9 m), the same for every arm of a seed.
TEST(Training, SeededWallTrialsStartAtTheirOwnAnglesAndDistances) {
  const TrainingRun run = train({.scene = SceneKind::kWall,
                                 .steps = 20000,
                                 .seed = 4,
                                 .without = {"avoidance-learning"},
                                 .course = Course::kSeeded});
  const TrainingRun other_arm =
      train({.scene = SceneKind::kWall, .steps = 20000, .seed = 4, .course = Course::kSeeded});
  const auto& trials = run.summary.wall_trials;
  ASSERT_GE(trials.size(), 3u);
  float lowest_deg = 90.0f, highest_deg = -90.0f;
  for (std::size_t t = 0; t < trials.size(); ++t) {
    EXPECT_LE(std::abs(trials[t].approach_deg), 35.0f) << t;
    EXPECT_GE(trials[t].start_m, 0.5f) << t;
    EXPECT_LE(trials[t].start_m, 0.9f) << t;
    lowest_deg = std::min(lowest_deg, trials[t].approach_deg);
    highest_deg = std::max(highest_deg, trials[t].approach_deg);
    if (t < other_arm.summary.wall_trials.size()) {
      EXPECT_EQ(trials[t].approach_deg, other_arm.summary.wall_trials[t].approach_deg) << t;
    }
  }
  EXPECT_GT(highest_deg - lowest_deg, 10.0f);  // not one angle again and again
}

// Hits in each third of a run's finished wall trials.
std::array<int, 3> hits_per_third(const std::vector<WallTrial>& all) {
  std::vector<WallTrial> trials;
  for (const auto& t : all)
    if (t.outcome != WallTrial::Outcome::kUnfinished) trials.push_back(t);
  std::array<int, 3> hits{};
  const std::size_t n = trials.size();
  for (std::size_t third = 0; third < 3; ++third)
    for (std::size_t t = third * n / 3; t < (third + 1) * n / 3; ++t)
      hits[third] += trials[t].outcome == WallTrial::Outcome::kHit;
  return hits;
}

// The seeded trials in reduced form (3 seeds; the closing note has 10): a fresh brain hits
// the wall in its first trials and learns to turn away; the reflex alone, on the same
// trials, hits nearly every time to the end.
TEST(Training, OnSeededWallTrialsAFreshBrainHitsEarlyAndLearnsWhereTheReflexAloneDoesNot) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const flocke::Setup learning{
        .scene = SceneKind::kWall, .steps = 100000, .seed = seed, .course = Course::kSeeded};
    flocke::Setup reflex_only = learning;
    reflex_only.without = {"avoidance-learning"};
    const auto learnt = hits_per_third(train(learning).summary.wall_trials);
    const auto innate = hits_per_third(train(reflex_only).summary.wall_trials);
    EXPECT_GE(learnt[0], 1) << seed;
    EXPECT_LT(learnt[2], learnt[0]) << seed;
    EXPECT_GE(innate[2], innate[0]) << seed;  // no better at the end
    EXPECT_GE(innate[2], 3) << seed;
    EXPECT_LT(learnt[0] + learnt[1] + learnt[2], (innate[0] + innate[1] + innate[2]) / 3) << seed;
  }
}

// When the robot has turned away and the echo is lost, the sonar keeps its last reading
// for 50 steps (the reference's hysteresis), then reports nothing in range.
TEST(Training, TheWallSonarHoldsItsLastEchoForFiftySteps) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kWall, 14000, seed});  // past the first turn away
    EXPECT_EQ(run.longest_held_range_steps, 50) << seed;
    EXPECT_GE(run.holds_then_clear, 1) << seed;
  }
}

// A matured gait under a fallen gate's 90 % CPG weight used to topple the robot again
// after every reset; the gait now starts small again and the robot walks on.
TEST(Training, AfterAFallTheRobotIsResetAndWalksOnWithoutFallingAgain) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const BodyDescription d = freenove_description();
    MujocoBody body(
        World::load(models_directory() / d.file, models_directory() / scene_file(SceneKind::kFlat)),
        d);
    const BrainConfig config =
        default_brain_config(d, {.preset = "", .seed = seed, .cpg = CpgKind::kSine});
    Brain brain(config);
    TrainingConfig training;
    training.steps = 6000;  // the gait has matured and the gate handed over
    ASSERT_EQ(run_training(brain, body, training).falls, 0) << seed;

    // Lay it on its side: rotate the free joint's quaternion 90 degrees about x.
    const mjModel* m = body.world().model();
    const int base = body.world().id_of(mjOBJ_BODY, d.base_body, "body");
    double* root = body.world().data()->qpos + m->jnt_qposadr[m->body_jntadr[base]];
    root[2] = 0.06;
    root[3] = std::cos(0.25 * M_PI);
    root[4] = std::sin(0.25 * M_PI);
    root[5] = root[6] = 0.0;
    mj_forward(m, body.world().data());

    training.steps = 4000;
    const TrainingSummary after = run_training(brain, body, training);
    EXPECT_EQ(after.falls, 1) << seed;  // the one we caused
    EXPECT_GE(after.resets, 1) << seed;
    EXPECT_GT(after.upright_streak, 3000) << seed;  // standing and walking since the reset
  }
}

TEST(Training, BothBodiesWalkUpAndDownTheHillsWithoutFalling) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun freenove = train({SceneKind::kHills, 12000, seed});
    EXPECT_EQ(freenove.summary.falls, 0) << seed;
    EXPECT_GT(freenove.summary.distance_m, 1.5) << seed;
    EXPECT_GT(freenove.highest_ground_m - freenove.lowest_ground_m, 0.02f) << seed;
    const TrainingRun go2 =
        train({.scene = SceneKind::kHills, .steps = 12000, .seed = seed, .go2 = true});
    EXPECT_EQ(go2.summary.falls, 0) << seed;
    EXPECT_GT(go2.summary.distance_m, 6.0) << seed;
    EXPECT_GT(go2.highest_ground_m - go2.lowest_ground_m, 0.06f) << seed;
  }
}

// Beyond the heightfield there is nothing to stand on: a body that falls off its edge starts
// again at the origin, not forever where it fell.
TEST(Training, ABodyOffTheHillsEdgeStartsAgainAtTheOrigin) {
  const BodyDescription d = freenove_description();
  MujocoBody body(
      World::load(models_directory() / d.file, models_directory() / scene_file(SceneKind::kHills)),
      d);
  TrainingConfig config;
  config.scene = SceneKind::kHills;
  config.steps = 2000;
  SceneRunner scene(body, config);
  body.reset(61.0f, 0.0f, 0.0f);  // just past the edge at 60 m
  Sensors sensors;
  MotorCommand stand;
  bool reset = false;
  for (long step = 0; step < 1000 && !reset; ++step) {
    scene.sense(step, sensors);
    scene.actuate(stand);
    reset = scene.settle(step, sensors, BrainStepReport{});
  }
  ASSERT_TRUE(reset);
  EXPECT_LT(std::hypot(body.x(), body.y()), 0.1f);
  EXPECT_FALSE(body.fallen());
}

TEST(Training, FreenoveReachesTheFirstBallAndMovesOnInTheCurriculum) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kBall, 12000, seed});  // the ball starts 1.5 m ahead
    EXPECT_LT(run.summary.min_ball_distance_m, 0.5) << seed;
    EXPECT_GE(run.summary.curriculum_stage, 1) << seed;  // passed by touching the ball
    EXPECT_GE(run.summary.ball_contact_episodes, 1) << seed;
    EXPECT_GE(run.summary.ball_contact_frames, run.summary.ball_contact_episodes) << seed;
    EXPECT_EQ(run.summary.min_ball_gap_m, 0.0) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
  }
}

// The control arm of the ball: without the VOR the robot does not turn to the ball, which
// the curriculum places further and further off its path; it touches it far less often.
TEST(Training, TheVorTurnsTheRobotToTheBallsItTouches) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kBall, 40000, seed});
    const TrainingRun no_vor =
        train({.scene = SceneKind::kBall, .steps = 40000, .seed = seed, .without = {"vor"}});
    EXPECT_GT(run.summary.ball_contact_frames, 2 * no_vor.summary.ball_contact_frames + 10) << seed;
    EXPECT_GT(run.summary.curriculum_stage, no_vor.summary.curriculum_stage) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
  }
}

TEST(Training, Go2ReachesTheFirstBallAndMovesOnInTheCurriculum) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run =
        train({.scene = SceneKind::kBall, .steps = 8000, .seed = seed, .go2 = true});
    EXPECT_LT(run.summary.min_ball_distance_m, 0.5) << seed;
    EXPECT_GE(run.summary.curriculum_stage, 1) << seed;
    EXPECT_GE(run.summary.ball_contact_episodes, 1) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
  }
}

TEST(Training, FreenoveReachesALightWaypointWithoutFalling) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({SceneKind::kLight, 12000, seed});
    EXPECT_GE(run.summary.targets_reached, 1) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
  }
}

// The seeded course: three lamps, each lit 3-4 m away and 60-150 degrees off the robot's
// heading, reached within 1 m. The robot steering to the light reaches all three; the
// same robot not steering (the blind arm, the same course) reaches none.
TEST(Training, OnTheSeededLightCourseTheRobotSeekingTheLightReachesTheLampsAndABlindOneDoesNot) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train(
        {.scene = SceneKind::kLight, .steps = 80000, .seed = seed, .course = Course::kSeeded});
    EXPECT_EQ(run.summary.targets_reached, 3) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
    ASSERT_EQ(run.lamps_lit.size(), 3u) << seed;
    for (const auto& [heading, brightness] : run.lamps_lit) {
      EXPECT_GE(std::abs(heading), 60.0f / 180.0f - 0.01f) << seed;
      EXPECT_LE(std::abs(heading), 150.0f / 180.0f + 0.01f) << seed;
      EXPECT_GE(brightness, 3.0f / (4.5f * 4.5f) - 0.01f) << seed;  // 4 m away
      EXPECT_LE(brightness, 3.0f / (3.5f * 3.5f) + 0.01f) << seed;  // 3 m away
    }
    EXPECT_EQ(run.last_light_brightness, 0.0f) << seed;  // the course is over: dark
    const TrainingRun blind = train({.scene = SceneKind::kLight,
                                     .steps = 80000,
                                     .seed = seed,
                                     .without = {"phototaxis", "run-and-tumble"},
                                     .course = Course::kSeeded});
    EXPECT_EQ(blind.first_light_heading, run.first_light_heading) << seed;  // the same course
    EXPECT_LE(blind.summary.targets_reached, 1) << seed;
  }
}

// A lamp behind the robot is bright enough and far enough off to one side to tumble
// towards; the robot turns round to face it.
TEST(Training, WithTheLightBehindItTheRobotTumblesAndTurnsToTheLight) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({.scene = SceneKind::kLight,
                                   .steps = 4000,
                                   .seed = seed,
                                   .light_first_bearing_rad = 3.14159265f});
    EXPECT_GT(std::abs(run.first_light_heading), 0.9f) << seed;  // it started behind
    EXPECT_GE(run.summary.tumble_events, 1) << seed;
    EXPECT_LT(std::abs(run.last_light_heading), 0.5f) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
  }
}

// A lamp the robot walks away from is lost at 4.5 m and placed again from where the robot
// now is, 3.5 m along world x (the reference's rule): the robot ignores the light and walks
// straight on along x, away from a lamp that started behind it, until the lamp is placed
// in front of it again.
TEST(Training, ALampLeftBehindIsPlacedAgainAheadOfTheRobot) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run = train({.scene = SceneKind::kLight,
                                   .steps = 9000,
                                   .seed = seed,
                                   .light_first_bearing_rad = 3.14159265f,
                                   .without = {"phototaxis", "run-and-tumble"}});
    EXPECT_GT(std::abs(run.first_light_heading), 0.9f) << seed;
    EXPECT_LT(std::abs(run.last_light_heading), 0.2f) << seed;  // ahead again
    EXPECT_GT(run.max_light_brightness_rise, 0.05f) << seed;    // from 4.5 m to 3.5 m at once
  }
}

// The measured unit's drift (-1.5 deg/s yaw, -1.8 deg IMU roll bias): phototaxis holds
// the heading to the light within 40 degrees and reaches it, where the same robot not
// steering to the light (the control arm) is turned further off by the drift.
TEST(Training, SteeringKeepsTheHeadingErrorBoundedUnderTheHardwareDriftProfile) {
  DriftProfile drift;
  drift.enabled = true;
  drift.yaw_rate_deg_per_s = -1.5f;
  drift.yaw_noise_std_deg_per_s = 0.5f;
  drift.yaw_max_rate_deg_per_s = 2.0f;
  drift.roll_mean_deg = -1.8f;
  drift.roll_noise_std_deg = 0.3f;
  constexpr double kBoundDeg = 40.0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TrainingRun run =
        train({.scene = SceneKind::kLight, .steps = 20000, .seed = seed, .drift = drift});
    EXPECT_LT(run.summary.max_light_heading_error_deg, kBoundDeg) << seed;
    EXPECT_GE(run.summary.targets_reached, 1) << seed;
    EXPECT_EQ(run.summary.falls, 0) << seed;
    const TrainingRun blind = train({.scene = SceneKind::kLight,
                                     .steps = 20000,
                                     .seed = seed,
                                     .drift = drift,
                                     .without = {"phototaxis", "run-and-tumble"}});
    EXPECT_GT(blind.summary.max_light_heading_error_deg, kBoundDeg) << seed;
  }
}

}  // namespace
}  // namespace flocke
