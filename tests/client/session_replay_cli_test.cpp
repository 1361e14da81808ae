// `flocke session replay` end to end: sessions recorded the way a robot records them (frames,
// the pushed end version, the summary) replay with exit 0, and a tampered command, a wrong
// end version or frames from before replay existed are reported with exit 1.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <set>

#include "client/lib/session_brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"
#include "core/telemetry_frame.h"
#include "server_fixture.h"

namespace flocke {
namespace {

using nlohmann::json;

constexpr int kSteps = 400;

struct Recorded {
  std::int64_t session = 0;
  std::string end_version;
};

struct SessionPlan {
  bool fresh = true;
  std::uint64_t seed = 2;
  bool push_end = true;
  int tampered_command_step = -1;  // its joint 2 command is recorded one bit off
  bool old_frames = false;         // frames without the replay fields
  std::string end_version;         // "" = the pushed end state's
};

class SessionReplayCli : public testing::ServerTest {
 protected:
  // A robot session as client/robot/robot_session.cpp runs it, sent over the wire.
  Recorded record(const SessionPlan& plan) {
    proto::Request start;
    start.mutable_start_session()->set_brain("rex");
    start.mutable_start_session()->set_fresh(plan.fresh);
    start.mutable_start_session()->set_with_state(!plan.fresh);
    const proto::SessionStarted started = admin_->call(start).session_started();
    const std::int64_t id = started.session().id();
    client::SessionBrainSpec spec;
    spec.fresh_seed = plan.seed;
    Brain brain = client::make_session_brain(spec, plan.fresh ? nullptr : &started.state());

    SyntheticBody body(plan.seed);
    MotorCommand command;
    proto::Request append;
    append.mutable_append_frames()->set_session_id(id);
    auto* batch = append.mutable_append_frames()->mutable_batch();
    brain.begin_session();
    for (int k = 0; k < kSteps; ++k) {
      const Sensors sensors = body.sensors();
      brain.step(sensors, command);
      body.apply(command);
      const bool reset = k == 150 || k == 290;
      if (reset) brain.reset_episode();
      if (batch->frames().empty()) batch->set_first_sequence(static_cast<std::uint64_t>(k));
      proto::Frame& frame = *batch->add_frames();
      fill_frame(static_cast<std::uint64_t>(k), k * sensors.dt_s, sensors, command, brain.report(),
                 frame);
      frame.set_episode_reset(reset);
      if (k == plan.tampered_command_step)
        frame.set_command(2, std::nextafter(frame.command(2), 2.0f));
      if (plan.old_frames) frame.clear_joint_velocity_rad_s();
      if (batch->frames_size() == 100) {
        admin_->call(append);
        batch->Clear();
      }
    }
    brain.end_session();

    Recorded out;
    out.session = id;
    if (plan.push_end) {
      proto::Request push;
      push.mutable_push()->set_brain("rex");
      *push.mutable_push()->mutable_state() = save_brain_state(brain);
      push.mutable_push()->set_parent(pull(*admin_, "rex").version().id());
      push.mutable_push()->set_session_id(id);
      out.end_version = admin_->call(push).pushed().version().id();
    }
    if (!plan.end_version.empty()) out.end_version = plan.end_version;
    json summary;
    summary["start"] = plan.fresh ? "fresh" : started.session().start_version();
    if (plan.fresh) summary["fresh_seed"] = plan.seed;
    summary["body"] = "freenove";
    summary["steps"] = kSteps;
    proto::Request end;
    end.mutable_end_session()->set_session_id(id);
    end.mutable_end_session()->set_end_version(out.end_version);
    end.mutable_end_session()->set_summary_json(summary.dump());
    admin_->call(end);
    return out;
  }

  testing::CommandResult flocke(std::vector<std::string> args) {
    std::vector<std::string> all = {FLOCKE_CLI_BINARY, "--server", server_->address(), "--token",
                                    server_->admin_token()};
    all.insert(all.end(), args.begin(), args.end());
    return testing::run_command(all, dir_);
  }
  testing::CommandResult replay(std::int64_t session, bool as_json = false) {
    std::vector<std::string> args = {"session", "replay", std::to_string(session)};
    if (as_json) args.push_back("--json");
    return flocke(args);
  }
  json replay_json(std::int64_t session, int status) {
    const auto r = replay(session, true);
    EXPECT_EQ(r.status, status) << r.err;
    try {
      return json::parse(r.out);
    } catch (const std::exception&) {
      ADD_FAILURE() << "not JSON: " << r.out << "\n" << r.err;
      return json::object();
    }
  }
};

std::string short_id(const std::string& version) { return version.substr(0, 12); }

TEST_F(SessionReplayCli, AFreshSessionMatches) {
  create_brain("rex");
  const Recorded s = record({});
  const auto r = replay(s.session);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "session " + std::to_string(s.session) + ": all 400 steps match; the end " +
                       "state equals version " + short_id(s.end_version) + "\n");
  const json j = replay_json(s.session, 0);
  EXPECT_EQ(j["session"], s.session);
  EXPECT_EQ(j["steps"], kSteps);
  EXPECT_TRUE(j["first_differing_step"].is_null());
  EXPECT_TRUE(j["joint"].is_null());
  EXPECT_EQ(j["end_state_matches"], true);
}

TEST_F(SessionReplayCli, ALoadedSessionMatches) {
  create_brain("rex");
  SessionPlan plan;
  plan.fresh = false;
  const Recorded s = record(plan);
  const auto r = replay(s.session);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("all 400 steps match; the end state equals version"), std::string::npos)
      << r.out;
}

TEST_F(SessionReplayCli, ATamperedCommandIsReportedAtItsStep) {
  create_brain("rex");
  SessionPlan plan;
  plan.tampered_command_step = 123;
  const Recorded s = record(plan);
  const auto r = replay(s.session);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out.rfind("session " + std::to_string(s.session) +
                            ": step 123 differs (joint 2: "
                            "recorded ",
                        0),
            0u)
      << r.out;
  EXPECT_NE(r.out.find("); the end state equals version"), std::string::npos) << r.out;
  const json j = replay_json(s.session, 1);
  EXPECT_EQ(j["first_differing_step"], 123);
  EXPECT_EQ(j["joint"], 2);
  EXPECT_EQ(j["end_state_matches"], true);
}

TEST_F(SessionReplayCli, AnEndVersionThatIsNotTheBrainsDiffers) {
  const std::string first = create_brain("rex");
  SessionPlan plan;
  plan.push_end = false;
  plan.end_version = first;
  const Recorded s = record(plan);
  const auto r = replay(s.session);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("all 400 steps match; the end state differs from version " +
                       short_id(first) + ": "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(replayed vs pushed)"), std::string::npos) << r.out;
  EXPECT_EQ(replay_json(s.session, 1)["end_state_matches"], false);
}

TEST_F(SessionReplayCli, WithoutAnEndVersionOnlyTheStepsAreChecked) {
  create_brain("rex");
  SessionPlan plan;
  plan.push_end = false;
  const Recorded s = record(plan);
  const auto r = replay(s.session);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("all 400 steps match; no end version to compare"), std::string::npos)
      << r.out;
  EXPECT_TRUE(replay_json(s.session, 0)["end_state_matches"].is_null());
}

TEST_F(SessionReplayCli, OldFramesUnknownSessionsAndBadUsageAreClear) {
  create_brain("rex");
  SessionPlan plan;
  plan.old_frames = true;
  const Recorded s = record(plan);
  const auto old = replay(s.session);
  EXPECT_EQ(old.status, 1);
  EXPECT_EQ(old.out, "");
  const std::string expected = "session " + std::to_string(s.session) +
                               ": frame 0 has no joint velocities: it was recorded before";
  EXPECT_NE(old.err.find(expected), std::string::npos) << old.err;
  EXPECT_EQ(replay(s.session + 50).status, 1);
  EXPECT_EQ(flocke({"session", "replay"}).status, 2);
  EXPECT_EQ(flocke({"session", "replay", "twelve"}).status, 2);
}

}  // namespace
}  // namespace flocke
