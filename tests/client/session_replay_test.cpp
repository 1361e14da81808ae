// Session replay: a session recorded as the robot loop records it replays bit for bit from
// the same start, and a tampered command, sensor or reset flag, or frames out of order, are
// found where they are.
#include "client/lib/session_replay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "client/lib/session_brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"
#include "core/telemetry_frame.h"

namespace flocke::client {
namespace {

constexpr int kSteps = 600;
const std::set<int> kResetSteps = {120, 333, 480};

struct Recording {
  std::vector<proto::Frame> frames;
  proto::BrainState end_state;
};

SessionBrainSpec fresh_spec(std::uint64_t seed) {
  SessionBrainSpec spec;
  spec.body = "freenove";
  spec.fresh_seed = seed;
  return spec;
}

// What the robot loop does (client/robot/control_loop.cpp) on a synthetic body.
Recording record(Brain& brain, std::uint64_t body_seed, int steps = kSteps) {
  Recording out;
  SyntheticBody body(body_seed);
  MotorCommand command;
  brain.begin_session();
  for (int k = 0; k < steps; ++k) {
    const Sensors sensors = body.sensors();
    brain.step(sensors, command);
    body.apply(command);
    const bool reset = kResetSteps.count(k) != 0;
    if (reset) brain.reset_episode();
    proto::Frame& frame = out.frames.emplace_back();
    fill_frame(static_cast<std::uint64_t>(k), k * sensors.dt_s, sensors, command, brain.report(),
               frame);
    frame.set_episode_reset(reset);
  }
  brain.end_session();
  out.end_state = save_brain_state(brain);
  return out;
}

Recording record_fresh(std::uint64_t seed) {
  Brain brain = make_session_brain(fresh_spec(seed), nullptr);
  return record(brain, seed);
}

ReplayReport replay_fresh(std::uint64_t seed, const Recording& r) {
  Brain brain = make_session_brain(fresh_spec(seed), nullptr);
  return replay_frames(brain, r.frames, &r.end_state);
}

TEST(SessionReplay, AFreshSessionReplaysBitForBit) {
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Recording r = record_fresh(seed);
    const ReplayReport report = replay_fresh(seed, r);
    EXPECT_EQ(report.steps, static_cast<std::uint64_t>(kSteps));
    EXPECT_FALSE(report.first_difference.has_value())
        << "step " << report.first_difference->step << " joint " << report.first_difference->joint;
    ASSERT_TRUE(report.end_state_matches.has_value());
    EXPECT_TRUE(*report.end_state_matches) << report.end_state_difference;
    EXPECT_EQ(report.end_state_difference, "");
  }
}

TEST(SessionReplay, ALoadedSessionReplaysBitForBit) {
  const Recording first = record_fresh(2);
  Brain robot = make_session_brain(fresh_spec(2), &first.end_state);
  const Recording second = record(robot, 7, 300);
  Brain replayed = make_session_brain(fresh_spec(2), &first.end_state);
  const ReplayReport report = replay_frames(replayed, second.frames, &second.end_state);
  EXPECT_FALSE(report.first_difference.has_value());
  EXPECT_EQ(report.end_state_matches, std::optional<bool>(true)) << report.end_state_difference;
  EXPECT_EQ(save_brain_state(replayed).counters().session_count(), 2u);
}

TEST(SessionReplay, WithoutAnEndStateOnlyTheStepsAreCompared) {
  Recording r = record_fresh(1);
  Brain brain = make_session_brain(fresh_spec(1), nullptr);
  const ReplayReport report = replay_frames(brain, r.frames);
  EXPECT_FALSE(report.first_difference.has_value());
  EXPECT_FALSE(report.end_state_matches.has_value());
}

TEST(SessionReplay, ATamperedCommandIsFoundAtItsStepAndTheEndStillMatches) {
  Recording r = record_fresh(1);
  const float original = r.frames[250].command(5);
  const float tampered = std::nextafter(original, 2.0f);  // one bit off
  r.frames[250].set_command(5, tampered);
  const ReplayReport report = replay_fresh(1, r);
  ASSERT_TRUE(report.first_difference.has_value());
  EXPECT_EQ(report.first_difference->step, 250u);
  EXPECT_EQ(report.first_difference->joint, 5);
  EXPECT_EQ(report.first_difference->recorded, tampered);
  EXPECT_EQ(report.first_difference->replayed, original);
  // A recorded command is an output, never an input: the brain is the robot's still.
  EXPECT_EQ(report.end_state_matches, std::optional<bool>(true)) << report.end_state_difference;
}

TEST(SessionReplay, NanCommandsCompareByTheirBits) {
  Recording r = record_fresh(3);
  // A NaN recorded where the brain commands a number differs; the brain never makes one.
  r.frames[40].set_command(0, std::nanf(""));
  const ReplayReport report = replay_fresh(3, r);
  ASSERT_TRUE(report.first_difference.has_value());
  EXPECT_EQ(report.first_difference->step, 40u);
  EXPECT_TRUE(std::isnan(report.first_difference->recorded));
}

TEST(SessionReplay, ATamperedSensorChangesTheStepsFromThereOn) {
  Recording r = record_fresh(2);
  r.frames[300].set_joint_angle_rad(4, r.frames[300].joint_angle_rad(4) + 0.2f);
  r.frames[300].set_pitch_rad(r.frames[300].pitch_rad() + 0.1f);
  const ReplayReport report = replay_fresh(2, r);
  ASSERT_TRUE(report.first_difference.has_value());
  EXPECT_GE(report.first_difference->step, 300u);
  EXPECT_EQ(report.end_state_matches, std::optional<bool>(false));
  EXPECT_NE(report.end_state_difference, "");
}

TEST(SessionReplay, AForgottenResetIsNoticed) {
  for (int k : kResetSteps) {
    SCOPED_TRACE("reset at step " + std::to_string(k));
    Recording r = record_fresh(1);
    ASSERT_TRUE(r.frames[k].episode_reset());
    r.frames[k].set_episode_reset(false);
    const ReplayReport report = replay_fresh(1, r);
    // The reset acts after its step's command, so nothing before it can differ.
    if (report.first_difference) {
      EXPECT_GT(report.first_difference->step, static_cast<std::uint64_t>(k));
    } else {
      EXPECT_EQ(report.end_state_matches, std::optional<bool>(false));
    }
    EXPECT_EQ(report.end_state_matches, std::optional<bool>(false));
  }
}

TEST(SessionReplay, FramesOutOfOrderOrMissingAreAnErrorNamingTheSequence) {
  const Recording r = record_fresh(1);
  const auto error_of = [](std::vector<proto::Frame> frames) -> std::string {
    Brain brain = make_session_brain(fresh_spec(1), nullptr);
    try {
      replay_frames(brain, frames);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
      return e.what();
    }
    return "";
  };
  auto swapped = r.frames;
  std::swap(swapped[10], swapped[11]);
  EXPECT_NE(error_of(swapped).find("frame 11 came where frame 10 was due"), std::string::npos)
      << error_of(swapped);
  auto gap = r.frames;
  gap.erase(gap.begin() + 20);
  EXPECT_NE(error_of(gap).find("frame 21 came where frame 20 was due"), std::string::npos)
      << error_of(gap);
  auto late_start = std::vector<proto::Frame>(r.frames.begin() + 1, r.frames.end());
  EXPECT_NE(error_of(late_start).find("frame 1 came where frame 0"), std::string::npos);
}

TEST(SessionReplay, FramesWithoutTheReplayFieldsAreAnError) {
  Recording r = record_fresh(1);
  r.frames[0].clear_joint_velocity_rad_s();  // as frames were before replay existed
  Brain brain = make_session_brain(fresh_spec(1), nullptr);
  try {
    replay_frames(brain, r.frames);
    FAIL() << "an old frame replayed";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("cannot be replayed"), std::string::npos) << e.what();
  }
}

TEST(BrainStateDifference, NamesTheFirstDifferingTensorOrField) {
  const Recording r = record_fresh(1);
  const proto::BrainState& a = r.end_state;
  EXPECT_EQ(brain_state_difference(a, a), "");
  ASSERT_GT(a.tensors_size(), 2);

  int with_floats = 0;
  while (a.tensors(with_floats).floats_size() < 2) ++with_floats;
  proto::BrainState b = a;
  auto* t = b.mutable_tensors(with_floats);
  t->set_floats(1, std::nextafter(t->floats(1), 1e9f));
  EXPECT_EQ(brain_state_difference(a, b).rfind("tensor '" + t->name() + "': floats 1 is ", 0), 0u)
      << brain_state_difference(a, b);

  b = a;
  b.mutable_tensors(with_floats)->add_floats(0.0f);
  EXPECT_NE(brain_state_difference(a, b).find("floats vs"), std::string::npos);

  b = a;
  b.mutable_tensors()->DeleteSubrange(1, 1);
  EXPECT_EQ(brain_state_difference(a, b),
            "tensor '" + a.tensors(1).name() + "' is only in the first state");
  EXPECT_EQ(brain_state_difference(b, a),
            "tensor '" + a.tensors(1).name() + "' is only in the second state");

  b = a;
  b.mutable_counters()->set_total_steps(a.counters().total_steps() + 1);
  EXPECT_NE(brain_state_difference(a, b).find("total_steps"), std::string::npos)
      << brain_state_difference(a, b);

  // The same tensors in another order are the same state.
  b = a;
  b.mutable_tensors()->SwapElements(0, 1);
  EXPECT_EQ(brain_state_difference(a, b), "");
}

TEST(SessionStart, ReadsTheSummaryAndFallsBackToTheBrain) {
  proto::Brain brain;
  brain.set_body("go2");
  brain.set_preset("go2");
  proto::Session s;
  s.set_id(12);
  s.set_summary_json(R"({"start": "fresh", "fresh_seed": 7, "body": "freenove",
                         "preset": "freenove-232"})");
  SessionStart start = session_start(s, brain);
  EXPECT_EQ(start.start_version, "");
  EXPECT_EQ(start.spec.body, "freenove");
  EXPECT_EQ(start.spec.preset, "freenove-232");
  EXPECT_EQ(start.spec.fresh_seed, 7u);

  s.set_summary_json(R"({"start": "fresh", "fresh_seed": 3})");
  start = session_start(s, brain);
  EXPECT_EQ(start.spec.body, "go2");
  EXPECT_EQ(start.spec.preset, "go2");

  s.set_start_version("abc123");
  s.set_summary_json("{}");
  start = session_start(s, brain);
  EXPECT_EQ(start.start_version, "abc123");
  EXPECT_EQ(start.spec.body, "go2");

  s.clear_start_version();
  EXPECT_THROW(session_start(s, brain), Error);  // a start nobody recorded
  s.set_summary_json(R"({"start": "fresh"})");
  EXPECT_THROW(session_start(s, brain), Error);  // fresh, but from which seed?
  s.set_summary_json("not json");
  EXPECT_THROW(session_start(s, brain), Error);
}

}  // namespace
}  // namespace flocke::client
