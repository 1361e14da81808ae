// flocke-train as a person runs it: the real binary, its JSON summary, its switches, and
// one-line errors with exit code 2 for bad input (naming the file where there is one).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "client/lib/brain_file.h"
#include "core/brain.h"
#include "core/brain_state.h"

namespace flocke {
namespace {

struct ProgramRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// One word for /bin/sh, whatever it contains.
std::string quoted(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class FlockeTrain : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("flocke-train-cli-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // Runs flocke-train with `arguments` (and an optional environment prefix).
  ProgramRun run(const std::string& arguments, const std::string& environment = "") const {
    const auto out = folder_ / "stdout", err = folder_ / "stderr";
    const std::string command = environment + " " + quoted(FLOCKE_TRAIN_BINARY) + " " + arguments +
                                " >" + quoted(out.string()) + " 2>" + quoted(err.string());
    const int status = std::system(command.c_str());
    ProgramRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_all(out);
    r.err = read_all(err);
    return r;
  }

  // A one-line error on stderr, exit code 2, containing `needle`.
  void expect_one_line_error(const ProgramRun& r, const std::string& needle) const {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }

  std::filesystem::path folder_;
};

// actor_share is the actor's part of the command: some with the network on, none without.
TEST_F(FlockeTrain, ActorShareIsTheNetworksPartOfTheCommandAndZeroWithoutTheActor) {
  const ProgramRun with = run("--steps 3000 --seed 1 --json");
  const ProgramRun without = run("--steps 3000 --seed 1 --json --without actor");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  ASSERT_EQ(without.exit_code, 0) << without.err;
  const double share = nlohmann::json::parse(with.out).at("actor_share").get<double>();
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 1.0);
  EXPECT_EQ(nlohmann::json::parse(without.out).at("actor_share").get<double>(), 0.0);
}

TEST_F(FlockeTrain, JsonSummaryIsOneObjectWithEveryKeyTheIssueNames) {
  const ProgramRun r = run("--scene wall --steps 400 --seed 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  for (const char* key :
       {"distance_m", "falls", "upright_streak", "competence", "cpg_weight", "mean_da",
        "peak_firing_rate", "targets_reached", "wall_hits", "tumble_events", "min_ball_distance_m",
        "curriculum_stage", "mean_correction", "actor_share", "steps", "steps_per_second",
        "physics_steps_per_second"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["steps"], 400);
  ASSERT_TRUE(summary["wall_hits"].is_array());
  EXPECT_EQ(summary["wall_hits"].size(), 4u);
  for (const char* speed : {"steps_per_second", "physics_steps_per_second"}) {
    ASSERT_TRUE(summary[speed].is_number()) << speed;
    EXPECT_GT(summary[speed].template get<double>(), 0.0) << speed;
  }
  EXPECT_EQ(summary.at("without"), nlohmann::json::array());
  EXPECT_LT(summary.at("max_light_heading_error_deg").template get<double>(),
            0.0);  // no light in this scene
}

TEST_F(FlockeTrain, GaitAnalysisAddsItsKeys) {
  const ProgramRun r = run("--steps 600 --json --gait");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  for (const char* key : {"lr_correlation", "diagonal_correlation", "spectral_entropy_bits"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
}

TEST_F(FlockeTrain, SwitchedOffMechanismsAreReportedInTheSummary) {
  for (const char* arguments :
       {"--without phototaxis --without run-and-tumble", "--without phototaxis run-and-tumble"}) {
    const ProgramRun r = run(std::string("--scene light --steps 300 --json ") + arguments);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto summary = nlohmann::json::parse(r.out);
    EXPECT_EQ(summary.at("without"), nlohmann::json::array({"phototaxis", "run-and-tumble"}))
        << arguments;
  }
}

TEST_F(FlockeTrain, SavedBrainContinuesInTheNextRun) {
  const auto brain = folder_ / "brain.pb";
  ASSERT_EQ(run("--steps 300 --json --save " + quoted(brain.string())).exit_code, 0);
  const ProgramRun again = run("--steps 300 --json --brain " + quoted(brain.string()) + " --save " +
                               quoted(brain.string()));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const proto::BrainState state = read_brain_file(brain);
  EXPECT_EQ(state.counters().total_steps(), 600u);
  EXPECT_EQ(state.counters().session_count(), 2u);
}

TEST_F(FlockeTrain, BenchReportsPhysicsAloneAndTheFullLoopSideBySide) {
  const ProgramRun r = run("--bench --steps 300 --bench-rounds 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 rounds of 300 steps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("physics only: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("full loop (brain + physics): "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("% of physics only"), std::string::npos) << r.out;
}

TEST_F(FlockeTrain, SavingAnAblatedRunWarnsThatTheFileDoesNotRecordIt) {
  const auto brain = folder_ / "brain.pb";
  const ProgramRun r = run("--steps 100 --json --without vor --save " + quoted(brain.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("learnt without vor"), std::string::npos) << r.err;
  EXPECT_NO_THROW(nlohmann::json::parse(r.out));  // stdout stays one JSON object
}

// A window over the run's last 8,192 steps measures what --gait measures; an earlier one
// measures its own steps.
TEST_F(FlockeTrain, GaitWindowsAnalyseTheirOwnSpanOfSteps) {
  const ProgramRun r =
      run("--steps 9000 --json --gait --gait-window 808:9000 --gait-window 500:2000");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  const auto& windows = summary.at("gait_windows");
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_EQ(windows[0].at("from_step"), 808);
  EXPECT_EQ(windows[0].at("to_step"), 9000);
  for (const char* key : {"spectral_entropy_bits", "fundamental_energy", "joint_variance"}) {
    EXPECT_EQ(windows[0].at(key), summary.at(key)) << key;
    EXPECT_NE(windows[1].at(key), summary.at(key)) << key;
  }
}

TEST_F(FlockeTrain, AGaitWindowOutsideTheRunOrTooShortIsAOneLineError) {
  expect_one_line_error(run("--steps 500 --gait-window 100:600"), "100:600");
  expect_one_line_error(run("--steps 500 --gait-window 10:20"), "at least 64 steps");
  expect_one_line_error(run("--steps 500 --gait-window early"), "FROM:TO");
}

TEST_F(FlockeTrain, UnknownSceneBodyOrMechanismIsAOneLineError) {
  expect_one_line_error(run("--scene moon --steps 10"), "moon");
  expect_one_line_error(run("--body spot --steps 10"), "spot");
  expect_one_line_error(run("--without cortex --steps 10"), "cortex");
  expect_one_line_error(run("--scene light --course maze --steps 10"), "maze");
}

// The first lamp's bearing belongs to the reference course; on the seeded one it would be
// silently ignored, so it is refused with the fix.
TEST_F(FlockeTrain, ALightBearingOnTheSeededCourseIsRefusedWithTheFix) {
  expect_one_line_error(run("--scene light --light-bearing 135 --steps 10"), "--course reference");
  EXPECT_EQ(run("--scene light --course reference --light-bearing 135 --steps 10").exit_code, 0);
}

TEST_F(FlockeTrain, TheBallRunReportsItsContactsAndTheWallRunEachTrialsStart) {
  const ProgramRun ball = run("--scene ball --steps 200 --json");
  ASSERT_EQ(ball.exit_code, 0) << ball.err;
  const auto b = nlohmann::json::parse(ball.out);
  EXPECT_EQ(b.at("ball_contact_frames"), 0);  // 1.5 m away: not yet
  EXPECT_EQ(b.at("ball_contact_episodes"), 0);
  EXPECT_TRUE(b.at("min_ball_gap_m").is_null());  // beyond the ball's 0.5 m margin
  const ProgramRun wall = run("--scene wall --steps 200 --json");
  ASSERT_EQ(wall.exit_code, 0) << wall.err;
  const auto trial = nlohmann::json::parse(wall.out).at("wall_trials").at(0);
  EXPECT_LE(std::abs(trial.at("approach_deg").get<double>()), 35.0);
  EXPECT_EQ(nlohmann::json::parse(wall.out).at("course"), "seeded");
  EXPECT_GE(trial.at("start_m").get<double>(), 0.5);
  const ProgramRun text = run("--scene ball --steps 200");
  EXPECT_NE(text.out.find("ball contact: 0 frames in 0 episodes"), std::string::npos) << text.out;
}

// A --save into a folder that does not exist is refused before the run, not after it:
// nothing ran, so no telemetry was written.
TEST_F(FlockeTrain, ASaveIntoAMissingFolderIsRefusedBeforeTheRun) {
  const auto brain = folder_ / "no-such-folder" / "brain.pb";
  const auto telemetry = folder_ / "frames.bin";
  const ProgramRun r = run("--steps 1000 --telemetry " + quoted(telemetry.string()) + " --save " +
                           quoted(brain.string()));
  expect_one_line_error(r, "no-such-folder");
  EXPECT_FALSE(std::filesystem::exists(telemetry)) << "the run went ahead";
}

TEST_F(FlockeTrain, MissingOrMalformedDriftFileIsAOneLineErrorNamingIt) {
  const auto missing = folder_ / "no-such-drift.json";
  expect_one_line_error(run("--steps 10 --drift " + quoted(missing.string())), missing.string());
  const auto malformed = folder_ / "drift.json";
  std::ofstream(malformed) << "{\"yaw_drift\": {\"rate_deg_per_s\": ";
  expect_one_line_error(run("--steps 10 --drift " + quoted(malformed.string())),
                        malformed.string());
}

TEST_F(FlockeTrain, BrainOfAnotherTopologyIsAOneLineErrorNamingTheFile) {
  BrainConfig go2;
  go2.preset = "go2";
  const auto path = folder_ / "go2-brain.pb";
  write_brain_file(path, save_brain_state(Brain(go2)));
  expect_one_line_error(run("--body freenove --steps 10 --brain " + quoted(path.string())),
                        path.string());
}

TEST_F(FlockeTrain, MissingOrMalformedModelFilesAreAOneLineErrorNamingTheFile) {
  const auto models = folder_ / "models";
  std::filesystem::create_directories(models / "bodies");
  std::filesystem::create_directories(models / "scenes");
  std::filesystem::copy_file(FLOCKE_SOURCE_MODELS "/bodies/freenove.xml",
                             models / "bodies/freenove.xml");
  const std::string env = "FLOCKE_MODELS=" + quoted(models.string());
  expect_one_line_error(run("--steps 10", env), "flat.xml");  // the scene is missing
  std::ofstream(models / "scenes/flat.xml")
      << "<mujoco><worldbody><geom type=\"plane\"";  // cut off
  expect_one_line_error(run("--steps 10", env), "flat.xml");
}

}  // namespace
}  // namespace flocke
